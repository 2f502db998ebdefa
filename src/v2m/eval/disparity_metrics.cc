#include "v2m/eval/disparity_metrics.h"

#include "v2m/core/error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <string>

namespace v2m::eval {

namespace {

std::string SizeText(const cv::Mat& m) { return v2m::SizeText(m.cols, m.rows); }

}  // namespace

void DisparityEvalOptions::Check() const {
  if (!(truth_scale > 0) || !std::isfinite(truth_scale))
    throw InvalidArgument("disparity evaluation: truth_scale must be > 0, got " + std::to_string(truth_scale));
  if (!(estimate_scale > 0) || !std::isfinite(estimate_scale))
    throw InvalidArgument("disparity evaluation: estimate_scale must be > 0, got " + std::to_string(estimate_scale));
  for (double t : thresholds) {
    if (!(t >= 0) || !std::isfinite(t))
      throw InvalidArgument("disparity evaluation: threshold " + std::to_string(t) + " must be finite and >= 0");
  }
  if (border < 0) throw InvalidArgument("disparity evaluation: border must be >= 0, got " + std::to_string(border));
}

cv::Mat DisparityToFloat(const cv::Mat& stored, double scale, bool zero_is_unknown) {
  if (stored.channels() != 1) {
    throw InvalidArgument("disparity map: expected one channel, got " + std::to_string(stored.channels()));
  }
  const int depth = stored.depth();
  if (depth != CV_8U && depth != CV_16U && depth != CV_32F && depth != CV_64F) {
    throw InvalidArgument("disparity map: expected 8-bit, 16-bit, float or double values");
  }
  cv::Mat out;
  stored.convertTo(out, CV_32F);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inv = static_cast<float>(1.0 / scale);
  for (int y = 0; y < out.rows; ++y) {
    float* row = out.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x) {
      const float v = row[x];
      row[x] = (!std::isfinite(v) || v < 0 || (zero_is_unknown && v == 0)) ? nan : v * inv;
    }
  }
  return out;
}

DisparityEvaluation EvaluateDisparity(const cv::Mat& estimate, const cv::Mat& truth,
                                      const DisparityEvalOptions& options, const cv::Mat& mask) {
  options.Check();
  if (truth.empty()) throw InvalidArgument("disparity evaluation: the ground truth is empty");
  if (estimate.size() != truth.size()) {
    throw InvalidArgument("disparity evaluation: the estimate is " + SizeText(estimate) + " but the ground truth is " +
                          SizeText(truth));
  }
  if (!mask.empty() && (mask.size() != truth.size() || mask.type() != CV_8UC1)) {
    throw InvalidArgument("disparity evaluation: the mask must be 8-bit, one channel, " + SizeText(truth) +
                          "; got " + SizeText(mask));
  }
  const cv::Mat gt = DisparityToFloat(truth, options.truth_scale, /*zero_is_unknown=*/true);
  const cv::Mat est = DisparityToFloat(estimate, options.estimate_scale, options.estimate_zero_is_unknown);

  DisparityEvaluation e;
  std::vector<double> errors;
  std::vector<std::int64_t> bad(options.thresholds.size(), 0);
  const int b = options.border;
  for (int y = b; y < gt.rows - b; ++y) {
    const float* g = gt.ptr<float>(y);
    const float* d = est.ptr<float>(y);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    for (int x = b; x < gt.cols - b; ++x) {
      if (std::isnan(g[x]) || (m && m[x] == 0)) continue;
      ++e.evaluated_pixels;
      if (std::isnan(d[x])) continue;
      ++e.valid_pixels;
      const double err = std::abs(static_cast<double>(d[x]) - g[x]);
      errors.push_back(err);
      for (std::size_t k = 0; k < bad.size(); ++k) bad[k] += err > options.thresholds[k];
    }
  }
  const auto ratio = [](double a, std::int64_t n) { return n > 0 ? a / static_cast<double>(n) : 0.0; };
  e.density = ratio(static_cast<double>(e.valid_pixels), e.evaluated_pixels);
  e.error = Summarize(errors);
  const std::int64_t missing = e.evaluated_pixels - e.valid_pixels;
  for (std::size_t k = 0; k < bad.size(); ++k) {
    e.rates.push_back({options.thresholds[k], bad[k], ratio(static_cast<double>(bad[k] + missing), e.evaluated_pixels),
                       ratio(static_cast<double>(bad[k]), e.valid_pixels)});
  }
  return e;
}

nlohmann::json ToJson(const DisparityEvaluation& e) {
  nlohmann::json rates = nlohmann::json::array();
  for (const auto& r : e.rates) {
    rates.push_back({{"threshold", r.threshold}, {"bad", r.bad}, {"bad_all", r.bad_all}, {"bad_valid", r.bad_valid}});
  }
  return {{"evaluated_pixels", e.evaluated_pixels}, {"valid_pixels", e.valid_pixels}, {"density", e.density},
          {"error", ToJson(e.error)}, {"bad", rates}};
}

}  // namespace v2m::eval
