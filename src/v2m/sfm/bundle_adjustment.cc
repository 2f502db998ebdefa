#include "v2m/sfm/bundle_adjustment.h"

#include "v2m/core/error.h"
#include "v2m/sfm/feature_budget.h"
#include "v2m/sfm/point_refinement.h"

#include <ceres/ceres.h>
#include <ceres/product_manifold.h>
#include <ceres/rotation.h>
#include <Eigen/SparseCholesky>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>

namespace v2m::sfm {
namespace {

// The BA's copy of the parameters in one buffer, laid out as camera | poses
// (quaternion (w, x, y, z), translation; by frame) | points (by id). Ceres
// orders blocks within an elimination group by address, so one buffer in a
// fixed layout makes the solve independent of where the heap puts things.
class Parameters {
 public:
  Parameters(const Reconstruction& rec, const CameraModel& model) {
    buffer_ = model.ParamsFromIntrinsics(rec.intrinsics);
    num_camera_ = buffer_.size();
    for (const auto& [frame, pose] : rec.poses) {
      pose_offset_[frame] = buffer_.size();
      const Vec4d q = pose.Quaternion();
      buffer_.insert(buffer_.end(), {q[0], q[1], q[2], q[3], pose.t.x(), pose.t.y(), pose.t.z()});
    }
    for (const auto& [id, p] : rec.points) {
      point_offset_[id] = buffer_.size();
      buffer_.insert(buffer_.end(), {p.xyz.x(), p.xyz.y(), p.xyz.z()});
    }
    initial_ = buffer_;
  }

  double* camera() { return buffer_.data(); }
  std::vector<double> camera_params() const { return {buffer_.begin(), buffer_.begin() + num_camera_}; }
  double* pose(int frame) { return buffer_.data() + pose_offset_.at(frame); }  // (q, t)
  double* point(int id) { return buffer_.data() + point_offset_.at(id); }
  bool has_pose(int frame) const { return pose_offset_.count(frame) > 0; }

  // Writes back what changed (held-constant poses keep their exact bits).
  void Store(Reconstruction& rec, const CameraModel& model) const {
    if (!std::equal(buffer_.begin(), buffer_.begin() + num_camera_, initial_.begin()))
      rec.intrinsics = model.IntrinsicsFromParams(camera_params(), rec.intrinsics);
    for (const auto& [frame, k] : pose_offset_)
      if (Changed(k, 7)) {
        const double* p = buffer_.data() + k;
        rec.poses[frame] = Pose::FromQuaternion(Vec4d(p[0], p[1], p[2], p[3]), Vec3d(p[4], p[5], p[6]));
      }
    for (const auto& [id, k] : point_offset_)
      if (Changed(k, 3)) rec.points[id].xyz = Vec3d(buffer_[k], buffer_[k + 1], buffer_[k + 2]);
  }

 private:
  bool Changed(std::size_t k, std::size_t n) const {
    return !std::equal(buffer_.begin() + k, buffer_.begin() + k + n, initial_.begin() + k);
  }

  std::vector<double> buffer_, initial_;
  std::size_t num_camera_ = 0;
  std::map<int, std::size_t> pose_offset_, point_offset_;
};

std::unique_ptr<ceres::LossFunction> MakeLoss(const BundleAdjustmentOptions& o) {
  switch (o.loss) {
    case RobustLoss::kNone:
      return nullptr;
    case RobustLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(o.loss_scale_px);
    case RobustLoss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(o.loss_scale_px);
  }
  return nullptr;
}

// One Ceres problem over the observations of a set of points. The manifolds
// and the loss are shared by every block and owned here, so they outlive the
// problem (declared after them).
struct BaProblem {
  std::unique_ptr<ceres::LossFunction> loss;
  ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>> pose_manifold{
      ceres::QuaternionManifold(), ceres::EuclideanManifold<3>()};
  std::unique_ptr<ceres::Manifold> camera_subset, scale_manifold;
  std::unique_ptr<ceres::Problem> problem;
  std::vector<int> frames;  // frames with residuals, increasing
  std::vector<int> points;  // points with residuals, increasing
  std::vector<std::pair<int, Observation>> observations;  // (point id, observation) in the problem

