// Triangulation of one track on bearing vectors (§A.2 error model: the angle
// between the observed ray and the ray from the camera centre to the point).
//
//   1. the midpoint: the point nearest to all rays in least squares;
//   2. Gauss–Newton on the angular residuals over all views (each residual a
//      2-vector in the tangent plane of the observed ray);
//   3. views behind the camera or with an angular error above max_error_rad
//      are dropped, worst first, and the point is re-estimated;
//   4. the angle test: the largest angle at the point between two of the
//      remaining rays must reach min_angle_deg (near-parallel rays give an
//      unreliable depth).
#pragma once

#include "v2m/core/pose.h"
#include "v2m/core/types.h"

#include <string>
#include <vector>

namespace v2m::sfm {

// An observation ray in the world frame.
struct ViewRay {
  Vec3d centre = Vec3d::Zero();
  Vec3d direction = Vec3d::UnitZ();  // unit
};
// The ray of a camera-frame bearing seen from the camera with world→camera `pose`.
ViewRay MakeRay(const Pose& pose, const Vec3d& bearing);

struct TriangulationOptions {
  // COLMAP's mapper uses 1.5° (min_tri_angle) for the same test.
  double min_angle_deg = 1.5;
  double max_error_rad = 3e-3;  // per view; typically 3 σ_ang
  int refine_iterations = 5;
  // InvalidArgument naming the option when out of range.
  void Check() const;
};

enum class TriangulationStatus { kOk, kTooFewViews, kBehindCamera, kLargeError, kSmallAngle };
const char* ToString(TriangulationStatus status);

struct TriangulatedPoint {
  TriangulationStatus status = TriangulationStatus::kTooFewViews;
  Vec3d xyz = Vec3d::Zero();
  std::vector<int> inlier_views;  // indices into the rays that agree with xyz
  double angle_deg = 0;           // largest angle at xyz between two inlier rays
  double max_error_rad = 0;       // over the inlier views
  bool ok() const { return status == TriangulationStatus::kOk; }
};

// The point nearest to the rays in least squares (≥ 2 rays). Returns false
// when the rays are (numerically) parallel.
bool MidpointTriangulation(const std::vector<ViewRay>& rays, Vec3d& xyz);
// Gauss–Newton on the angular residuals, starting at xyz.
Vec3d RefineTriangulation(const std::vector<ViewRay>& rays, const Vec3d& xyz, int iterations);
// Angle between the ray's direction and xyz − centre (π when xyz is the centre).
double AngularError(const ViewRay& ray, const Vec3d& xyz);
// Largest angle at xyz between (xyz − centre_i) and (xyz − centre_j), in degrees.
double TriangulationAngleDeg(const std::vector<ViewRay>& rays, const Vec3d& xyz);

TriangulatedPoint TriangulatePoint(const std::vector<ViewRay>& rays, const TriangulationOptions& options);

}  // namespace v2m::sfm
