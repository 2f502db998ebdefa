#include "v2m/sfm/track_reacquisition.h"

#include "v2m/core/error.h"
#include "v2m/core/types.h"

#include <Eigen/SVD>
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace v2m::sfm {
namespace {

void Require(bool ok, const char* field, const std::string& value, const char* expected) {
  if (!ok)
    throw InvalidArgument(std::string("ReacquisitionOptions.") + field + " = " + value + ": expected " + expected);
}

// ORB's patch is 31 px; with upright descriptors and a 7×7 smoothing the
// samples stay within 15 + 3 px of the point, so 20 px of border is enough
// (OpenCV pads its pyramid by this much).
constexpr int kOrbPatch = 31;
constexpr int kOrbBorder = 20;

// SplitMix64: a small, portable generator (std:: distributions differ
// between standard libraries, and the samples must not).
class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  int Below(int n) { return static_cast<int>(Next() % static_cast<std::uint64_t>(n)); }

 private:
  std::uint64_t state_;
};

// Hartley normalisation: centroid to the origin, mean distance √2.
Mat3d NormalisingTransform(const std::vector<cv::Point2f>& p) {
  Vec2d c = Vec2d::Zero();
  for (const cv::Point2f& q : p) c += Vec2d(q.x, q.y);
  c /= static_cast<double>(p.size());
  double mean = 0;
  for (const cv::Point2f& q : p) mean += (Vec2d(q.x, q.y) - c).norm();
  mean /= static_cast<double>(p.size());
  const double s = mean > 0 ? std::sqrt(2.0) / mean : 1.0;
  Mat3d T;
  T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return T;
}

Vec3d Homogeneous(const cv::Point2f& p) { return {p.x, p.y, 1.0}; }

// Least-squares fundamental matrix of the correspondences `idx` (≥ 8), rank 2.
bool FitFundamental(const std::vector<Vec3d>& na, const std::vector<Vec3d>& nb, const std::vector<int>& idx,
                    const Mat3d& Ta, const Mat3d& Tb, Mat3d* F) {
  Eigen::Matrix<double, Eigen::Dynamic, 9> A(idx.size(), 9);
  for (std::size_t r = 0; r < idx.size(); ++r) {
    const Vec3d& x = na[idx[r]];
    const Vec3d& y = nb[idx[r]];
    A.row(r) << y.x() * x.x(), y.x() * x.y(), y.x(), y.y() * x.x(), y.y() * x.y(), y.y(), x.x(), x.y(), 1.0;
  }
  const Eigen::Matrix<double, 9, 9> AtA = A.transpose() * A;
  const Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(AtA, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 9, 1> f = svd.matrixV().col(8);
  Mat3d Fn;
  Fn << f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7), f(8);
  Eigen::JacobiSVD<Mat3d> rank(Fn, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Vec3d sv = rank.singularValues();
  if (!(sv(0) > 0)) return false;
  sv(2) = 0;
  *F = Tb.transpose() * (rank.matrixU() * sv.asDiagonal() * rank.matrixV().transpose()) * Ta;
  return F->allFinite();
}

double SampsonSquared(const Mat3d& F, const Vec3d& x, const Vec3d& y) {
  const Vec3d Fx = F * x, Fty = F.transpose() * y;
  const double e = y.dot(Fx);
  const double d = Fx.x() * Fx.x() + Fx.y() * Fx.y() + Fty.x() * Fty.x() + Fty.y() * Fty.y();
  return d > 0 ? e * e / d : std::numeric_limits<double>::infinity();
}

std::vector<int> Inliers(const Mat3d& F, const std::vector<Vec3d>& a, const std::vector<Vec3d>& b, double t2) {
  std::vector<int> in;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (SampsonSquared(F, a[i], b[i]) < t2) in.push_back(static_cast<int>(i));
  return in;
}

}  // namespace

void ReacquisitionOptions::Check() const {
  Require(max_gap_frames >= 1, "max_gap_frames", std::to_string(max_gap_frames), ">= 1");
  Require(ratio > 0 && ratio <= 1, "ratio", std::to_string(ratio), "in (0, 1]");
  Require(max_hamming_distance >= 0 && max_hamming_distance <= 256, "max_hamming_distance",
          std::to_string(max_hamming_distance), "in [0, 256]");
  Require(std::isfinite(epipolar_threshold_px) && epipolar_threshold_px > 0, "epipolar_threshold_px",
          std::to_string(epipolar_threshold_px), "> 0");
  Require(min_correspondences >= 8, "min_correspondences", std::to_string(min_correspondences), ">= 8");
  Require(std::isfinite(max_refinement_shift_px) && max_refinement_shift_px > 0, "max_refinement_shift_px",
          std::to_string(max_refinement_shift_px), "> 0");
}

cv::Mat DescribePoints(const cv::Mat& grey, const std::vector<cv::Point2f>& points, std::vector<int>* described) {
  described->clear();
  std::vector<cv::KeyPoint> keypoints;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2f& p = points[i];
    if (p.x < kOrbBorder || p.y < kOrbBorder || p.x > grey.cols - 1 - kOrbBorder || p.y > grey.rows - 1 - kOrbBorder)
      continue;
    keypoints.emplace_back(p, static_cast<float>(kOrbPatch), 0.f, 0.f, 0, static_cast<int>(i));
  }
  cv::Mat descriptors;
  if (keypoints.empty()) return descriptors;
  // One level, the given (upright) keypoints: compute() only describes.
  const cv::Ptr<cv::ORB> orb =
      cv::ORB::create(static_cast<int>(keypoints.size()), 1.2f, 1, kOrbBorder, 0, 2, cv::ORB::HARRIS_SCORE, kOrbPatch);
  orb->compute(grey, keypoints, descriptors);
  for (const cv::KeyPoint& k : keypoints) described->push_back(k.class_id);
  return descriptors;
}

