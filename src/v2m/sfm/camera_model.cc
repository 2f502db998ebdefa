#include "v2m/sfm/camera_model.h"

#include "v2m/core/error.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <cmath>
#include <limits>

namespace v2m::sfm {
namespace {

// r = Project(R(q)·X + t) − observed, pose = (q, t), for any model with a templated Project.
template <class Model>
struct ReprojectionResidual {
  explicit ReprojectionResidual(const Vec2d& observed) : observed(observed) {}

  template <typename T>
  bool operator()(const T* pose, const T* point, const T* params, T* residual) const {
    const T* t = pose + 4;
    T p[3];
    ceres::UnitQuaternionRotatePoint(pose, point, p);
    p[0] += t[0];
    p[1] += t[1];
    p[2] += t[2];
    T pixel[2];
    Model::Project(params, p, pixel);
    residual[0] = pixel[0] - T(observed.x());
    residual[1] = pixel[1] - T(observed.y());
    return true;
  }

  Vec2d observed;
};

// The same with the camera parameters as constants.
template <class Model>
struct FixedCameraReprojectionResidual {
  FixedCameraReprojectionResidual(const Vec2d& observed, const std::vector<double>& camera)
      : full(observed), camera(camera) {}

  template <typename T>
  bool operator()(const T* pose, const T* point, T* residual) const {
    T params[Model::kNumParams];
    for (int i = 0; i < Model::kNumParams; ++i) params[i] = T(camera[i]);
    return full(pose, point, params, residual);
  }

  ReprojectionResidual<Model> full;
  std::vector<double> camera;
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
    return new ceres::AutoDiffCostFunction<ReprojectionResidual<PerspectiveRadial>, 2, 7, 3,
                                           PerspectiveRadial::kNumParams>(
        new ReprojectionResidual<PerspectiveRadial>(observed));
  }

  ceres::CostFunction* NewReprojectionCostFixedCamera(const Vec2d& observed,
                                                      const std::vector<double>& camera) const override {
    CheckSize(camera);
    return new ceres::AutoDiffCostFunction<FixedCameraReprojectionResidual<PerspectiveRadial>, 2, 7, 3>(
        new FixedCameraReprojectionResidual<PerspectiveRadial>(observed, camera));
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