  BaProblem(const BundleAdjustmentOptions& o) : loss(MakeLoss(o)) {
    ceres::Problem::Options po;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    // Every block is a distinct, fixed-size slice of one buffer (Parameters)
    // and every cost has the sizes of its blocks, so Ceres' per-block checks
    // of AddResidualBlock have nothing to find.
    po.disable_all_safety_checks = true;
    problem = std::make_unique<ceres::Problem>(po);
  }
};

Vec3d CameraPoint(Parameters& params, int frame, int point) {
  Vec3d p;
  const double* pose = params.pose(frame);
  ceres::UnitQuaternionRotatePoint(pose, params.point(point), p.data());
  const double* t = pose + 4;
  return p + Vec3d(t[0], t[1], t[2]);
}

// Adds the observations of `point_ids` that are in front of their camera;
// points left with fewer than 2 such observations are not added. A fixed
// camera is a constant of the cost functions, not a parameter block.
void AddResiduals(const Reconstruction& rec, const std::vector<int>& point_ids, const CameraModel& model,
                  bool camera_fixed, Parameters& params, BaProblem& ba) {
  const std::vector<double> camera = params.camera_params();
  std::set<int> frames;
  for (int id : point_ids) {
    const ReconstructedPoint& point = rec.points.at(id);
    std::vector<const Observation*> front;
    for (const Observation& o : point.observations)
      if (CameraPoint(params, o.frame, id).z() > 0) front.push_back(&o);
    if (front.size() < 2) continue;
    for (const Observation* o : front) {
      if (camera_fixed)
        ba.problem->AddResidualBlock(model.NewReprojectionCostFixedCamera(o->pixel, camera), ba.loss.get(),
                                     params.pose(o->frame), params.point(id));
      else
        ba.problem->AddResidualBlock(model.NewReprojectionCost(o->pixel), ba.loss.get(), params.pose(o->frame),
                                     params.point(id), params.camera());
      frames.insert(o->frame);
      ba.observations.emplace_back(id, *o);
    }
    ba.points.push_back(id);
  }
  ba.frames.assign(frames.begin(), frames.end());
  for (int f : ba.frames) ba.problem->SetManifold(params.pose(f), &ba.pose_manifold);
}

bool CameraFixed(const BundleAdjustmentOptions& o, const CameraModel& model) {
  if (!o.refine_intrinsics) return true;
  for (const std::string& name : model.param_names())
    if (std::find(o.constant_intrinsics.begin(), o.constant_intrinsics.end(), name) == o.constant_intrinsics.end())
      return false;
  return true;
}

void FixCamera(const BundleAdjustmentOptions& o, const CameraModel& model, Parameters& params, BaProblem& ba) {
  double* camera = params.camera();
  if (!ba.problem->HasParameterBlock(camera)) return;
  if (!o.refine_intrinsics) {
    ba.problem->SetParameterBlockConstant(camera);
    return;
  }
  const std::vector<std::string> names = model.param_names();
  std::vector<int> constant;
  for (const std::string& name : o.constant_intrinsics)
    constant.push_back(static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin()));
  std::sort(constant.begin(), constant.end());
  constant.erase(std::unique(constant.begin(), constant.end()), constant.end());
  if (constant.size() == names.size()) {
    ba.problem->SetParameterBlockConstant(camera);
  } else if (!constant.empty()) {
    ba.camera_subset = std::make_unique<ceres::SubsetManifold>(model.num_params(), constant);
    ba.problem->SetManifold(camera, ba.camera_subset.get());
  }
}

// Holds the constant frames, and fixes the gauge when fewer than two are.
void FixGauge(const BundleAdjustmentOptions& o, Parameters& params, BaProblem& ba) {
  std::vector<int> constant;
  for (int f : ba.frames)
    if (o.constant_frames.count(f)) constant.push_back(f);
  for (int f : constant) {
    ba.problem->SetParameterBlockConstant(params.pose(f));
  }
  if (constant.size() >= 2 || ba.frames.size() < 2) return;
  const int anchor = constant.empty() ? ba.frames.front() : constant.front();
  ba.problem->SetParameterBlockConstant(params.pose(anchor));
  const auto pose_of = [&](int f) {
    const double* p = params.pose(f);
    return Pose::FromQuaternion(Vec4d(p[0], p[1], p[2], p[3]), Vec3d(p[4], p[5], p[6]));
  };
  const Vec3d ca = pose_of(anchor).Center();
  int farthest = -1;
  double best = 0;
  for (int f : ba.frames) {
    if (f == anchor) continue;
    const double d = (pose_of(f).Center() - ca).norm();
    if (d > best) best = d, farthest = f;
  }
  if (farthest < 0) return;
  // A scaling by s about the anchor moves t_f by (s − 1)·R_f (c_a − c_f).
  const Pose pf = pose_of(farthest);
  const Vec3d direction = pf.R * (ca - pf.Center());
  int k = 0;
  direction.cwiseAbs().maxCoeff(&k);
  ba.scale_manifold = std::make_unique<ceres::ProductManifold<ceres::QuaternionManifold, ceres::SubsetManifold>>(
      ceres::QuaternionManifold(), ceres::SubsetManifold(3, {k}));
  ba.problem->SetManifold(params.pose(farthest), ba.scale_manifold.get());
}

double Rms(const BaProblem& ba, Parameters& params, const CameraModel& model) {
  const std::vector<double> camera = params.camera_params();
  double sum = 0;
  for (const auto& [id, o] : ba.observations) {
    const double e = model.ReprojectionError(camera, CameraPoint(params, o.frame, id), o.pixel);
    sum += e * e;
  }
  return ba.observations.empty() ? 0 : std::sqrt(sum / ba.observations.size());
}

ceres::Solver::Options SolverOptions(const BundleAdjustmentOptions& o) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type =
      o.linear_solver == BaLinearSolver::kSparseSchur ? ceres::SPARSE_SCHUR : ceres::ITERATIVE_SCHUR;
  so.preconditioner_type = ceres::SCHUR_JACOBI;
  so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.num_threads = o.num_threads;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  return so;
}

