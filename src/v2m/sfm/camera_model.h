// The bundle adjustment's view of the camera shared by a sequence: a flat
// parameter vector, the residual of one observation as a Ceres cost function,
// and the conversion to and from core Intrinsics.
//
// This is the extension point for other central cameras. The BA never looks
// inside the parameters: it asks the model for the cost function of each
// observation (parameter blocks: the world→camera pose as a unit quaternion
// (w, x, y, z) followed by the translation t, the world point, the camera
// parameters), so a model with an angular residual (the central radial
// catadioptric camera of spec §A.2, planned) plugs in by implementing this
// interface. Residuals are in pixels, or pixel-equivalent units for angular
// models (angle × dρ/dθ), so that the BA's robust loss scale and outlier
// threshold keep their meaning in px.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/core/types.h"


#include <memory>
#include <string>
#include <vector>

// Declared only: Ceres' headers stay in camera_model.cc and bundle_adjustment.cc.
namespace ceres {
class CostFunction;
}  // namespace ceres

namespace v2m::sfm {

// Perspective pinhole with two radial coefficients and a single focal length
// (COLMAP's RADIAL): parameters (f, cx, cy, k1, k2),
//   x = X/Z, y = Y/Z, r² = x² + y², d = 1 + k1 r² + k2 r⁴,
//   u = f·x·d + cx,  v = f·y·d + cy,
// which is Intrinsics::Project with fx = fy = f and k3 = p1 = p2 = skew = 0.
struct PerspectiveRadial {
  static constexpr int kNumParams = 5;
  enum Param { kF = 0, kCx = 1, kCy = 2, kK1 = 3, kK2 = 4 };

  // Camera-frame point → pixel; templated for Ceres autodiff. Requires Z > 0
  // (not checked: the BA drops observations behind the camera beforehand).
  template <typename T>
  static void Project(const T* params, const T* point_camera, T* pixel) {
    const T x = point_camera[0] / point_camera[2];
    const T y = point_camera[1] / point_camera[2];
    const T r2 = x * x + y * y;
    const T d = T(1) + r2 * (params[kK1] + r2 * params[kK2]);
    pixel[0] = params[kF] * x * d + params[kCx];
    pixel[1] = params[kF] * y * d + params[kCy];
  }
};

enum class CameraModelId { kPerspectiveRadial };

// "perspective_radial"; throws InvalidArgument for anything else.
CameraModelId ParseCameraModelId(const std::string& name);

class CameraModel {
 public:
  virtual ~CameraModel() = default;

  virtual CameraModelId id() const = 0;
  virtual std::string name() const = 0;
  virtual int num_params() const = 0;
  // One name per parameter, in order ("f", "cx", …): the BA's options name
  // the parameters to hold constant with these.
  virtual std::vector<std::string> param_names() const = 0;
  // Index of the parameter that sets the image scale (the focal length), for
  // the self-calibration report.
  virtual int focal_param() const = 0;

  // Throws InvalidArgument naming the field when `intrinsics` has something
  // the model cannot represent (e.g. fx ≠ fy, skew, k3, p1, p2 for RADIAL).
  virtual std::vector<double> ParamsFromIntrinsics(const Intrinsics& intrinsics) const = 0;
  // The image size is taken from `size_of`.
  virtual Intrinsics IntrinsicsFromParams(const std::vector<double>& params,
                                          const Intrinsics& size_of) const = 0;

  // The cost of observing a world point at `observed` (pixels). Parameter
  // blocks: pose (7: quaternion w x y z, translation), point (3), camera
  // (num_params). One pose block rather than two halves the blocks of the
  // Schur complement (measured: 25 % less time per iteration).
  // The caller owns the result (or hands it to a ceres::Problem).
  virtual ceres::CostFunction* NewReprojectionCost(const Vec2d& observed) const = 0;
  // The same residual with the camera fixed at `camera` (parameter blocks:
  // pose, point), for BAs that keep the intrinsics: no camera Jacobian, and
  // a smaller block in the reduced camera system. Both costs have analytic
  // Jacobians (camera_model.cc).
  virtual ceres::CostFunction* NewReprojectionCostFixedCamera(const Vec2d& observed,
                                                              const std::vector<double>& camera) const = 0;
  // The residual's norm (px) for a camera-frame point; +inf behind the camera.
  virtual double ReprojectionError(const std::vector<double>& params, const Vec3d& point_camera,
                                   const Vec2d& observed) const = 0;
  // Camera-frame ray (not normalised) through a pixel, for triangulation
  // angles and re-triangulation.
  virtual Vec3d Ray(const std::vector<double>& params, const Vec2d& pixel) const = 0;
};

std::unique_ptr<CameraModel> MakeCameraModel(CameraModelId id);

}  // namespace v2m::sfm
