#include "v2m/sfm/point_refinement.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <map>
#include <memory>

namespace v2m::sfm {
namespace {

using PoseBlock = std::array<double, 7>;  // quaternion (w, x, y, z), translation: the cost's pose block

// One point's observations in front of their cameras, as reprojection costs.
struct PointProblem {
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<const PoseBlock*> poses;
  std::vector<const Pose*> frames;
};

struct Linearisation {
  double cost = 0;
  Mat3d H = Mat3d::Zero();  // Σ ρ'·JᵀJ
  Vec3d g = Vec3d::Zero();  // Σ ρ'·Jᵀr
};

// The robustified cost at X and its normal equations; false when X is
// behind one of the cameras.
bool Linearise(const PointProblem& p, const Vec3d& X, const ceres::LossFunction* loss, Linearisation& out) {
  out = Linearisation{};
  double residual[2];
  Eigen::Matrix<double, 2, 3, Eigen::RowMajor> J;
  double* jacobians[2] = {nullptr, J.data()};
  for (std::size_t k = 0; k < p.costs.size(); ++k) {
    if (!(p.frames[k]->Transform(X).z() > 0)) return false;
    const double* blocks[2] = {p.poses[k]->data(), X.data()};
    if (!p.costs[k]->Evaluate(blocks, residual, jacobians)) return false;
    const double s = residual[0] * residual[0] + residual[1] * residual[1];
    double rho[3] = {s, 1, 0};
    if (loss) loss->Evaluate(s, rho);
    out.cost += 0.5 * rho[0];
    const Eigen::Map<const Vec2d> r(residual);
    out.H += rho[1] * J.transpose() * J;
    out.g += rho[1] * J.transpose() * r;
  }
  return std::isfinite(out.cost);
}

// Levenberg–Marquardt on one point: damping λ·diag(H), ×10 on a rejected
// step, ÷10 on an accepted one.
Vec3d RefinePoint(const PointProblem& p, Vec3d X, const PointRefinementOptions& o) {
  Linearisation at;
  if (!Linearise(p, X, o.loss, at)) return X;
  double lambda = 1e-4;
  for (int it = 0; it < o.max_iterations && lambda < 1e12; ++it) {
    Mat3d A = at.H;
    A.diagonal() *= 1 + lambda;
    const Vec3d step = A.ldlt().solve(-at.g);
    if (!step.allFinite()) break;
    const Vec3d candidate = X + step;
    Linearisation next;
    if (!Linearise(p, candidate, o.loss, next) || !(next.cost < at.cost)) {
      lambda *= 10;
      continue;
    }
    const double decrease = at.cost - next.cost;
    X = candidate;
    const bool converged = decrease <= o.function_tolerance * at.cost;
    at = next;
    lambda = std::max(lambda / 10, 1e-12);
    if (converged) break;
  }
  return X;
}

}  // namespace

int RefinePointsWithPosesHeld(Reconstruction& rec, const std::vector<int>& ids, const CameraModel& model,
                              const PointRefinementOptions& o) {
  if (o.max_iterations < 0)
    throw InvalidArgument(fmt::format("point refinement: max_iterations = {} must be >= 0", o.max_iterations));
  if (!(o.function_tolerance > 0))
    throw InvalidArgument(
        fmt::format("point refinement: function_tolerance = {} must be > 0", o.function_tolerance));
  std::map<int, PoseBlock> blocks;
  for (const auto& [frame, pose] : rec.poses) {
    const Vec4d q = pose.Quaternion();
    blocks[frame] = {q[0], q[1], q[2], q[3], pose.t.x(), pose.t.y(), pose.t.z()};
  }
  std::vector<ReconstructedPoint*> points;
  for (int id : ids) {
    const auto it = rec.points.find(id);
    if (it == rec.points.end())
      throw GeometryError(fmt::format("point refinement: point {} is not in the reconstruction", id));
    for (const Observation& ob : it->second.observations)
      if (!rec.poses.count(ob.frame))
        throw GeometryError(fmt::format("point refinement: point {} observes frame {}, which has no pose", id,
                                        ob.frame));
    points.push_back(&it->second);
  }
  const std::vector<double> camera = model.ParamsFromIntrinsics(rec.intrinsics);
  std::vector<std::uint8_t> refined(points.size(), 0);
  ParallelFor(0, static_cast<std::int64_t>(points.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      ReconstructedPoint& point = *points[i];
      PointProblem problem;
      for (const Observation& ob : point.observations) {
        const Pose& pose = rec.poses.at(ob.frame);
        if (!(pose.Transform(point.xyz).z() > 0)) continue;
        problem.costs.emplace_back(model.NewReprojectionCostFixedCamera(ob.pixel, camera));
        problem.poses.push_back(&blocks.at(ob.frame));
        problem.frames.push_back(&pose);
      }
      if (problem.costs.size() < 2) continue;
      point.xyz = RefinePoint(problem, point.xyz, o);
      refined[i] = 1;
    }
  });
  int n = 0;
  for (std::uint8_t r : refined) n += r;
  return n;
}

}  // namespace v2m::sfm
