#include "v2m/sfm/relative_pose.h"

#include "v2m/core/error.h"
#include "v2m/sfm/triangulation.h"

#include <opengv/relative_pose/CentralRelativeAdapter.hpp>
#include <opengv/relative_pose/methods.hpp>
#include <opengv/sac_problems/relative_pose/CentralRelativePoseSacProblem.hpp>
#include <opengv/sac_problems/relative_pose/RotationOnlySacProblem.hpp>

#include <algorithm>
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
    const TriangulatedPoint p = TriangulatePoint({MakeRay(Pose{}, b1[i]), MakeRay(pose, b2[i])}, tri);
    if (p.status == TriangulationStatus::kOk && p.inlier_views.size() == 2) {
      kept.push_back(i);
      angles.push_back(p.angle_deg);
    } else if (p.status == TriangulationStatus::kSmallAngle && p.inlier_views.size() == 2) {
      kept.push_back(i);  // rays (numerically) parallel: at infinity, consistent with the pose
      angles.push_back(0);
    }
  }
  inliers = kept;
  return angles;
}

}  // namespace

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
  const double threshold = 2 * CosineDistance(angle);

  auto problem = std::make_shared<EssentialProblem>(
      adapter, options.solver == FivePointSolver::kNister ? EssentialProblem::NISTER : EssentialProblem::STEWENIUS);
  opengv::transformation_t model;
  std::vector<int> inliers;
  if (!RunRansac(problem, threshold, options.ransac, model, inliers)) {
    out.status = RelativePoseStatus::kNoModel;
    out.message = "the 5-point RANSAC found no essential matrix";
    return out;
  }
  // Refine on the inliers, re-select, refine once more.
  for (int round = 0; round < 2 && static_cast<int>(inliers.size()) >= 8; ++round) {
    opengv::transformation_t refined;
    problem->optimizeModelCoefficients(inliers, model, refined);
    if (!refined.allFinite() || !(refined.col(3).norm() > 0)) break;
    model = refined;
    problem->selectWithinDistance(model, threshold, inliers);
  }
  out.pose = FromOpenGv(model);
  const std::vector<double> angles = CheiralInliers(bearings1, bearings2, out.pose, std::sqrt(2.0) * angle, inliers);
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

  if (n_inliers < options.min_inliers) {
    out.status = RelativePoseStatus::kTooFewInliers;
    out.message = std::to_string(n_inliers) + " of " + std::to_string(n) + " correspondences are inliers, at least " +
                  std::to_string(options.min_inliers) + " needed";
  } else if (out.rotation_inliers >= options.max_rotation_inlier_ratio * n_inliers) {
    out.status = RelativePoseStatus::kPureRotation;
    out.message = "a rotation alone explains " + std::to_string(out.rotation_inliers) + " correspondences, the pose " +
                  std::to_string(n_inliers);
  } else if (out.median_parallax_deg < options.min_median_parallax_deg) {
    out.status = RelativePoseStatus::kSmallBaseline;
    out.message = "median triangulation angle " + std::to_string(out.median_parallax_deg) + " deg, at least " +
                  std::to_string(options.min_median_parallax_deg) + " needed";
  } else {
    out.status = RelativePoseStatus::kOk;
  }
  return out;
}

}  // namespace v2m::sfm
