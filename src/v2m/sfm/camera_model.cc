#include "v2m/sfm/camera_model.h"

#include "v2m/core/error.h"

#include <ceres/sized_cost_function.h>

#include <algorithm>

#include <cmath>
#include <limits>

namespace v2m::sfm {
namespace {

// The rotated point p = R(q)·X by Ceres' UnitQuaternionRotatePoint formula
// (R(q) for a unit q), its derivative dp/dq (3×4, of the formula, so that it
// matches what autodiff gave before) and dp/dX = the formula's matrix.
void RotateWithJacobians(const double* q, const double* X, double* p, double* dp_dq, double* dp_dX) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double X0 = X[0], X1 = X[1], X2 = X[2];
  double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (w * y + x * z),
                 2 * (w * z + x * y),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                 2 * (x * z - w * y),     2 * (w * x + y * z),     1 - 2 * (x * x + y * y)};
  for (int r = 0; r < 3; ++r) p[r] = R[3 * r] * X0 + R[3 * r + 1] * X1 + R[3 * r + 2] * X2;
  if (dp_dX != nullptr) std::copy(R, R + 9, dp_dX);
  if (dp_dq == nullptr) return;
  // Row r, column (w, x, y, z).
  const double J[12] = {2 * (-z * X1 + y * X2), 2 * (y * X1 + z * X2),         2 * (-2 * y * X0 + x * X1 + w * X2),
                        2 * (-2 * z * X0 - w * X1 + x * X2),
                        2 * (z * X0 - x * X2),  2 * (y * X0 - 2 * x * X1 - w * X2), 2 * (x * X0 + z * X2),
                        2 * (w * X0 - 2 * z * X1 + y * X2),
                        2 * (-y * X0 + x * X1), 2 * (z * X0 + w * X1 - 2 * x * X2), 2 * (-w * X0 + z * X1 - 2 * y * X2),
                        2 * (x * X0 + y * X1)};
  std::copy(J, J + 12, dp_dq);
}

// PerspectiveRadial::Project with its derivatives with respect to the
// camera-frame point (2×3) and, if wanted, the parameters (2×5).
void ProjectRadialWithJacobians(const double* c, const double* P, double* pixel, double* du_dP, double* du_dc) {
  using M = PerspectiveRadial;
  const double iz = 1 / P[2];
  const double x = P[0] * iz, y = P[1] * iz;
  const double r2 = x * x + y * y;
  const double d = 1 + r2 * (c[M::kK1] + r2 * c[M::kK2]);
  const double dd = c[M::kK1] + 2 * c[M::kK2] * r2;  // ∂d/∂r²
  const double f = c[M::kF];
  pixel[0] = f * x * d + c[M::kCx];
  pixel[1] = f * y * d + c[M::kCy];
  // ∂(u, v)/∂(x, y), then the chain through x = X/Z, y = Y/Z.
  const double a = f * (d + 2 * x * x * dd), b = f * 2 * x * y * dd, e = f * (d + 2 * y * y * dd);
  du_dP[0] = a * iz, du_dP[1] = b * iz, du_dP[2] = -(a * x + b * y) * iz;
  du_dP[3] = b * iz, du_dP[4] = e * iz, du_dP[5] = -(b * x + e * y) * iz;
  if (du_dc == nullptr) return;
  const double r4 = r2 * r2;
  const double row_u[5] = {x * d, 1, 0, f * x * r2, f * x * r4};
  const double row_v[5] = {y * d, 0, 1, f * y * r2, f * y * r4};
  std::copy(row_u, row_u + 5, du_dc);
  std::copy(row_v, row_v + 5, du_dc + 5);
}

// r = Project(R(q)·X + t) − observed, pose = (q, t), with analytic
// Jacobians: autodiff of the same residual cost 3–4× more per evaluation and
// was a fifth of the whole SfM's CPU time. `camera` is the third parameter
// block (camera_block) or a constant of the cost; both costs share every
// operation, so their residuals and pose/point Jacobians are bit-identical.
void RadialResidual(const double* pose, const double* X, const double* camera, const Vec2d& observed,
                    double* residual, double** jacobians, bool camera_block) {
  double p[3], dp_dq[12], dp_dX[9], du_dP[6], du_dc[10];
  const bool want_pose = jacobians != nullptr && jacobians[0] != nullptr;
  const bool want_point = jacobians != nullptr && jacobians[1] != nullptr;
  const bool want_camera = camera_block && jacobians != nullptr && jacobians[2] != nullptr;
  RotateWithJacobians(pose, X, p, want_pose ? dp_dq : nullptr, want_point ? dp_dX : nullptr);
  for (int k = 0; k < 3; ++k) p[k] += pose[4 + k];
  double pixel[2];
  ProjectRadialWithJacobians(camera, p, pixel, du_dP, want_camera ? du_dc : nullptr);
  residual[0] = pixel[0] - observed.x();
  residual[1] = pixel[1] - observed.y();
  if (want_pose) {
    double* J = jacobians[0];  // 2×7: (q, t)
    for (int r = 0; r < 2; ++r) {
      const double* g = du_dP + 3 * r;
      for (int k = 0; k < 4; ++k) J[7 * r + k] = g[0] * dp_dq[k] + g[1] * dp_dq[4 + k] + g[2] * dp_dq[8 + k];
      for (int k = 0; k < 3; ++k) J[7 * r + 4 + k] = g[k];
    }
  }
  if (want_point) {
    double* J = jacobians[1];  // 2×3
    for (int r = 0; r < 2; ++r) {
      const double* g = du_dP + 3 * r;
      for (int k = 0; k < 3; ++k) J[3 * r + k] = g[0] * dp_dX[k] + g[1] * dp_dX[3 + k] + g[2] * dp_dX[6 + k];
    }
  }
  if (want_camera) std::copy(du_dc, du_dc + 10, jacobians[2]);
}

