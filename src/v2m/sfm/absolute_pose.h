// Absolute pose (resection) of one frame from 2D–3D correspondences on
// bearing vectors: P3P (Kneip or Gao, OpenGV) in a seeded RANSAC, then EPnP
// on the inliers and OpenGV's non-linear refinement, with the inliers
// re-selected after each step. An inlier's angular reprojection error is at
// most k σ_ang (k = ransac.inlier_sigmas) and its point lies in front.
#pragma once

#include "v2m/core/pose.h"
#include "v2m/core/types.h"
#include "v2m/sfm/seeded_ransac.h"

#include <string>
#include <vector>

namespace v2m::sfm {

enum class P3PSolver { kKneip, kGao };

struct AbsolutePoseOptions {
  RansacOptions ransac;
  P3PSolver solver = P3PSolver::kKneip;
  int min_inliers = 15;
  // InvalidArgument naming the option when out of range.
  void Check() const;
};

enum class AbsolutePoseStatus { kOk, kTooFewCorrespondences, kNoModel, kTooFewInliers };
const char* ToString(AbsolutePoseStatus status);

struct AbsolutePose {
  AbsolutePoseStatus status = AbsolutePoseStatus::kNoModel;
  std::string message;
  Pose pose;                 // world→camera
  std::vector<int> inliers;  // indices of the correspondences, ascending
  bool ok() const { return status == AbsolutePoseStatus::kOk; }
};

// bearings[i] (unit, camera frame) observes points[i] (world). InvalidArgument
// when the sizes differ or an option is out of range.
AbsolutePose EstimateAbsolutePose(const std::vector<Vec3d>& bearings, const std::vector<Vec3d>& points,
                                  const AbsolutePoseOptions& options);

// Gauss–Newton (with backtracking) on the angular residuals of all the
// given correspondences (no outlier test: pass inliers), from `start`.
// Analytic Jacobians: OpenGV's optimize_nonlinear (numeric differences)
// cost 40 % of the local reconstruction's time. Returns `start` when fewer
// than 4 correspondences are given.
Pose RefineAbsolutePose(const std::vector<Vec3d>& bearings, const std::vector<Vec3d>& points, const Pose& start,
                        int iterations = 10);

}  // namespace v2m::sfm
