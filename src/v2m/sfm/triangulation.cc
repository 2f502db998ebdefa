#include "v2m/sfm/triangulation.h"

#include "v2m/core/error.h"
#include "v2m/sfm/bearing_vectors.h"

#include <Eigen/Dense>

#include <cmath>
#include <limits>

namespace v2m::sfm {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// Two unit vectors spanning the plane orthogonal to the unit vector d.
void TangentBasis(const Vec3d& d, Vec3d& e1, Vec3d& e2) {
  const Vec3d helper = std::abs(d.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  e1 = d.cross(helper).normalized();
  e2 = d.cross(e1);
}

bool InFront(const ViewRay& ray, const Vec3d& xyz) { return ray.direction.dot(xyz - ray.centre) > 0; }

std::vector<ViewRay> Subset(const std::vector<ViewRay>& rays, const std::vector<int>& keep) {
  std::vector<ViewRay> out;
  out.reserve(keep.size());
  for (int i : keep) out.push_back(rays[i]);
  return out;
}

}  // namespace

ViewRay MakeRay(const Pose& pose, const Vec3d& bearing) {
  return {pose.Center(), (pose.R.transpose() * bearing).normalized()};
}

void TriangulationOptions::Check() const {
  if (!(min_angle_deg >= 0 && min_angle_deg < 180))
    throw InvalidArgument("triangulation minimum angle " + std::to_string(min_angle_deg) +
                          " deg: expected a value in [0, 180)");
  if (!(max_error_rad > 0) || !std::isfinite(max_error_rad))
    throw InvalidArgument("triangulation maximum error " + std::to_string(max_error_rad) + " rad: expected > 0");
  if (refine_iterations < 0)
    throw InvalidArgument("triangulation refinement iterations " + std::to_string(refine_iterations) +
                          ": expected >= 0");
}

const char* ToString(TriangulationStatus status) {
  switch (status) {
    case TriangulationStatus::kOk: return "ok";
    case TriangulationStatus::kTooFewViews: return "fewer than 2 views";
    case TriangulationStatus::kBehindCamera: return "behind a camera";
    case TriangulationStatus::kLargeError: return "angular error above the threshold";
    case TriangulationStatus::kSmallAngle: return "triangulation angle below the minimum";
  }
  return "?";
}

bool MidpointTriangulation(const std::vector<ViewRay>& rays, Vec3d& xyz) {
  if (rays.size() < 2) return false;
  // Σ (I − d dᵀ)(X − c) = 0: the normal equations of the distances to the rays.
  Mat3d A = Mat3d::Zero();
  Vec3d b = Vec3d::Zero();
  for (const ViewRay& r : rays) {
    const Mat3d P = Mat3d::Identity() - r.direction * r.direction.transpose();
    A += P;
    b += P * r.centre;
  }
  const Eigen::SelfAdjointEigenSolver<Mat3d> eig(A);
  const Vec3d ev = eig.eigenvalues();  // ascending
  // Parallel rays leave A singular along their direction.
  if (!(ev(0) > 1e-12 * ev(2))) return false;
  xyz = eig.eigenvectors() * ((eig.eigenvectors().transpose() * b).cwiseQuotient(ev));
  return xyz.allFinite();
}

Vec3d RefineTriangulation(const std::vector<ViewRay>& rays, const Vec3d& start, int iterations) {
  Vec3d x = start;
  for (int it = 0; it < iterations; ++it) {
    Mat3d H = Mat3d::Zero();
    Vec3d g = Vec3d::Zero();
    for (const ViewRay& r : rays) {
      const Vec3d v = x - r.centre;
      const double rho = v.norm();
      if (!(rho > 0)) continue;
      const Vec3d u = v / rho;
      Vec3d e1, e2;
      TangentBasis(r.direction, e1, e2);
      // Residual: the unit ray to x in the tangent plane of the observed ray.
      const Eigen::Vector2d res(e1.dot(u), e2.dot(u));
      Eigen::Matrix<double, 2, 3> E;
      E.row(0) = e1.transpose();
      E.row(1) = e2.transpose();
      const Eigen::Matrix<double, 2, 3> J = E * (Mat3d::Identity() - u * u.transpose()) / rho;
      H += J.transpose() * J;
      g += J.transpose() * res;
    }
    const Vec3d step = H.ldlt().solve(-g);
    if (!step.allFinite()) break;
    x += step;
    if (step.norm() < 1e-12 * (1 + x.norm())) break;
  }
  return x;
}

double AngularError(const ViewRay& ray, const Vec3d& xyz) {
  const Vec3d v = xyz - ray.centre;
  if (!(v.norm() > 0)) return 3.14159265358979323846;
  return AngleBetween(ray.direction, v);
}

double TriangulationAngleDeg(const std::vector<ViewRay>& rays, const Vec3d& xyz) {
  double best = 0;
  for (std::size_t i = 0; i < rays.size(); ++i)
    for (std::size_t j = i + 1; j < rays.size(); ++j)
      best = std::max(best, AngleBetween(xyz - rays[i].centre, xyz - rays[j].centre));
  return best * kRadToDeg;
}

TriangulatedPoint TriangulatePoint(const std::vector<ViewRay>& rays, const TriangulationOptions& options) {
  TriangulatedPoint out;
  std::vector<int> views(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) views[i] = static_cast<int>(i);
  bool dropped_behind = false;
  while (views.size() >= 2) {
    const std::vector<ViewRay> subset = Subset(rays, views);
    Vec3d x;
    if (!MidpointTriangulation(subset, x)) {
      out.status = TriangulationStatus::kSmallAngle;  // parallel rays
      return out;
    }
    x = RefineTriangulation(subset, x, options.refine_iterations);
    // The worst view: behind a camera counts as the worst possible error.
    int worst = -1;
    double worst_error = -1, max_error = 0;
    for (std::size_t k = 0; k < subset.size(); ++k) {
      const double e = InFront(subset[k], x) ? AngularError(subset[k], x) : std::numeric_limits<double>::infinity();
      if (e > worst_error) worst_error = e, worst = static_cast<int>(k);
      if (std::isfinite(e)) max_error = std::max(max_error, e);
    }
    if (worst_error <= options.max_error_rad) {
      out.xyz = x;
      out.inlier_views = views;
      out.max_error_rad = max_error;
      out.angle_deg = TriangulationAngleDeg(subset, x);
      out.status = out.angle_deg >= options.min_angle_deg ? TriangulationStatus::kOk : TriangulationStatus::kSmallAngle;
      return out;
    }
    if (std::isinf(worst_error)) dropped_behind = true;
    views.erase(views.begin() + worst);
  }
  out.status = rays.size() < 2 ? TriangulationStatus::kTooFewViews
               : dropped_behind ? TriangulationStatus::kBehindCamera
                                : TriangulationStatus::kLargeError;
  return out;
}

}  // namespace v2m::sfm
