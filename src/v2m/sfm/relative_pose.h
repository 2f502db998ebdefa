// Relative pose of two frames from bearing-vector correspondences (§A.3
// step 1): OpenGV's 5-point solver (Stewénius or Nistér; each hypothesis
// disambiguated on 3 more correspondences by OpenGV) in a seeded MSAC loop,
// Gauss–Newton refinement of the angular Sampson error on the inliers,
// cheirality (the sign of t that puts more inliers in front of both cameras;
// inliers must triangulate in front), and a degeneracy check — a pure
// rotation or a baseline too small for the depth is reported as such, never
// as a pose: the median triangulation angle of the inliers is below
// min_median_parallax_deg; it is called a pure rotation when a rotation-only
// model (OpenGV 2-point RANSAC) also explains max_rotation_inlier_ratio of
// the inliers, a small baseline otherwise. (The rotation ratio alone is no
// test: over a distant, nearly planar aerial scene a rotation explains most
// of a good translation's flow within a few pixels.)
//
// Inlier test: the angular Sampson error (the first-order angle by which the
// two rays miss each other) at most √2 k σ_ang, k = ransac.inlier_sigmas.
#pragma once

#include "v2m/core/pose.h"
#include "v2m/core/types.h"
#include "v2m/sfm/seeded_ransac.h"

#include <string>
#include <vector>

namespace v2m::sfm {

enum class FivePointSolver { kStewenius, kNister };

struct RelativePoseOptions {
  RansacOptions ransac;  // max_iterations, probability, seed of the MSAC loop
  FivePointSolver solver = FivePointSolver::kStewenius;
  int min_inliers = 30;
  double min_median_parallax_deg = 1.0;
  double max_rotation_inlier_ratio = 0.9;
  // InvalidArgument naming the option when out of range.
  void Check() const;
};

enum class RelativePoseStatus { kOk, kTooFewCorrespondences, kNoModel, kTooFewInliers, kPureRotation, kSmallBaseline };
const char* ToString(RelativePoseStatus status);

struct RelativePose {
  RelativePoseStatus status = RelativePoseStatus::kNoModel;
  std::string message;  // why it failed, with the figures
  // World→camera pose of frame 2 when frame 1 is the identity; |t| = 1.
  Pose pose;
  std::vector<int> inliers;   // indices of the correspondences, ascending
  int rotation_inliers = 0;   // of the rotation-only model
  double median_parallax_deg = 0;
  bool ok() const { return status == RelativePoseStatus::kOk; }
};

// bearings1[i] ↔ bearings2[i] (unit, camera frames). InvalidArgument when
// the sizes differ or an option is out of range; too few correspondences and
// the degenerate cases are reported in the status.
RelativePose EstimateRelativePose(const std::vector<Vec3d>& bearings1, const std::vector<Vec3d>& bearings2,
                                  const RelativePoseOptions& options);

// Minimises the squared angular Sampson errors of the inlier correspondences
// over the 5 degrees of freedom of the pose (rotation, direction of t), from
// `start` (frame 1 = identity). Returns the pose with |t| = 1; `start` when
// fewer than 6 inliers are given.
Pose RefineRelativePose(const std::vector<Vec3d>& bearings1, const std::vector<Vec3d>& bearings2,
                        const std::vector<int>& inliers, const Pose& start, int iterations = 10);

}  // namespace v2m::sfm
