#include "v2m/dense/exposure_gain.h"

#include "v2m/core/error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace v2m::dense {

namespace {

// Mean over the window centred on the nearest pixel to x; < 0 when the window
// leaves the image.
double WindowMean(const cv::Mat& integral, const Vec2d& x, int half, int width, int height) {
  const int u = static_cast<int>(std::lround(x.x())), v = static_cast<int>(std::lround(x.y()));
  if (u - half < 0 || v - half < 0 || u + half >= width || v + half >= height) return -1;
  const int x0 = u - half, y0 = v - half, x1 = u + half + 1, y1 = v + half + 1;
  const double sum = integral.at<double>(y1, x1) - integral.at<double>(y0, x1) - integral.at<double>(y1, x0) +
                     integral.at<double>(y0, x0);
  const int side = 2 * half + 1;
  return sum / (side * side);
}

}  // namespace

double ExposureGain(const cv::Mat& ref, const cv::Mat& view, const std::vector<Vec2d>& ref_px,
                    const std::vector<Vec2d>& view_px, const ExposureGainOptions& o) {
  if (ref.empty() || ref.type() != CV_8UC1 || view.empty() || view.type() != CV_8UC1)
    throw InvalidArgument("ExposureGain: expected two non-empty 8-bit grey images");
  if (ref_px.size() != view_px.size())
    throw InvalidArgument("ExposureGain: " + std::to_string(ref_px.size()) + " reference projections for " +
                          std::to_string(view_px.size()) + " in the view");
  if (o.window < 1 || o.window % 2 == 0) throw InvalidArgument("ExposureGain: window must be odd and ≥ 1");
  cv::Mat ir, iv;
  cv::integral(ref, ir, CV_64F);
  cv::integral(view, iv, CV_64F);
  std::vector<double> ratios;
  ratios.reserve(ref_px.size());
  for (std::size_t i = 0; i < ref_px.size(); ++i) {
    const double a = WindowMean(ir, ref_px[i], o.window / 2, ref.cols, ref.rows);
    const double b = WindowMean(iv, view_px[i], o.window / 2, view.cols, view.rows);
    if (a < 8 || b < 8 || a > 247 || b > 247) continue;  // outside, dark or saturated
    ratios.push_back(a / b);
  }
  if (static_cast<int>(ratios.size()) < std::max(o.min_points, 1)) return 1;
  const auto mid = ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2);
  std::nth_element(ratios.begin(), mid, ratios.end());
  return std::clamp(*mid, o.min_gain, o.max_gain);
}

cv::Mat ApplyGain(const cv::Mat& grey, double gain) {
  if (gain == 1) return grey;
  cv::Mat out;
  grey.convertTo(out, CV_8U, gain);  // rounds and saturates
  return out;
}

}  // namespace v2m::dense
