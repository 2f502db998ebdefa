#include "v2m/dense/label_ranges.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::dense {
namespace {

// Labels 0 … 100 over [10, 20]; a quad of two triangles whose vertex
// depths sit exactly on labels 40, 44, 48 (left) and, far apart, 40 and 90
// (right: a depth jump).
TEST(LabelRanges, BandOfTheVertexLabelsPlusTheWindow) {
  const InverseDepthLabels labels(10, 20, 100);
  const int W = 60, H = 40;
  // Left triangle (0,0) (30,0) (0,39); right triangle (30,0) (59,39) (59,0).
  const std::vector<Vec2d> points = {{0, 0}, {30, 0}, {0, 39}, {59, 39}, {59, 0}};
  const std::vector<double> depths = {labels.Depth(40), labels.Depth(44), labels.Depth(48), labels.Depth(90),
                                      labels.Depth(40)};
  const Triangulation tri = TriangulateInImage(points, depths, W, H, false);
  ASSERT_FALSE(tri.triangles.empty());
  const LabelRanges r = PriorLabelRanges(tri, labels, 3, 0.5);
  int narrow = 0, full = 0, outside = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * W + x;
      const int t = tri.Triangle(x, y);
      if (t < 0) {
        EXPECT_EQ(r.lo[p], 0);
        EXPECT_EQ(r.hi[p], 100);
        ++outside;
        continue;
      }
      double jmin = 100, jmax = 0;
      for (int v : tri.triangles[t]) {
        const double j = labels.Label(tri.depths[v]);
        jmin = std::min(jmin, j), jmax = std::max(jmax, j);
      }
      if (jmax - jmin < 10) {
        // The pixel's own prior label lies inside its band.
        const double jt = labels.Label(tri.depth[p]);
        EXPECT_LE(r.lo[p], jt - 3 + 1e-3);  // (d_T is a float)
        EXPECT_GE(r.hi[p], jt + 3 - 1e-3);
        EXPECT_EQ(r.lo[p], std::floor(jmin + 1e-9) - 3);
        EXPECT_EQ(r.hi[p], std::ceil(jmax - 1e-9) + 3);
        ++narrow;
      } else {
        // A band wider than half of the labels: the full range.
        EXPECT_EQ(r.lo[p], 0);
        EXPECT_EQ(r.hi[p], 100);
        ++full;
      }
    }
  EXPECT_GT(narrow, 100);
  EXPECT_GT(full, 100);
  EXPECT_LT(r.EvaluatedShare(101), 1.0);
  EXPECT_THROW(PriorLabelRanges(tri, labels, 0), InvalidArgument);
  EXPECT_THROW(PriorLabelRanges(tri, labels, 2, 0), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