std::vector<DescriptorMatch> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                              const ReacquisitionOptions& o) {
  std::vector<DescriptorMatch> out;
  if (query.empty() || train.empty()) return out;
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_HAMMING).knnMatch(query, train, knn, 2);
  std::map<int, DescriptorMatch> best_by_train;
  for (const std::vector<cv::DMatch>& m : knn) {
    if (m.empty()) continue;
    const int d = static_cast<int>(std::lround(m[0].distance));
    if (d > o.max_hamming_distance) continue;
    if (m.size() > 1 && !(m[0].distance < o.ratio * m[1].distance)) continue;
    const DescriptorMatch match{m[0].queryIdx, m[0].trainIdx, d};
    auto [it, inserted] = best_by_train.emplace(match.train, match);
    if (!inserted && (d < it->second.distance || (d == it->second.distance && match.query < it->second.query)))
      it->second = match;
  }
  for (const auto& [train_row, match] : best_by_train) out.push_back(match);
  std::sort(out.begin(), out.end(), [](const DescriptorMatch& a, const DescriptorMatch& b) { return a.query < b.query; });
  return out;
}

std::vector<bool> EpipolarInliers(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b,
                                  double threshold_px, std::uint64_t seed) {
  const int n = static_cast<int>(a.size());
  std::vector<bool> mask(n, false);
  if (n < 8 || b.size() != a.size()) return mask;
  const Mat3d Ta = NormalisingTransform(a), Tb = NormalisingTransform(b);
  std::vector<Vec3d> ha(n), hb(n), na(n), nb(n);
  for (int i = 0; i < n; ++i) {
    ha[i] = Homogeneous(a[i]);
    hb[i] = Homogeneous(b[i]);
    na[i] = Ta * ha[i];
    nb[i] = Tb * hb[i];
  }
  const double t2 = threshold_px * threshold_px;
  SplitMix rng(seed);
  std::vector<int> best;
  constexpr int kMaxIterations = 2000;
  constexpr double kConfidence = 0.999;
  int needed = kMaxIterations;
  std::vector<int> sample(8);
  for (int it = 0; it < needed; ++it) {
    for (int k = 0; k < 8; ++k) {
      int s;
      do s = rng.Below(n);
      while (std::find(sample.begin(), sample.begin() + k, s) != sample.begin() + k);
      sample[k] = s;
    }
    Mat3d F;
    if (!FitFundamental(na, nb, sample, Ta, Tb, &F)) continue;
    std::vector<int> in = Inliers(F, ha, hb, t2);
    if (in.size() <= best.size()) continue;
    best = std::move(in);
    const double w = static_cast<double>(best.size()) / n;
    const double miss = 1 - std::pow(w, 8);
    if (miss <= 0) break;
    needed = std::min(kMaxIterations, static_cast<int>(std::ceil(std::log(1 - kConfidence) / std::log(miss))));
  }
  if (best.size() < 8) return mask;
  // Refit on all inliers (twice: the set grows a little as the fit improves).
  for (int round = 0; round < 2; ++round) {
    Mat3d F;
    if (!FitFundamental(na, nb, best, Ta, Tb, &F)) break;
    std::vector<int> in = Inliers(F, ha, hb, t2);
    if (in.size() < best.size()) break;
    best = std::move(in);
  }
  for (int i : best) mask[i] = true;
  return mask;
}

}  // namespace v2m::sfm
