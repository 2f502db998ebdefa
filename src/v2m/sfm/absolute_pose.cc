#include "v2m/sfm/absolute_pose.h"

#include "v2m/core/error.h"

#include <opengv/absolute_pose/CentralAbsoluteAdapter.hpp>
#include <opengv/absolute_pose/methods.hpp>
#include <opengv/sac_problems/absolute_pose/AbsolutePoseSacProblem.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace v2m::sfm {
namespace {

using Problem = opengv::sac_problems::absolute_pose::AbsolutePoseSacProblem;

// OpenGV's (R, t): camera→world rotation and the camera centre.
Pose FromOpenGv(const opengv::transformation_t& T) {
  const Mat3d R = T.block<3, 3>(0, 0);
  return Pose::FromCenter(R.transpose(), T.col(3));
}

// (R, t) of OpenGV from a world→camera pose.
opengv::transformation_t ToOpenGv(const Pose& pose) {
  opengv::transformation_t T;
  T.block<3, 3>(0, 0) = pose.R.transpose();
  T.col(3) = pose.Center();
  return T;
}

// Residual of one correspondence: the unit ray to the point, in the tangent
// plane of the observed bearing (§A.2's angle error as a 2-vector).
struct AngularResidual {
  Eigen::Vector2d r;
  Eigen::Matrix<double, 2, 6> J;  // ∂r/∂(ω, v) for X_c ← (I + [ω]×) X_c + v
};

AngularResidual Residual(const Vec3d& bearing, const Vec3d& Xc) {
  const Vec3d e1 = bearing.unitOrthogonal(), e2 = bearing.cross(e1);
  const double rho = Xc.norm();
  const Vec3d u = Xc / rho;
  Eigen::Matrix<double, 2, 3> E;
  E.row(0) = e1.transpose();
  E.row(1) = e2.transpose();
  const Eigen::Matrix<double, 2, 3> dr_dX = E * (Mat3d::Identity() - u * u.transpose()) / rho;
  Mat3d skew;
  skew << 0, -Xc.z(), Xc.y(), Xc.z(), 0, -Xc.x(), -Xc.y(), Xc.x(), 0;
  AngularResidual out;
  out.r = Eigen::Vector2d(e1.dot(u), e2.dot(u));
  out.J.leftCols<3>() = -dr_dX * skew;
  out.J.rightCols<3>() = dr_dX;
  return out;
}

double Cost(const std::vector<Vec3d>& bearings, const std::vector<Vec3d>& points, const Pose& pose) {
  double c = 0;
  for (std::size_t i = 0; i < bearings.size(); ++i) {
    const Vec3d Xc = pose.Transform(points[i]);
    const Vec3d e1 = bearings[i].unitOrthogonal(), e2 = bearings[i].cross(e1);
    const Vec3d u = Xc.normalized();
    c += std::pow(e1.dot(u), 2) + std::pow(e2.dot(u), 2) + (bearings[i].dot(u) < 0 ? 4 : 0);
  }
  return c;
}

}  // namespace

Pose RefineAbsolutePose(const std::vector<Vec3d>& bearings, const std::vector<Vec3d>& points, const Pose& start,
                        int iterations) {
  if (bearings.size() != points.size())
    throw InvalidArgument("pose refinement: " + std::to_string(bearings.size()) + " bearing vectors and " +
                          std::to_string(points.size()) + " points: expected correspondences");
  if (bearings.size() < 4) return start;
  Pose pose = start;
  double cost = Cost(bearings, points, pose);
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (std::size_t i = 0; i < bearings.size(); ++i) {
      const AngularResidual a = Residual(bearings[i], pose.Transform(points[i]));
      H += a.J.transpose() * a.J;
      g += a.J.transpose() * a.r;
    }
    const Eigen::Matrix<double, 6, 1> step = H.ldlt().solve(-g);
    if (!step.allFinite()) break;
    // Halve the step until the cost goes down (Gauss–Newton with backtracking).
    bool improved = false;
    for (double scale = 1; scale > 1e-3 && !improved; scale *= 0.5) {
      const Eigen::Matrix<double, 6, 1> d = scale * step;
      const Vec3d w = d.head<3>();
      const Mat3d dR = w.norm() > 0 ? Mat3d(Eigen::AngleAxisd(w.norm(), w.normalized())) : Mat3d::Identity();
      const Pose candidate{dR * pose.R, dR * pose.t + d.tail<3>()};
      const double c = Cost(bearings, points, candidate);
      if (c < cost) pose = candidate, cost = c, improved = true;
    }
    if (!improved || step.norm() < 1e-12) break;
  }
  return pose;
}