class RadialReprojectionCost final : public ceres::SizedCostFunction<2, 7, 3, PerspectiveRadial::kNumParams> {
 public:
  explicit RadialReprojectionCost(const Vec2d& observed) : observed_(observed) {}
  bool Evaluate(double const* const* blocks, double* residual, double** jacobians) const override {
    RadialResidual(blocks[0], blocks[1], blocks[2], observed_, residual, jacobians, true);
    return true;
  }

 private:
  Vec2d observed_;
};

class FixedCameraRadialReprojectionCost final : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  FixedCameraRadialReprojectionCost(const Vec2d& observed, const std::vector<double>& camera) : observed_(observed) {
    std::copy(camera.begin(), camera.end(), camera_);
  }
  bool Evaluate(double const* const* blocks, double* residual, double** jacobians) const override {
    RadialResidual(blocks[0], blocks[1], camera_, observed_, residual, jacobians, false);
    return true;
  }

 private:
  Vec2d observed_;
  double camera_[PerspectiveRadial::kNumParams];
};

class PerspectiveRadialModel final : public CameraModel {
 public:
  CameraModelId id() const override { return CameraModelId::kPerspectiveRadial; }
  std::string name() const override { return "perspective_radial"; }
  int num_params() const override { return PerspectiveRadial::kNumParams; }
  std::vector<std::string> param_names() const override { return {"f", "cx", "cy", "k1", "k2"}; }
  int focal_param() const override { return PerspectiveRadial::kF; }

  std::vector<double> ParamsFromIntrinsics(const Intrinsics& in) const override {
    in.Validate("camera for the perspective_radial model");
    const auto fail = [](const std::string& what) {
      throw InvalidArgument("camera model perspective_radial (f, cx, cy, k1, k2): " + what);
    };
    if (std::abs(in.fx - in.fy) > 1e-9 * in.fx)
      fail("fx = " + std::to_string(in.fx) + " differs from fy = " + std::to_string(in.fy) +
           "; the model has a single focal length");
    if (in.skew != 0) fail("skew = " + std::to_string(in.skew) + " must be 0");
    const Distortion& d = in.distortion;
    if (d.k3 != 0 || d.p1 != 0 || d.p2 != 0)
      fail("distortion k3, p1, p2 must be 0 (got " + std::to_string(d.k3) + ", " +
           std::to_string(d.p1) + ", " + std::to_string(d.p2) + ")");
    return {in.fx, in.cx, in.cy, d.k1, d.k2};
  }

  Intrinsics IntrinsicsFromParams(const std::vector<double>& p, const Intrinsics& size_of) const override {
    CheckSize(p);
    Intrinsics out;
    out.width = size_of.width;
    out.height = size_of.height;
    out.fx = out.fy = p[PerspectiveRadial::kF];
    out.cx = p[PerspectiveRadial::kCx];
    out.cy = p[PerspectiveRadial::kCy];
    out.distortion.k1 = p[PerspectiveRadial::kK1];
    out.distortion.k2 = p[PerspectiveRadial::kK2];
    return out;
  }

  ceres::CostFunction* NewReprojectionCost(const Vec2d& observed) const override {
    return new RadialReprojectionCost(observed);
  }

  ceres::CostFunction* NewReprojectionCostFixedCamera(const Vec2d& observed,
                                                      const std::vector<double>& camera) const override {
    CheckSize(camera);
    return new FixedCameraRadialReprojectionCost(observed, camera);
  }

  double ReprojectionError(const std::vector<double>& p, const Vec3d& X, const Vec2d& observed) const override {
    CheckSize(p);
    if (!(X.z() > 0)) return std::numeric_limits<double>::infinity();
    Vec2d pixel;
    PerspectiveRadial::Project(p.data(), X.data(), pixel.data());
    return (pixel - observed).norm();
  }

  Vec3d Ray(const std::vector<double>& p, const Vec2d& pixel) const override {
    return IntrinsicsFromParams(p, Intrinsics{}).Unproject(pixel);
  }

 private:
  static void CheckSize(const std::vector<double>& p) {
    if (p.size() != PerspectiveRadial::kNumParams)
      throw InvalidArgument("camera model perspective_radial: expected 5 parameters, got " +
                            std::to_string(p.size()));
  }
};

}  // namespace

CameraModelId ParseCameraModelId(const std::string& name) {
  if (name == "perspective_radial") return CameraModelId::kPerspectiveRadial;
  throw InvalidArgument("camera model: unknown name '" + name + "' (expected perspective_radial)");
}

std::unique_ptr<CameraModel> MakeCameraModel(CameraModelId id) {
  switch (id) {
    case CameraModelId::kPerspectiveRadial:
      return std::make_unique<PerspectiveRadialModel>();
  }
  throw InvalidArgument("camera model: unknown id " + std::to_string(static_cast<int>(id)));
}

}  // namespace v2m::sfm
