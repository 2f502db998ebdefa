// Bundle adjustment of a Reconstruction on Ceres (spec §A.3 steps 1–4, §A.9).
//
// Minimises the robustified reprojection error over the poses (unit
// quaternion on Ceres' QuaternionManifold + translation), the points and,
// optionally, the shared camera (constant over the sequence; any of its
// parameters can be held constant). The residual comes from the camera model
// (camera_model.h), so another central camera changes no code here.
//
// Gauge: 7 DoF. Unless two or more frames are held constant, the first
// constant frame (or the first registered frame) is held constant and the
// scale is fixed by holding one translation coordinate of the frame farthest
// from it constant (the coordinate along which a scaling about the anchor
// moves it most) — COLMAP's choice, equivalent to fixing their distance to
// first order.
//
// Solver: Levenberg–Marquardt with the points eliminated first (explicit
// ordering: points, then cameras); SPARSE_SCHUR (Eigen's sparse Cholesky on
// the reduced camera system, nearly banded for a sequence) or
// ITERATIVE_SCHUR (CG with the Schur–Jacobi preconditioner).
//
// Feature budget (feature_budget.h): when on, only the selected points take
// part in the joint BA; the others are then refined alone with the cameras
// held constant (point_refinement.h: each point by itself, in parallel), so
// every point agrees with the new poses.
//
// After the solve, observations with an error above the threshold (or behind
// the camera) are removed, then points with too few observations or too small
// a triangulation angle; the solve and the filter repeat `filter_rounds`
// times while the filter removes something.
//
// Determinism: the result depends on the input and the options only. Thread
// count: see num_threads.
#pragma once

#include "v2m/sfm/camera_model.h"
#include "v2m/sfm/reconstruction.h"

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace v2m::sfm {

enum class RobustLoss { kNone, kHuber, kCauchy };
enum class BaLinearSolver { kSparseSchur, kIterativeSchur };

struct BundleAdjustmentOptions {
  CameraModelId camera_model = CameraModelId::kPerspectiveRadial;
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale_px = 1.0;  // where the robust loss leaves the quadratic

  // Refine the shared camera; the parameters named here (the model's
  // param_names(), e.g. "k2") stay constant.
  bool refine_intrinsics = false;
  std::vector<std::string> constant_intrinsics;
  std::set<int> constant_frames;  // frame indices whose pose stays fixed
  // Leave out the points whose every observation is in a constant frame
  // (nothing they depend on moves): a windowed merge BA then costs the size
  // of its window, not of the whole reconstruction.
  bool skip_points_of_constant_frames = false;

  int max_iterations = 100;
  // Ceres' function tolerance (relative cost decrease that stops LM).
  double function_tolerance = 1e-6;
  // Threads of the Jacobian evaluation and the Schur elimination. One thread
  // is bit-for-bit reproducible. Ceres' threaded Schur elimination adds the
  // blocks in the order the threads finish, so other thread counts agree to
  // rounding only: measured 5e-14 m on the centres of a 37 m trajectory
  // (bundle_adjustment_test.cc, which allows 1e-8 of the trajectory).
  int num_threads = 1;
  BaLinearSolver linear_solver = BaLinearSolver::kSparseSchur;

  int feature_budget = 0;  // n0 observations per image; 0 = all points
  std::uint64_t budget_seed = 0;

  double max_reprojection_error_px = 4.0;  // observations above are removed
  int min_track_length = 2;                // observations a point keeps
  double min_triangulation_angle_deg = 1.0;  // largest angle between its rays
  int filter_rounds = 2;

  // At the end, the standard deviations of the camera parameters (only with
  // refine_intrinsics): σ̂·sqrt(diag((JᵀJ)⁻¹)) for the camera block, by the
  // Schur complement on the cameras and a sparse LDLᵀ (default), or by
  // ceres::Covariance (SPARSE_QR with Eigen: the same numbers, ~100× slower —
  // 130 s against 0.8 s for 40 frames × 4800 points; kept as the reference).
  bool compute_intrinsics_covariance = false;
  enum class CovarianceMethod { kSchurComplement, kCeres };
  CovarianceMethod covariance_method = CovarianceMethod::kSchurComplement;

  void Check() const;  // throws InvalidArgument naming the option
};

struct BundleAdjustmentSummary {
  int frames = 0, points = 0, observations = 0;  // in the (last) joint solve
  int points_in_budget = 0;                      // points of the joint solve
  std::map<int, int> observations_per_frame;     // in the joint solve
  double initial_rms_px = 0, final_rms_px = 0;   // over the joint solve's observations
  int iterations = 0;                            // over all rounds
  double time_s = 0;
  // Where Ceres spent the time (wall, over all rounds): building the
  // problem's internal structures, the linear solves (Schur elimination and
  // factorisation), the residual and Jacobian evaluations.
  double preprocessor_s = 0, linear_solver_s = 0, residual_s = 0, jacobian_s = 0;
  std::string termination;  // Ceres' termination of the last joint solve
  bool usable = false;      // Ceres reported a usable solution
  int removed_observations = 0, removed_points = 0;

  // Self-calibration (compute_intrinsics_covariance): per camera parameter,
  // its name, value and standard deviation (σ̂·sqrt(diag((JᵀJ)⁻¹)) with σ̂²
  // the residual variance), empty when not computed.
  std::vector<std::string> intrinsic_names;
  std::vector<double> intrinsic_values, intrinsic_stddev;
  std::string covariance_error;  // why the covariance failed, if it did

  std::string ToString() const;
};

// Refines `reconstruction` in place and filters it. Throws GeometryError when
// a point observes a frame without a pose, there is nothing to adjust (fewer
// than 2 frames) or Ceres finds no usable solution (the reconstruction is
// then unchanged, or as the previous filter round left it); InvalidArgument
// for bad options or intrinsics the camera model cannot represent.
BundleAdjustmentSummary BundleAdjust(Reconstruction& reconstruction, const BundleAdjustmentOptions& options);

// RMS reprojection error (px) over every observation of every point.
double RmsReprojectionError(const Reconstruction& reconstruction, CameraModelId model);

}  // namespace v2m::sfm