// Points first, then cameras: the Schur complement eliminates the points.
void SetSchurOrdering(Parameters& params, const BaProblem& ba, ceres::Solver::Options& so) {
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int id : ba.points) ordering->AddElementToGroup(params.point(id), 0);
  for (int f : ba.frames) {
    ordering->AddElementToGroup(params.pose(f), 1);
  }
  if (ba.problem->HasParameterBlock(params.camera())) ordering->AddElementToGroup(params.camera(), 1);
  so.linear_solver_ordering = ordering;
}

double TriangulationAngle(const ReconstructedPoint& p, const Reconstruction& rec) {
  std::vector<Vec3d> rays;
  for (const Observation& o : p.observations) rays.push_back((p.xyz - rec.poses.at(o.frame).Center()).normalized());
  double best = 0;
  for (std::size_t i = 0; i < rays.size(); ++i)
    for (std::size_t j = i + 1; j < rays.size(); ++j)
      best = std::max(best, std::atan2(rays[i].cross(rays[j]).norm(), rays[i].dot(rays[j])));
  return best;
}

// Removes bad observations, then bad points; returns (observations, points) removed.
std::pair<int, int> Filter(Reconstruction& rec, const BundleAdjustmentOptions& o, const CameraModel& model) {
  const std::vector<double> camera = model.ParamsFromIntrinsics(rec.intrinsics);
  const double min_angle = o.min_triangulation_angle_deg * M_PI / 180;
  int removed_obs = 0, removed_points = 0;
  for (auto it = rec.points.begin(); it != rec.points.end();) {
    auto& obs = it->second.observations;
    const std::size_t before = obs.size();
    obs.erase(std::remove_if(obs.begin(), obs.end(),
                             [&](const Observation& ob) {
                               const Vec3d Xc = rec.poses.at(ob.frame).Transform(it->second.xyz);
                               return !(model.ReprojectionError(camera, Xc, ob.pixel) <=
                                        o.max_reprojection_error_px);
                             }),
              obs.end());
    removed_obs += static_cast<int>(before - obs.size());
    if (static_cast<int>(obs.size()) < o.min_track_length || TriangulationAngle(it->second, rec) < min_angle) {
      it = rec.points.erase(it);
      ++removed_points;
    } else {
      ++it;
    }
  }
  return {removed_obs, removed_points};
}

