// The depth range of a reference frame without sparse points, narrowed by a
// coarse plane sweep.
//
// A pose source without points (Middlebury's par: files) leaves the
// optical-axis fallback of depth_range.h, widened × 0.5 / × 2 because the
// scene's extent is unknown: on templeSparseRing [0.28, 1.14] m for an
// object at 0.47 … 0.67 m, so the epipolar segments are 480 px long, the
// labels are clamped to 256 and each one spans two pixels. This sweep finds
// the scene's depths instead: the reference and its neighbours at 1/scale
// resolution, the labels of the wide range at that resolution, winner takes
// all per pixel; a pixel counts when its window has contrast (grey-level
// standard deviation ≥ min_contrast) and a distinct minimum (best cost ≤
// max_ratio × the best cost more than one label away). The range is the
// low / high percentiles of their depths widened by the margins, inside the
// wide range; the wide range itself when fewer than min_pixels pixels count or
// no neighbour sees the reference's epipolar segments.
#pragma once

#include "v2m/dense/depth_range.h"
#include "v2m/dense/plane_sweep.h"

#include <opencv2/core.hpp>

#include <vector>

namespace v2m::dense {

struct SweepRangeOptions {
  int scale = 4;                 // the sweep runs at 1/scale resolution
  int max_labels = 128;
  double min_contrast = 4;       // grey levels (5 × 5 window at the coarse scale)
  double max_ratio = 0.8;
  double low_percentile = 0.02, high_percentile = 0.98;
  double margin_near = 0.9, margin_far = 1.1;
  int min_pixels = 50;
};

// ref_grey, neighbours[k]: CV_8UC1 at full resolution; P0, Pk: their cameras
// (any scale). sweep: the cost settings (window, cost, aggregation). Throws
// what PlaneSweep throws for bad input.
DepthRange DepthRangeFromSweep(const cv::Mat& ref_grey, const Mat34d& P0, const std::vector<cv::Mat>& neighbours,
                               const std::vector<Mat34d>& Pk, const DepthRange& wide, const PlaneSweepOptions& sweep,
                               const SweepRangeOptions& options = {});

}  // namespace v2m::dense
