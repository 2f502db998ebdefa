// Binocular dense matching of a rectified pair (the `video2mesh stereo`
// command): data costs (stereo_costs.h) → optimiser (local winner-takes-all,
// dynamic programming along rows, or SGM with 8 / 16 paths) → sub-pixel
// parabola, uniqueness ratio, left–right check, 3×3 median, optional filling.
//
// Convention: the left image is the reference; a left pixel (x, y) with
// disparity d corresponds to the right pixel (x − d, y). Disparities 0 … D−1
// are searched (D = max_disparity, like OpenCV's numDisparities).
//
// Pixels near the left border whose match would lie left of the right image
// ("out of frame", x − d < 0) cannot be cross-checked; they keep the value
// the optimiser carried in from their neighbours (keep_out_of_frame), and a
// lower confidence.
#pragma once

#include "v2m/dense/penalties.h"
#include "v2m/dense/sgm.h"
#include "v2m/dense/stereo_costs.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>

namespace v2m::dense {

enum class StereoMethod { kLocal, kDp, kSgm };

// "local", "dp", "sgm"; throws InvalidArgument otherwise.
StereoMethod ParseStereoMethod(const std::string& name);
const char* StereoMethodName(StereoMethod method);

struct StereoOptions {
  // D: disparities 0 … D−1; 1 ≤ D < image width.
  int max_disparity = 64;
  StereoMethod method = StereoMethod::kSgm;
  StereoCostOptions cost;
  int paths = 8;  // SGM: 8 or 16
  // Penalties λ1 ≤ λ2 in cost units (costs are 0 … cost.max_cost). p1 = 0:
  // automatic (penalties.h; when the rule's λ2 exceeds 2047 the costs are
  // scaled down with it); p2 = 0: auto_penalty.ratio · λ1.
  int p1 = 0;
  int p2 = 0;
  int p2_gradient = 0;  // SGM adaptive λ2 (sgm.h); 0 = off
  AutoPenaltyOptions auto_penalty;
  bool subpixel = true;
  bool median = true;
  bool lr_check = true;
  int lr_max_diff = 1;
  // Uniqueness ratio in percent (OpenCV's uniquenessRatio): a pixel is
  // invalid when a label |j − j*| > 1 costs less than best · 100/(100 − u).
  // 0 = off. Local and SGM only.
  int uniqueness = 0;
  bool keep_out_of_frame = true;
  // Fill invalid pixels with the background (FillInvalid) after the filters.
  bool fill = false;
  // Compute StereoResult::confidence (one more scan of the labels per pixel
  // and a W × H float map); false leaves it empty.
  bool confidence = true;

  // Throws InvalidArgument naming the field; width = the image width.
  void Check(int width) const;
};

// The cost options MatchRectified uses: a census window left 0 × 0 becomes
// 7×5 for SGM and 9×7 for the local and DP methods. Against 9×7, 7×5 does
// bad > 1 px Cones 14.09 → 13.80 %, Aloe 20.52 → 21.11 % with SGM in 13 % less
// time; the local and DP methods lose more with it (Aloe local 40.3 → 49.2 %,
// DP 30.1 → 31.5 %) (docs/dense.md, "Census window").
StereoCostOptions StereoCensusWindow(const StereoOptions& options);

struct StereoResult {
  // CV_32F, 0 = no value. A pixel whose best label is 0 (no sub-pixel
  // refinement at the end of the range) is reported as no value too, since
  // the output format cannot tell the two apart.
  cv::Mat disparity;
  cv::Mat confidence;  // CV_32F in [0, 1]: 1 − best / second best cost (|j − j*| > 1), halved
                       // out of frame; 0 = no value or filled. Empty unless options.confidence.
  int p1 = 0, p2 = 0;    // the penalties used
  int max_cost = 0;      // the cost scale used (lowered when λ2 had to exceed it)
  Penalties auto_penalties;  // when chosen automatically
  long long pixels = 0, valid = 0;
  long long rejected_uniqueness = 0, rejected_lr = 0, out_of_frame = 0, filled = 0;
};

// left, right: 8-bit grey or BGR(A) images of the same size (colour is
// converted to grey). workspace (optional): SGM memory kept for the next
// call (sgm.h). Throws InvalidArgument for different sizes, empty or
// unsupported images, or bad options.
StereoResult MatchRectified(const cv::Mat& left, const cv::Mat& right, const StereoOptions& options,
                            SgmWorkspace* workspace = nullptr);

// Bytes MatchRectified allocates at its peak (SGM: the aggregated volume,
// both sweeps, both cost readers and the W×H maps), excluding the images.
std::size_t StereoPeakBytes(int width, int height, const StereoOptions& options);

}  // namespace v2m::dense