// Columns [first, first + n) of the inverse of the symmetric positive
// definite H = [[V, W], [Wᵀ, U]] where V (the first 3·num_points columns) is
// block diagonal with 3×3 blocks (the points): the Schur complement
// S = U − Wᵀ V⁻¹ W (nearly banded for a sequence) is factored by a sparse
// LDLᵀ, and (H⁻¹)_UU = S⁻¹. `first` indexes U's columns. Empty if singular.
Eigen::MatrixXd InverseColumnsBySchur(const Eigen::SparseMatrix<double>& H, int num_points, int first, int n) {
  const int np = 3 * num_points, nc = static_cast<int>(H.cols()) - np;
  const Eigen::SparseMatrix<double> V = H.topLeftCorner(np, np);
  const Eigen::SparseMatrix<double> W = H.topRightCorner(np, nc);
  const Eigen::SparseMatrix<double> U = H.bottomRightCorner(nc, nc);
  std::vector<Eigen::Triplet<double>> vinv;
  vinv.reserve(9 * num_points);
  for (int p = 0; p < num_points; ++p) {
    const Mat3d block = Eigen::MatrixXd(V.block(3 * p, 3 * p, 3, 3));
    Eigen::LDLT<Mat3d> ldlt(block);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return {};
    const Mat3d inv = ldlt.solve(Mat3d::Identity());
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) vinv.emplace_back(3 * p + r, 3 * p + c, inv(r, c));
  }
  Eigen::SparseMatrix<double> Vinv(np, np);
  Vinv.setFromTriplets(vinv.begin(), vinv.end());
  const Eigen::SparseMatrix<double> S = U - Eigen::SparseMatrix<double>(W.transpose() * Vinv * W);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt(S);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return {};
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nc, n);
  for (int k = 0; k < n; ++k) E(first + k, k) = 1;
  return ldlt.solve(E);
}

// The marginal covariance of the camera parameters: σ̂²·[(JᵀJ)⁻¹]_cc, J the
// (robustified) Jacobian at the solution with the gauge fixed, σ̂² = 2·cost /
// (residuals − free parameters), through the Schur complement on the
// cameras. (ceres::Covariance's SPARSE_QR on Eigen's SparseQR took 130 s on
// 40 frames × 2400 points, a sparse LDLᵀ of the whole JᵀJ with AMD 30 s.)
void ComputeIntrinsicsCovariance(const Reconstruction& rec, const BundleAdjustmentOptions& o,
                                 const CameraModel& model, BundleAdjustmentSummary& s) {
  Parameters params(rec, model);
  BaProblem ba(o);
  std::vector<int> ids;
  for (const auto& [id, p] : rec.points) ids.push_back(id);
  AddResiduals(rec, ids, model, /*camera_fixed=*/false, params, ba);
  FixCamera(o, model, params, ba);
  FixGauge(o, params, ba);
  s.intrinsic_names = model.param_names();
  s.intrinsic_values = params.camera_params();
  s.intrinsic_stddev.assign(s.intrinsic_values.size(), 0.0);
  double* camera = params.camera();
  if (!ba.problem->HasParameterBlock(camera) || ba.problem->IsParameterBlockConstant(camera)) return;

  // Columns: the points, then the free poses, then the camera (last).
  ceres::Problem::EvaluateOptions eo;
  for (int id : ba.points) eo.parameter_blocks.push_back(params.point(id));
  for (int f : ba.frames)
    if (!ba.problem->IsParameterBlockConstant(params.pose(f))) eo.parameter_blocks.push_back(params.pose(f));
  eo.parameter_blocks.push_back(camera);
  eo.num_threads = o.num_threads;
  double cost = 0;
  ceres::CRSMatrix crs;
  ba.problem->Evaluate(eo, &cost, nullptr, nullptr, &crs);
  const long dof = static_cast<long>(crs.num_rows) - crs.num_cols;
  if (dof <= 0) {
    s.covariance_error = "no redundancy (residuals <= parameters)";
    return;
  }
  const double sigma2 = 2 * cost / dof;
  if (o.covariance_method == BundleAdjustmentOptions::CovarianceMethod::kCeres) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    co.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
    co.num_threads = o.num_threads;
    ceres::Covariance covariance(co);
    const std::vector<std::pair<const double*, const double*>> wanted = {{camera, camera}};
    if (!covariance.Compute(wanted, ba.problem.get())) {
      s.covariance_error = "ceres::Covariance failed: the Jacobian is rank deficient";
      return;
    }
    const int n = model.num_params();
    std::vector<double> c(n * n);
    covariance.GetCovarianceBlock(camera, camera, c.data());
    for (int i = 0; i < n; ++i) s.intrinsic_stddev[i] = std::sqrt(std::max(0.0, c[i * n + i]) * sigma2);
    return;
  }
  const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor, int>> J(
      crs.num_rows, crs.num_cols, static_cast<int>(crs.values.size()), crs.rows.data(), crs.cols.data(),
      crs.values.data());
  const Eigen::SparseMatrix<double> H = Eigen::SparseMatrix<double>(J.transpose()) * J;
  // Tangent coordinates of the camera block = its free parameters, in order.
  std::vector<int> free;
  const std::vector<std::string> names = model.param_names();
  for (int i = 0; i < model.num_params(); ++i)
    if (std::find(o.constant_intrinsics.begin(), o.constant_intrinsics.end(), names[i]) ==
        o.constant_intrinsics.end())
      free.push_back(i);
  const int n = static_cast<int>(free.size());
  const int num_points = static_cast<int>(ba.points.size());
  const int first = crs.num_cols - 3 * num_points - n;
  const Eigen::MatrixXd columns = InverseColumnsBySchur(H, num_points, first, n);
  if (columns.size() == 0) {
    s.covariance_error = "JᵀJ is singular: a point, pose or camera parameter is not determined by the data";
    return;
  }
  for (int k = 0; k < n; ++k) s.intrinsic_stddev[free[k]] = std::sqrt(std::max(0.0, columns(first + k, k)) * sigma2);
}

