// Keyframe selection from decoded frames: the dissertation (Ch. 7) names
// motion blur and too-small parallax as causes of failed reconstructions, so
// a frame is dropped when
//   - it is blurred: the variance of its Laplacian is below
//     blur_ratio × the sequence's median (a relative test, because absolute
//     sharpness depends on the scene and the camera), or
//   - it barely moved: the median displacement of corners
//     (goodFeaturesToTrack) tracked by pyramidal Lucas–Kanade from the last
//     kept keyframe is below min_parallax_px.
// A frame where too few corners can be tracked from the last keyframe is
// kept (the view changed too much to measure; better one keyframe too many).
// Too-large parallax, the dissertation's third cause, cannot be repaired by
// dropping frames: a kept frame that moved more than max_parallax_fraction
// of the image width since the last keyframe (or lost the track) is flagged
// "large parallax", and the frames stage warns that the matching may fail
// there and a denser sequence would help.
// "Too few" is absolute and relative: see min_tracked_fraction.
// The first sharp frame is always kept. Deterministic: no randomness, and
// OpenCV's per-point tracking does not depend on its thread count.
//
// Frames are analysed in grey, downscaled to at most max_analysis_width
// pixels; parallax is reported in pixels of the original frames.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace v2m::pipeline {

struct KeyframeOptions {
  double blur_ratio = 0.5;       // blurred: sharpness < blur_ratio · median sharpness
  double min_parallax_px = 8.0;  // near-duplicate: median flow below this since the last keyframe
  double max_parallax_fraction = 0.25;  // "large parallax": median flow above this × image width
  int max_analysis_width = 1280;
  int max_corners = 400;
  double corner_quality = 0.01;
  double min_corner_distance_px = 8.0;  // at analysis scale
  // Fewer tracked corners than min_tracked, or than min_tracked_fraction of
  // the corners found: parallax unknown (a cut, a fast turn), frame kept.
  // The fraction matters: between unrelated images ~10 % of the tracks still
  // pass the round trip by converging to the same wrong place both ways.
  int min_tracked = 20;
  double min_tracked_fraction = 0.4;
  double max_forward_backward_px = 1.0;  // tracks failing the round trip are ignored
  // Throws InvalidArgument naming the bad field.
  void Check() const;
};

struct KeyframeDecision {
  int index = 0;
  double sharpness = 0;    // variance of the Laplacian (analysis scale)
  double parallax_px = 0;  // median flow from the last keyframe; NaN when not measured
  int tracked = 0;         // corners tracked for parallax_px
  bool kept = false;
  std::string reason;  // first, blurred, parallax, too little parallax, large parallax, lost track
};

// The grey, downscaled image the selector analyses, and its scale (≤ 1).
cv::Mat AnalysisImage(const cv::Mat& image, const KeyframeOptions& options, double* scale = nullptr);

// Variance of the Laplacian of AnalysisImage(image).
double Sharpness(const cv::Mat& image, const KeyframeOptions& options);

// Median displacement (original pixels) of the corners of `from` tracked into
// `to`; NaN when fewer than options.min_tracked survive. `tracked` receives
// the number that did.
double MedianFlowDisplacement(const cv::Mat& from, const cv::Mat& to,
                              const KeyframeOptions& options, int* tracked = nullptr);

// Streaming selection (a video is decoded twice: once for every frame's
// sharpness and their median, then once through Offer).
class KeyframeSelector {
 public:
  KeyframeSelector(const KeyframeOptions& options, double median_sharpness);
  // Frames in order; `sharpness` as Sharpness() gave it in the first pass.
  KeyframeDecision Offer(int index, const cv::Mat& image, double sharpness);

 private:
  KeyframeOptions options_;
  double median_sharpness_;
  cv::Mat last_keyframe_;  // analysis image
};

// Both passes over frames held in memory.
std::vector<KeyframeDecision> SelectKeyframes(const std::vector<cv::Mat>& frames,
                                              const KeyframeOptions& options);

// The median (mean of the two middle values for an even count); 0 when empty.
double Median(std::vector<double> values);

}  // namespace v2m::pipeline
