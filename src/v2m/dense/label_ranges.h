// Per-pixel label ranges around the triangulation prior (beyond the
// dissertation; OpenMVS likewise searches each pixel near its initial depth):
// the plane sweep evaluates pixel x only for labels lo(x) … hi(x), all other
// labels get kMaxCost, which cuts the sweep's time roughly in proportion.
//
// Inside triangle T with vertex labels j_a, j_b, j_c (the labels of the
// vertex depths):
//
//   lo = ⌊min(j_a, j_b, j_c)⌋ − w,   hi = ⌈max(j_a, j_b, j_c)⌉ + w
//
// clamped to 0 … S. d_T (4.9) lies between the vertex depths, so the band
// holds j_T(x) ± w for a planar triangle; a triangle across a depth jump has
// a wide band by itself. Where the triangulation gives no consistent
// support the full range is kept: outside the convex hull, and in
// triangles whose band would exceed `max_share` of the S + 1 labels (their
// vertices disagree — a discontinuity or an outlier vertex).
#pragma once

#include "v2m/core/projection.h"
#include "v2m/dense/triangulation_prior.h"

#include <cstdint>
#include <vector>

namespace v2m::dense {

struct LabelRanges {
  int width = 0, height = 0;
  std::vector<std::int16_t> lo, hi;  // inclusive, per pixel (row-major)

  // Share of the W·H·(S + 1) pixel-label pairs inside the ranges.
  double EvaluatedShare(int labels) const;
};

// window: w in labels (≥ 1). Throws InvalidArgument for w < 1 or max_share
// outside (0, 1].
LabelRanges PriorLabelRanges(const Triangulation& tri, const InverseDepthLabels& labels, int window,
                             double max_share = 0.5);

}  // namespace v2m::dense