// Every point, or (skip_points_of_constant_frames) those seen by a frame that moves.
std::vector<int> PointsToAdjust(const Reconstruction& rec, const BundleAdjustmentOptions& o) {
  std::vector<int> ids;
  ids.reserve(rec.points.size());
  for (const auto& [id, p] : rec.points) {
    bool moves = !o.skip_points_of_constant_frames;
    for (std::size_t k = 0; !moves && k < p.observations.size(); ++k)
      moves = !o.constant_frames.count(p.observations[k].frame);
    if (moves) ids.push_back(id);
  }
  return ids;
}

void CheckObservedFramesHavePoses(const Reconstruction& rec) {
  for (const auto& [id, p] : rec.points)
    for (const Observation& o : p.observations)
      if (!rec.poses.count(o.frame))
        throw GeometryError(
            fmt::format("bundle adjustment: point {} observes frame {}, which has no pose", id, o.frame));
}

}  // namespace

void BundleAdjustmentOptions::Check() const {
  const auto fail = [](const std::string& what) { throw InvalidArgument("bundle adjustment: " + what); };
  if (!(loss_scale_px > 0)) fail(fmt::format("loss_scale_px = {} must be > 0", loss_scale_px));
  if (max_iterations < 0) fail(fmt::format("max_iterations = {} must be >= 0", max_iterations));
  if (!(function_tolerance > 0)) fail(fmt::format("function_tolerance = {} must be > 0", function_tolerance));
  if (num_threads < 1) fail(fmt::format("num_threads = {} must be >= 1", num_threads));
  if (feature_budget < 0) fail(fmt::format("feature_budget = {} must be >= 0", feature_budget));
  if (!(max_reprojection_error_px > 0))
    fail(fmt::format("max_reprojection_error_px = {} must be > 0", max_reprojection_error_px));
  if (min_track_length < 2) fail(fmt::format("min_track_length = {} must be >= 2", min_track_length));
  if (!(min_triangulation_angle_deg >= 0))
    fail(fmt::format("min_triangulation_angle_deg = {} must be >= 0", min_triangulation_angle_deg));
  if (filter_rounds < 1) fail(fmt::format("filter_rounds = {} must be >= 1", filter_rounds));
  const std::vector<std::string> names = MakeCameraModel(camera_model)->param_names();
  for (const std::string& name : constant_intrinsics)
    if (std::find(names.begin(), names.end(), name) == names.end())
      fail(fmt::format("constant_intrinsics: '{}' is not a parameter of the camera model ({})", name,
                       fmt::join(names, ", ")));
}

std::string BundleAdjustmentSummary::ToString() const {
  std::string s = fmt::format(
      "BA: {} frames, {} points ({} in budget), {} observations; RMS {:.4f} -> {:.4f} px; {} iterations, {:.3f} s "
      "(Ceres: preprocessing {:.3f}, linear solver {:.3f}, residuals {:.3f}, Jacobians {:.3f}), {}; removed {} "
      "observations, {} points",
      frames, points, points_in_budget, observations, initial_rms_px, final_rms_px, iterations, time_s,
      preprocessor_s, linear_solver_s, residual_s, jacobian_s, termination, removed_observations, removed_points);
  for (std::size_t i = 0; i < intrinsic_stddev.size(); ++i)
    s += fmt::format("; {} = {:.6g} ± {:.3g}", intrinsic_names[i], intrinsic_values[i], intrinsic_stddev[i]);
  if (!covariance_error.empty()) s += "; covariance: " + covariance_error;
  return s;
}

