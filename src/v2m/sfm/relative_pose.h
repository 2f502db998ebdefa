// Relative pose of two frames from bearing-vector correspondences (§A.3
// step 1): the 5-point solver (Stewénius or Nistér, OpenGV) in a seeded
// RANSAC, non-linear refinement on the inliers (Gauss–Newton on the angular
// Sampson error; OpenGV's optimize_nonlinear, with numeric differences, was
// a fifth of the local reconstruction's time),
// cheirality (inliers must triangulate in front of both cameras), and a
// degeneracy check — a pure rotation or a baseline too small for the depth
// is reported as such, never as a pose:
//   pure rotation   a rotation-only model (OpenGV 2-point RANSAC) explains at
//                   least max_rotation_inlier_ratio of the essential inliers;
//   small baseline  the median triangulation angle of the inliers is below
//                   min_median_parallax_deg.
//
// Inlier test: OpenGV triangulates each correspondence and scores
// (1 − cos α1) + (1 − cos α2) with αi the angular reprojection errors; a
// correspondence is an inlier when that sum is below 2·(1 − cos(k σ_ang)),
// i.e. both errors about k σ_ang (k = ransac.inlier_sigmas).
#pragma once

#include "v2m/core/pose.h"
#include "v2m/core/types.h"
#include "v2m/sfm/seeded_ransac.h"

#include <string>
#include <vector>

namespace v2m::sfm {

enum class FivePointSolver { kStewenius, kNister };

struct RelativePoseOptions {
  RansacOptions ransac;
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
