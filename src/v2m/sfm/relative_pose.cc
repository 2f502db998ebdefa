#include "v2m/sfm/relative_pose.h"

#include "v2m/core/error.h"
#include "v2m/sfm/bearing_vectors.h"
#include "v2m/sfm/triangulation.h"

#include <opengv/relative_pose/CentralRelativeAdapter.hpp>
#include <opengv/sac_problems/relative_pose/CentralRelativePoseSacProblem.hpp>
#include <opengv/sac_problems/relative_pose/RotationOnlySacProblem.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <limits>
#include <cmath>

namespace v2m::sfm {
namespace {

using EssentialProblem = opengv::sac_problems::relative_pose::CentralRelativePoseSacProblem;
using RotationProblem = opengv::sac_problems::relative_pose::RotationOnlySacProblem;

// OpenGV's (R12, t12): X1 = R12·X2 + t12. Ours: X2 = R·X1 + t.
Pose FromOpenGv(const opengv::transformation_t& T) {
  const Mat3d R12 = T.block<3, 3>(0, 0);
  const Vec3d t12 = T.col(3).normalized();
  return {R12.transpose(), -R12.transpose() * t12};
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Keeps the inliers that triangulate in front of both cameras; returns their
// triangulation angles (degrees).
std::vector<double> CheiralInliers(const std::vector<Vec3d>& b1, const std::vector<Vec3d>& b2, const Pose& pose,
                                   double max_error_rad, std::vector<int>& inliers) {
  TriangulationOptions tri;
  tri.min_angle_deg = 0;
  tri.max_error_rad = max_error_rad;
  tri.refine_iterations = 2;
  std::vector<int> kept;
  std::vector<double> angles;
  for (int i : inliers) {
    const ViewRay r1 = MakeRay(Pose{}, b1[i]), r2 = MakeRay(pose, b2[i]);
    if (AngleBetween(r1.direction, r2.direction) <= max_error_rad) {
      kept.push_back(i);  // parallel within the noise: at infinity, consistent with the pose
      angles.push_back(AngleBetween(r1.direction, r2.direction) * 180 / 3.14159265358979323846);
      continue;
    }
    const TriangulatedPoint p = TriangulatePoint({r1, r2}, tri);
    if (p.ok() && p.inlier_views.size() == 2) {
      kept.push_back(i);
      angles.push_back(p.angle_deg);
    }
  }
  inliers = kept;
  return angles;
}

// The angular Sampson error of f1 ↔ f2 under E = [t]× R (f2ᵀ E f1 = 0 for
// X2 = R X1 + t): the epipolar residual over its gradient in the tangent
// planes of both bearings — to first order the angle by which the rays miss
// each other, the error of an optimal two-view triangulation.
double SampsonAngle(const Mat3d& E, const Vec3d& f1, const Vec3d& f2) {
  const Vec3d Ef1 = E * f1, Etf2 = E.transpose() * f2;
  const double e = f2.dot(Ef1);
  const double g = (Ef1 - f2.dot(Ef1) * f2).squaredNorm() + (Etf2 - f1.dot(Etf2) * f1).squaredNorm();
  return g > 0 ? e / std::sqrt(g) : 0;
}

Mat3d Skew(const Vec3d& v) {
  Mat3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// The pose moved by δ = (ω, a, b): R ← exp(ω) R, t ← t + a e1 + b e2 (then
// normalised), with e1, e2 ⟂ t: five degrees of freedom.
Pose Perturbed(const Pose& pose, const Eigen::Matrix<double, 5, 1>& d) {
  const Vec3d w = d.head<3>();
  const Mat3d dR = w.norm() > 0 ? Mat3d(Eigen::AngleAxisd(w.norm(), w.normalized())) : Mat3d::Identity();
  const Vec3d e1 = pose.t.unitOrthogonal(), e2 = pose.t.normalized().cross(e1);
  return {dR * pose.R, (pose.t.normalized() + d(3) * e1 + d(4) * e2).normalized()};
}

Eigen::VectorXd SampsonResiduals(const std::vector<Vec3d>& b1, const std::vector<Vec3d>& b2,
                                 const std::vector<int>& inliers, const Pose& pose) {
  const Mat3d E = Skew(pose.t) * pose.R;
  Eigen::VectorXd r(inliers.size());
  for (std::size_t k = 0; k < inliers.size(); ++k) r(k) = SampsonAngle(E, b1[inliers[k]], b2[inliers[k]]);
  return r;
}

std::vector<int> SampsonInliers(const std::vector<Vec3d>& b1, const std::vector<Vec3d>& b2, const Pose& pose,
                                double threshold) {
  const Mat3d E = Skew(pose.t) * pose.R;
  std::vector<int> inliers;
  for (int i = 0; i < static_cast<int>(b1.size()); ++i)
    if (std::abs(SampsonAngle(E, b1[i], b2[i])) <= threshold) inliers.push_back(i);
  return inliers;
}

// MSAC over OpenGV's 5-point hypotheses (each disambiguated on 3 more
// correspondences by OpenGV's computeModelCoefficients): the score is the sum
// of the squared Sampson angles truncated at the threshold, so that among
// models with similar inlier counts the one that fits better wins (with a
// focal length 10 % off, plain inlier counting stopped at a wrong model that
// explained 95 % of a near-planar aerial scene). At least kMinIterations
// hypotheses, then the usual adaptive count. Samples come from a SplitMix64
// stream of the seed.
constexpr int kMinIterations = 50;

bool SampleEssential(EssentialProblem& problem, const std::vector<Vec3d>& b1, const std::vector<Vec3d>& b2,
                     double threshold, const RansacOptions& options, Pose& best_pose, std::vector<int>& inliers) {
  const int n = static_cast<int>(b1.size());
  const int sample_size = problem.getSampleSize();
  std::uint64_t state = options.seed;
  auto next = [&state] {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  const double t2 = threshold * threshold;
  double best_score = std::numeric_limits<double>::infinity();
  int best_inliers = 0;
  double needed = options.max_iterations;
  for (int it = 0; it < options.max_iterations && (it < kMinIterations || it < needed); ++it) {
    for (int k = 0; k < sample_size; ++k) std::swap(order[k], order[k + static_cast<int>(next() % (n - k))]);
    const std::vector<int> sample(order.begin(), order.begin() + sample_size);
    opengv::transformation_t model;
    if (!problem.computeModelCoefficients(sample, model) || !model.allFinite()) continue;
    const Pose pose = FromOpenGv(model);
    const Mat3d E = Skew(pose.t) * pose.R;
    double score = 0;
    int count = 0;
    for (int i = 0; i < n && score < best_score; ++i) {
      const double e2 = std::pow(SampsonAngle(E, b1[i], b2[i]), 2);
      score += std::min(e2, t2);
      count += e2 <= t2;
    }
    if (!(score < best_score)) continue;
    best_score = score, best_pose = pose, best_inliers = count;
    const double w = static_cast<double>(count) / n;
    const double p_bad = std::clamp(1 - std::pow(w, sample_size), 1e-12, 1 - 1e-12);
    needed = std::log(1 - options.probability) / std::log(p_bad);
  }
  if (best_inliers < sample_size) return false;
  inliers = SampsonInliers(b1, b2, best_pose, threshold);
  return true;
}

}  // namespace

Pose RefineRelativePose(const std::vector<Vec3d>& bearings1, const std::vector<Vec3d>& bearings2,
                        const std::vector<int>& inliers, const Pose& start, int iterations) {
  if (inliers.size() < 6 || !(start.t.norm() > 0)) return start;
  Pose pose{start.R, start.t.normalized()};
  Eigen::VectorXd r = SampsonResiduals(bearings1, bearings2, inliers, pose);
  double cost = r.squaredNorm();
  for (int it = 0; it < iterations; ++it) {
    // Central differences: five parameters, cheap residuals.
    Eigen::MatrixXd J(r.size(), 5);
    const double h = 1e-7;
    for (int j = 0; j < 5; ++j) {
      Eigen::Matrix<double, 5, 1> d = Eigen::Matrix<double, 5, 1>::Zero();
      d(j) = h;
      J.col(j) = (SampsonResiduals(bearings1, bearings2, inliers, Perturbed(pose, d)) -
                  SampsonResiduals(bearings1, bearings2, inliers, Perturbed(pose, -d))) / (2 * h);
    }
    const Eigen::Matrix<double, 5, 1> step = (J.transpose() * J).ldlt().solve(-J.transpose() * r);
    if (!step.allFinite()) break;
    bool improved = false;
    for (double scale = 1; scale > 1e-3 && !improved; scale *= 0.5) {
      const Pose candidate = Perturbed(pose, scale * step);
      const Eigen::VectorXd rc = SampsonResiduals(bearings1, bearings2, inliers, candidate);
      if (rc.squaredNorm() < cost) pose = candidate, r = rc, cost = rc.squaredNorm(), improved = true;
    }
    if (!improved || step.norm() < 1e-12) break;
  }
  return pose;
}

void RelativePoseOptions::Check() const {
  ransac.Check();
  if (min_inliers < 5) throw InvalidArgument("relative pose minimum inliers " + std::to_string(min_inliers) + ": expected >= 5");
  if (!(min_median_parallax_deg >= 0))
    throw InvalidArgument("relative pose minimum parallax " + std::to_string(min_median_parallax_deg) + " deg: expected >= 0");
  if (!(max_rotation_inlier_ratio > 0))
    throw InvalidArgument("relative pose rotation inlier ratio " + std::to_string(max_rotation_inlier_ratio) +
                          ": expected > 0");
}

const char* ToString(RelativePoseStatus status) {
  switch (status) {
    case RelativePoseStatus::kOk: return "ok";
    case RelativePoseStatus::kTooFewCorrespondences: return "too few correspondences";
    case RelativePoseStatus::kNoModel: return "no model found";
    case RelativePoseStatus::kTooFewInliers: return "too few inliers";
    case RelativePoseStatus::kPureRotation: return "pure rotation";
    case RelativePoseStatus::kSmallBaseline: return "baseline too small";
  }
  return "?";
}

RelativePose EstimateRelativePose(const std::vector<Vec3d>& bearings1, const std::vector<Vec3d>& bearings2,
                                  const RelativePoseOptions& options) {
  options.Check();
  if (bearings1.size() != bearings2.size())
    throw InvalidArgument("relative pose: " + std::to_string(bearings1.size()) + " and " +
                          std::to_string(bearings2.size()) + " bearing vectors: expected correspondences");
  RelativePose out;
  const int n = static_cast<int>(bearings1.size());
  if (n < std::max(8, options.min_inliers)) {
    out.status = RelativePoseStatus::kTooFewCorrespondences;
    out.message = std::to_string(n) + " correspondences, at least " + std::to_string(std::max(8, options.min_inliers)) +
                  " needed";
    return out;
  }
  const opengv::bearingVectors_t f1(bearings1.begin(), bearings1.end()), f2(bearings2.begin(), bearings2.end());
  opengv::relative_pose::CentralRelativeAdapter adapter(f1, f2);
  const double angle = options.ransac.InlierAngle();

  auto problem = std::make_shared<EssentialProblem>(
      adapter, options.solver == FivePointSolver::kNister ? EssentialProblem::NISTER : EssentialProblem::STEWENIUS);
  // The Sampson angle is the combined miss of both rays: √2 k σ_ang.
  const double sampson_threshold = std::sqrt(2.0) * angle;
  std::vector<int> inliers;
  if (!SampleEssential(*problem, bearings1, bearings2, sampson_threshold, options.ransac, out.pose, inliers)) {
    out.status = RelativePoseStatus::kNoModel;
    out.message = "the 5-point RANSAC found no essential matrix";
    return out;
  }
  // Refine on the inliers, re-select, refine once more.
  for (int round = 0; round < 2 && static_cast<int>(inliers.size()) >= 8; ++round) {
    out.pose = RefineRelativePose(bearings1, bearings2, inliers, out.pose);
    inliers = SampsonInliers(bearings1, bearings2, out.pose, sampson_threshold);
  }
  // Cheirality: the Sampson error does not see the sign of t; keep the sign
  // that puts more inliers in front of both cameras.
  std::vector<int> flipped_inliers = inliers;
  const Pose flipped{out.pose.R, -out.pose.t};
  std::vector<double> angles = CheiralInliers(bearings1, bearings2, out.pose, sampson_threshold, inliers);
  const std::vector<double> flipped_angles =
      CheiralInliers(bearings1, bearings2, flipped, sampson_threshold, flipped_inliers);
  if (flipped_inliers.size() > inliers.size()) out.pose = flipped, inliers = flipped_inliers, angles = flipped_angles;
  out.inliers = inliers;
  out.median_parallax_deg = Median(angles);
  const int n_inliers = static_cast<int>(inliers.size());

  // The rotation-only model: one rotation explains a pure rotation (or a
  // baseline too small for the depth) within the noise. Its residual is the
  // angle between the two rays, the noise of both views: √2 k σ_ang.
  auto rotation = std::make_shared<RotationProblem>(adapter);
  opengv::rotation_t R;
  std::vector<int> rotation_inliers;
  RansacOptions rotation_ransac = options.ransac;
  rotation_ransac.seed ^= 0x5a17f00dull;
  if (RunRansac(rotation, CosineDistance(std::sqrt(2.0) * angle), rotation_ransac, R, rotation_inliers))
    out.rotation_inliers = static_cast<int>(rotation_inliers.size());

  const bool rotation_explains = out.rotation_inliers >= options.max_rotation_inlier_ratio * n_inliers;
  if (n_inliers < options.min_inliers) {
    out.status = RelativePoseStatus::kTooFewInliers;
    out.message = std::to_string(n_inliers) + " of " + std::to_string(n) + " correspondences are inliers, at least " +
                  std::to_string(options.min_inliers) + " needed";
  } else if (out.median_parallax_deg < options.min_median_parallax_deg) {
    out.status = rotation_explains ? RelativePoseStatus::kPureRotation : RelativePoseStatus::kSmallBaseline;
    out.message = "median triangulation angle " + std::to_string(out.median_parallax_deg) + " deg, at least " +
                  std::to_string(options.min_median_parallax_deg) + " needed; a rotation alone explains " +
                  std::to_string(out.rotation_inliers) + " correspondences, the pose " + std::to_string(n_inliers);
  } else {
    out.status = RelativePoseStatus::kOk;
  }
  return out;
}

}  // namespace v2m::sfm