double RmsReprojectionError(const Reconstruction& rec, CameraModelId id) {
  const auto model = MakeCameraModel(id);
  const std::vector<double> camera = model->ParamsFromIntrinsics(rec.intrinsics);
  double sum = 0;
  long n = 0;
  for (const auto& [pid, p] : rec.points)
    for (const Observation& o : p.observations) {
      const double e = model->ReprojectionError(camera, rec.poses.at(o.frame).Transform(p.xyz), o.pixel);
      sum += e * e;
      ++n;
    }
  return n ? std::sqrt(sum / n) : 0;
}

BundleAdjustmentSummary BundleAdjust(Reconstruction& rec, const BundleAdjustmentOptions& o) {
  o.Check();
  CheckObservedFramesHavePoses(rec);
  const auto start = std::chrono::steady_clock::now();
  const auto model = MakeCameraModel(o.camera_model);
  if (rec.poses.size() < 2)
    throw GeometryError(fmt::format("bundle adjustment: {} registered frame(s), need at least 2", rec.poses.size()));
  BundleAdjustmentSummary s;
  for (int round = 0; round < o.filter_rounds; ++round) {
    Parameters params(rec, *model);
    const std::vector<int> candidates = PointsToAdjust(rec, o);
    const std::vector<int> selected = SelectPointsWithinBudget(rec, {o.feature_budget, o.budget_seed}, candidates);
    BaProblem ba(o);
    AddResiduals(rec, selected, *model, CameraFixed(o, *model), params, ba);
    if (ba.frames.size() < 2)
      throw GeometryError(fmt::format("bundle adjustment: the points observe {} frame(s), need at least 2",
                                      ba.frames.size()));
    FixCamera(o, *model, params, ba);
    FixGauge(o, params, ba);
    ceres::Solver::Options so = SolverOptions(o);
    SetSchurOrdering(params, ba, so);
    const double initial = Rms(ba, params, *model);
    ceres::Solver::Summary cs;
    ceres::Solve(so, ba.problem.get(), &cs);
    if (!cs.IsSolutionUsable())  // the reconstruction is left as it was
      throw GeometryError("bundle adjustment failed: " + cs.message);

    if (round == 0) s.initial_rms_px = initial;
    s.final_rms_px = Rms(ba, params, *model);
    s.iterations += static_cast<int>(cs.iterations.size()) - 1;
    s.preprocessor_s += cs.preprocessor_time_in_seconds;
    s.linear_solver_s += cs.linear_solver_time_in_seconds;
    s.residual_s += cs.residual_evaluation_time_in_seconds;
    s.jacobian_s += cs.jacobian_evaluation_time_in_seconds;
    s.termination = ceres::TerminationTypeToString(cs.termination_type);
    s.usable = cs.IsSolutionUsable();
    s.frames = static_cast<int>(ba.frames.size());
    s.points_in_budget = static_cast<int>(ba.points.size());
    s.observations = static_cast<int>(ba.observations.size());
    s.observations_per_frame.clear();
    for (const auto& [id, ob] : ba.observations) ++s.observations_per_frame[ob.frame];

    params.Store(rec, *model);
    if (o.feature_budget > 0) {  // the points outside the budget, alone, against the new poses
      std::vector<int> rest;
      const std::set<int> in(ba.points.begin(), ba.points.end());
      for (int id : candidates)
        if (!in.count(id)) rest.push_back(id);
      RefinePointsWithPosesHeld(rec, rest, *model, {ba.loss.get(), o.max_iterations, o.function_tolerance});
    }
    const auto [obs, points] = Filter(rec, o, *model);
    s.removed_observations += obs;
    s.removed_points += points;
    if (obs == 0 && points == 0) break;
  }
  s.points = static_cast<int>(rec.points.size());
  if (o.compute_intrinsics_covariance && o.refine_intrinsics) ComputeIntrinsicsCovariance(rec, o, *model, s);
  s.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

}  // namespace v2m::sfm