void AbsolutePoseOptions::Check() const {
  ransac.Check();
  if (min_inliers < 4)
    throw InvalidArgument("absolute pose minimum inliers " + std::to_string(min_inliers) + ": expected >= 4");
}

const char* ToString(AbsolutePoseStatus status) {
  switch (status) {
    case AbsolutePoseStatus::kOk: return "ok";
    case AbsolutePoseStatus::kTooFewCorrespondences: return "too few 2D-3D correspondences";
    case AbsolutePoseStatus::kNoModel: return "no model found";
    case AbsolutePoseStatus::kTooFewInliers: return "too few inliers";
  }
  return "?";
}

AbsolutePose EstimateAbsolutePose(const std::vector<Vec3d>& bearings, const std::vector<Vec3d>& points,
                                  const AbsolutePoseOptions& options) {
  options.Check();
  if (bearings.size() != points.size())
    throw InvalidArgument("absolute pose: " + std::to_string(bearings.size()) + " bearing vectors and " +
                          std::to_string(points.size()) + " points: expected correspondences");
  AbsolutePose out;
  const int n = static_cast<int>(bearings.size());
  const int needed = std::max(6, options.min_inliers);
  if (n < needed) {
    out.status = AbsolutePoseStatus::kTooFewCorrespondences;
    out.message = std::to_string(n) + " correspondences, at least " + std::to_string(needed) + " needed";
    return out;
  }
  const opengv::bearingVectors_t f(bearings.begin(), bearings.end());
  const opengv::points_t p(points.begin(), points.end());
  opengv::absolute_pose::CentralAbsoluteAdapter adapter(f, p);
  const double threshold = CosineDistance(options.ransac.InlierAngle());
  auto problem = std::make_shared<Problem>(adapter, options.solver == P3PSolver::kGao ? Problem::GAO : Problem::KNEIP);
  opengv::transformation_t model;
  std::vector<int> inliers;
  if (!RunRansac(problem, threshold, options.ransac, model, inliers)) {
    out.status = AbsolutePoseStatus::kNoModel;
    out.message = "the P3P RANSAC found no pose";
    return out;
  }
  // EPnP on the inliers as a second start: keep it when it explains more.
  if (inliers.size() >= 6) {
    const opengv::transformation_t epnp = opengv::absolute_pose::epnp(adapter, inliers);
    if (epnp.allFinite() && problem->countWithinDistance(epnp, threshold) > static_cast<int>(inliers.size())) {
      model = epnp;
      problem->selectWithinDistance(model, threshold, inliers);
    }
  }
  // Refine on the inliers, re-select, refine again.
  Pose pose = FromOpenGv(model);
  for (int round = 0; round < 2 && inliers.size() >= 4; ++round) {
    std::vector<Vec3d> fb, pb;
    for (int i : inliers) fb.push_back(bearings[i]), pb.push_back(points[i]);
    pose = RefineAbsolutePose(fb, pb, pose);
    problem->selectWithinDistance(ToOpenGv(pose), threshold, inliers);
  }
  out.pose = pose;
  // Cheirality: the angular test already rejects points behind (error ≈ π);
  // keep it explicit for points far off the axis.
  std::vector<int> kept;
  for (int i : inliers)
    if (bearings[i].dot(out.pose.Transform(points[i])) > 0) kept.push_back(i);
  out.inliers = kept;
  if (static_cast<int>(kept.size()) < options.min_inliers) {
    out.status = AbsolutePoseStatus::kTooFewInliers;
    out.message = std::to_string(kept.size()) + " of " + std::to_string(n) + " correspondences are inliers, at least " +
                  std::to_string(options.min_inliers) + " needed";
    return out;
  }
  out.status = AbsolutePoseStatus::kOk;
  return out;
}

}  // namespace v2m::sfm
