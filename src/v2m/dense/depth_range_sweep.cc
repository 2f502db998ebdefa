#include "v2m/dense/depth_range_sweep.h"

#include "v2m/core/error.h"
#include "v2m/core/projection.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace v2m::dense {

namespace {

// The camera of the image resized by 1/s (pixel (0,0) = centre of the
// top-left pixel: x' = (x + 0.5)/s − 0.5).
Mat34d ScaledCamera(const Mat34d& P, double s) {
  Mat3d A = Mat3d::Identity();
  A(0, 0) = A(1, 1) = 1 / s;
  A(0, 2) = A(1, 2) = 0.5 / s - 0.5;
  return A * NormalizeCamera(P);
}

cv::Mat Shrink(const cv::Mat& grey, int s) {
  cv::Mat out;
  cv::resize(grey, out, cv::Size(std::max(1, grey.cols / s), std::max(1, grey.rows / s)), 0, 0, cv::INTER_AREA);
  return out;
}

double Percentile(std::vector<double>& v, double q) {
  const auto k = static_cast<std::ptrdiff_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

}  // namespace

DepthRange DepthRangeFromSweep(const cv::Mat& ref_grey, const Mat34d& P0, const std::vector<cv::Mat>& neighbours,
                               const std::vector<Mat34d>& Pk, const DepthRange& wide, const PlaneSweepOptions& sweep,
                               const SweepRangeOptions& o) {
  if (neighbours.size() != Pk.size() || neighbours.empty())
    throw InvalidArgument("DepthRangeFromSweep: one camera per neighbour image, at least one");
  if (o.scale < 1) throw InvalidArgument("DepthRangeFromSweep: scale must be ≥ 1");
  const double s = o.scale;
  const cv::Mat ref = Shrink(ref_grey, o.scale);
  const Mat34d Q0 = ScaledCamera(P0, s);
  const ReferenceView reference(Q0);
  std::vector<SweepView> views;
  std::vector<Mat34d> Qk;
  std::vector<Vec2d> sizes;
  for (std::size_t k = 0; k < neighbours.size(); ++k) {
    Qk.push_back(ScaledCamera(Pk[k], s));
    views.push_back({Shrink(neighbours[k], o.scale), ViewTransfer::Between(reference, Qk.back())});
    sizes.emplace_back(views.back().grey.cols, views.back().grey.rows);
  }
  int S = 0;
  try {
    S = std::clamp(EpipolarLabelCount(Q0, ref.cols, ref.rows, Qk, sizes, wide, 1, "coarse sweep"), 2, o.max_labels);
  } catch (const GeometryError&) {
    return wide;  // no epipolar segment inside a neighbour: nothing to narrow by
  }
  const InverseDepthLabels labels(wide.d_min, wide.d_max, S);
  PlaneSweepOptions plain = sweep;
  plain.offset = 0;  // no prior term here
  if (views.size() == 1) plain.aggregation.k0 = 0;  // one view must do (as in multiview.cc)
  const CostVolume costs = PlaneSweep(ref, views, labels, plain);

  cv::Mat grey, mean, sq;
  ref.convertTo(grey, CV_32F);
  cv::boxFilter(grey, mean, CV_32F, cv::Size(5, 5));
  cv::boxFilter(grey.mul(grey), sq, CV_32F, cv::Size(5, 5));
  const float limit = static_cast<float>(o.min_contrast * o.min_contrast);
  std::vector<double> depths;
  for (int y = 0; y < ref.rows; ++y)
    for (int x = 0; x < ref.cols; ++x) {
      const float mu = mean.at<float>(y, x);
      if (sq.at<float>(y, x) - mu * mu < limit) continue;
      const std::uint16_t* c = costs.pixel(x, y);
      const int best = static_cast<int>(std::min_element(c, c + labels.count()) - c);
      if (c[best] >= kMaxCost) continue;
      int second = kMaxCost;
      for (int j = 0; j < labels.count(); ++j)
        if (std::abs(j - best) > 1) second = std::min<int>(second, c[j]);
      if (c[best] > o.max_ratio * second) continue;
      depths.push_back(labels.Depth(best));
    }
  if (static_cast<int>(depths.size()) < o.min_pixels) return wide;
  DepthRange r = wide;
  r.d_min = std::max(wide.d_min, o.margin_near * Percentile(depths, o.low_percentile));
  r.d_max = std::min(wide.d_max, o.margin_far * Percentile(depths, o.high_percentile));
  r.median = Percentile(depths, 0.5);
  if (!(r.d_min < r.d_max)) return wide;
  return r;
}

}  // namespace v2m::dense
