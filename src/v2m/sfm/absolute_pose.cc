#include "v2m/sfm/absolute_pose.h"

#include "v2m/core/error.h"

#include <opengv/absolute_pose/CentralAbsoluteAdapter.hpp>
#include <opengv/absolute_pose/methods.hpp>
#include <opengv/sac_problems/absolute_pose/AbsolutePoseSacProblem.hpp>

#include <algorithm>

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

}  // namespace

Pose RefineAbsolutePose(const std::vector<Vec3d>& bearings, const std::vector<Vec3d>& points, const Pose& start) {
  if (bearings.size() != points.size())
    throw InvalidArgument("pose refinement: " + std::to_string(bearings.size()) + " bearing vectors and " +
                          std::to_string(points.size()) + " points: expected correspondences");
  if (bearings.size() < 4) return start;
  const opengv::bearingVectors_t f(bearings.begin(), bearings.end());
  const opengv::points_t p(points.begin(), points.end());
  opengv::absolute_pose::CentralAbsoluteAdapter adapter(f, p);
  const opengv::transformation_t T = ToOpenGv(start);
  adapter.setR(T.block<3, 3>(0, 0));
  adapter.sett(T.col(3));
  const opengv::transformation_t refined = opengv::absolute_pose::optimize_nonlinear(adapter);
  return refined.allFinite() ? FromOpenGv(refined) : start;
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
  for (int round = 0; round < 2 && inliers.size() >= 4; ++round) {
    opengv::transformation_t refined;
    problem->optimizeModelCoefficients(inliers, model, refined);
    if (!refined.allFinite()) break;
    model = refined;
    problem->selectWithinDistance(model, threshold, inliers);
  }
  out.pose = FromOpenGv(model);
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
