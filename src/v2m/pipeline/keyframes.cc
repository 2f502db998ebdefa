#include "v2m/pipeline/keyframes.h"

#include "v2m/core/error.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace v2m::pipeline {

void KeyframeOptions::Check() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw InvalidArgument("keyframe option " + what);
  };
  require(blur_ratio >= 0 && blur_ratio < 1, "blur_ratio must be in [0, 1)");
  require(min_parallax_px >= 0, "min_parallax_px must be ≥ 0");
  require(max_parallax_fraction > 0, "max_parallax_fraction must be > 0");
  require(max_analysis_width >= 64, "max_analysis_width must be ≥ 64");
  require(max_corners >= 1, "max_corners must be ≥ 1");
  require(corner_quality > 0 && corner_quality < 1, "corner_quality must be in (0, 1)");
  require(min_corner_distance_px >= 0, "min_corner_distance_px must be ≥ 0");
  require(min_tracked >= 1, "min_tracked must be ≥ 1");
  require(min_tracked_fraction >= 0 && min_tracked_fraction <= 1,
          "min_tracked_fraction must be in [0, 1]");
  require(max_forward_backward_px > 0, "max_forward_backward_px must be > 0");
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + mid);
  return 0.5 * (lower + upper);
}

cv::Mat AnalysisImage(const cv::Mat& image, const KeyframeOptions& options, double* scale) {
  if (image.empty()) throw InvalidArgument("keyframe selection: empty frame");
  cv::Mat gray;
  if (image.channels() == 1) {
    gray = image;
  } else {
    cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  }
  if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);
  double s = 1;
  if (gray.cols > options.max_analysis_width) {
    s = static_cast<double>(options.max_analysis_width) / gray.cols;
    cv::Mat small;
    cv::resize(gray, small, cv::Size(), s, s, cv::INTER_AREA);
    gray = small;
  }
  if (scale) *scale = s;
  return gray;
}

namespace {

double LaplacianVariance(const cv::Mat& gray) {
  cv::Mat laplacian;
  cv::Laplacian(gray, laplacian, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(laplacian, mean, stddev);
  return stddev[0] * stddev[0];
}

// Median displacement in analysis pixels between two analysis images.
double MedianFlowAnalysis(const cv::Mat& from, const cv::Mat& to, const KeyframeOptions& o,
                          int* tracked) {
  // The frames stage names the file first (frames_stage.cc); this guards other callers.
  if (from.size() != to.size())
    throw InvalidArgument("keyframe selection: frames differ in size (analysis images " + std::to_string(from.cols) +
                          "x" + std::to_string(from.rows) + " and " + std::to_string(to.cols) + "x" +
                          std::to_string(to.rows) + ")");
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(from, corners, o.max_corners, o.corner_quality, o.min_corner_distance_px);
  std::vector<double> displacement;
  if (!corners.empty()) {
    std::vector<cv::Point2f> forward, backward;
    std::vector<unsigned char> ok_forward, ok_backward;
    std::vector<float> error;
    cv::calcOpticalFlowPyrLK(from, to, corners, forward, ok_forward, error);
    cv::calcOpticalFlowPyrLK(to, from, forward, backward, ok_backward, error);
    for (std::size_t i = 0; i < corners.size(); ++i) {
      if (!ok_forward[i] || !ok_backward[i]) continue;
      if (cv::norm(backward[i] - corners[i]) > o.max_forward_backward_px) continue;
      displacement.push_back(cv::norm(forward[i] - corners[i]));
    }
  }
  if (tracked) *tracked = static_cast<int>(displacement.size());
  const double needed = std::max<double>(o.min_tracked, o.min_tracked_fraction * corners.size());
  if (static_cast<double>(displacement.size()) < needed) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return Median(displacement);
}

}  // namespace

double Sharpness(const cv::Mat& image, const KeyframeOptions& options) {
  return LaplacianVariance(AnalysisImage(image, options));
}

double MedianFlowDisplacement(const cv::Mat& from, const cv::Mat& to,
                              const KeyframeOptions& options, int* tracked) {
  double scale = 1;
  const cv::Mat a = AnalysisImage(from, options, &scale);
  const cv::Mat b = AnalysisImage(to, options);
  return MedianFlowAnalysis(a, b, options, tracked) / scale;
}

KeyframeSelector::KeyframeSelector(const KeyframeOptions& options, double median_sharpness)
    : options_(options), median_sharpness_(median_sharpness) {
  options_.Check();
}

KeyframeDecision KeyframeSelector::Offer(int index, const cv::Mat& image, double sharpness) {
  KeyframeDecision d;
  d.index = index;
  d.sharpness = sharpness;
  d.parallax_px = std::numeric_limits<double>::quiet_NaN();
  if (sharpness < options_.blur_ratio * median_sharpness_) {
    d.reason = "blurred";
    return d;
  }
  double scale = 1;
  cv::Mat gray = AnalysisImage(image, options_, &scale);
  if (last_keyframe_.empty()) {
    d.kept = true;
    d.reason = "first";
  } else {
    d.parallax_px = MedianFlowAnalysis(last_keyframe_, gray, options_, &d.tracked) / scale;
    if (std::isnan(d.parallax_px)) {
      d.kept = true;
      d.reason = "lost track";
    } else {
      d.kept = d.parallax_px >= options_.min_parallax_px;
      d.reason = !d.kept ? "too little parallax"
                 : d.parallax_px > options_.max_parallax_fraction * gray.cols / scale ? "large parallax"
                                                                                  : "parallax";
    }
  }
  if (d.kept) {
    last_keyframe_ = gray.clone();  // the analysis image may share the caller's buffer
  }
  return d;
}

std::vector<KeyframeDecision> SelectKeyframes(const std::vector<cv::Mat>& frames,
                                              const KeyframeOptions& options) {
  options.Check();
  std::vector<double> sharpness;
  sharpness.reserve(frames.size());
  for (const cv::Mat& frame : frames) sharpness.push_back(Sharpness(frame, options));
  KeyframeSelector selector(options, Median(sharpness));
  std::vector<KeyframeDecision> decisions;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    decisions.push_back(selector.Offer(static_cast<int>(i), frames[i], sharpness[i]));
  }
  return decisions;
}

}  // namespace v2m::pipeline
