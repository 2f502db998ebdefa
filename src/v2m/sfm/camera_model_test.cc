#include "v2m/sfm/camera_model.h"

#include "v2m/core/error.h"
#include "v2m/synth/random.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

Intrinsics TestCamera() {
  Intrinsics in;
  in.width = 640;
  in.height = 480;
  in.fx = in.fy = 520;
  in.cx = 321.5;
  in.cy = 238.25;
  in.distortion.k1 = -0.12;
  in.distortion.k2 = 0.03;
  return in;
}

TEST(PerspectiveRadial, ProjectionEqualsIntrinsicsProject) {
  const Intrinsics in = TestCamera();
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  const std::vector<double> params = model->ParamsFromIntrinsics(in);
  synth::Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const Vec3d X(rng.Uniform(-2, 2), rng.Uniform(-1.5, 1.5), rng.Uniform(2, 10));
    Vec2d pixel;
    PerspectiveRadial::Project(params.data(), X.data(), pixel.data());
    EXPECT_LT((pixel - in.Project(X)).norm(), 1e-10) << X.transpose();
  }
}

TEST(PerspectiveRadial, IntrinsicsRoundTrip) {
  const Intrinsics in = TestCamera();
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  const Intrinsics back = model->IntrinsicsFromParams(model->ParamsFromIntrinsics(in), in);
  EXPECT_EQ(back.width, in.width);
  EXPECT_EQ(back.height, in.height);
  EXPECT_EQ(back.fx, in.fx);
  EXPECT_EQ(back.fy, in.fy);
  EXPECT_EQ(back.cx, in.cx);
  EXPECT_EQ(back.cy, in.cy);
  EXPECT_EQ(back.distortion.k1, in.distortion.k1);
  EXPECT_EQ(back.distortion.k2, in.distortion.k2);
}

TEST(PerspectiveRadial, RejectsIntrinsicsItCannotRepresent) {
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  Intrinsics in = TestCamera();
  in.fy = 530;
  EXPECT_THROW(model->ParamsFromIntrinsics(in), InvalidArgument);
  in = TestCamera();
  in.distortion.p1 = 1e-3;
  EXPECT_THROW(model->ParamsFromIntrinsics(in), InvalidArgument);
  in = TestCamera();
  in.fx = in.fy = -1;
  EXPECT_THROW(model->ParamsFromIntrinsics(in), GeometryError);
  EXPECT_THROW(ParseCameraModelId("fisheye"), InvalidArgument);
}

// The model's reprojection cost: its Jacobians against central
// differences of the same residual, for every parameter block.
TEST(PerspectiveRadial, CostJacobianMatchesNumericDifferentiation) {
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  std::vector<double> cam = model->ParamsFromIntrinsics(TestCamera());
  std::unique_ptr<ceres::CostFunction> cost(model->NewReprojectionCost(Vec2d(300, 200)));
  synth::Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    double pose[7] = {1, rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2),
                      rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)};
    const double n = std::sqrt(pose[0] * pose[0] + pose[1] * pose[1] + pose[2] * pose[2] + pose[3] * pose[3]);
    for (int k = 0; k < 4; ++k) pose[k] /= n;
    double X[3] = {rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(6, 10)};
    std::vector<double*> blocks = {pose, X, cam.data()};
    const std::vector<int> sizes = {7, 3, 5};
    double residual[2];
    std::vector<std::vector<double>> jac(3);
    std::vector<double*> jac_ptr(3);
    for (int b = 0; b < 3; ++b) {
      jac[b].resize(2 * sizes[b]);
      jac_ptr[b] = jac[b].data();
    }
    ASSERT_TRUE(cost->Evaluate(blocks.data(), residual, jac_ptr.data()));
    for (int b = 0; b < 3; ++b) {
      for (int k = 0; k < sizes[b]; ++k) {
        const double h = 1e-6 * std::max(1.0, std::abs(blocks[b][k]));
        const double saved = blocks[b][k];
        double rp[2], rm[2];
        blocks[b][k] = saved + h;
        cost->Evaluate(blocks.data(), rp, nullptr);
        blocks[b][k] = saved - h;
        cost->Evaluate(blocks.data(), rm, nullptr);
        blocks[b][k] = saved;
        for (int r = 0; r < 2; ++r) {
          const double numeric = (rp[r] - rm[r]) / (2 * h);
          const double analytic = jac[b][r * sizes[b] + k];
          EXPECT_NEAR(analytic, numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
              << "block " << b << " param " << k << " residual " << r;
        }
      }
    }
  }
}

// The fixed-camera cost equals the full cost's residual and pose/point Jacobians.
TEST(PerspectiveRadial, FixedCameraCostEqualsTheFullCost) {
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  std::vector<double> cam = model->ParamsFromIntrinsics(TestCamera());
  std::unique_ptr<ceres::CostFunction> full(model->NewReprojectionCost(Vec2d(310, 250)));
  std::unique_ptr<ceres::CostFunction> fixed(model->NewReprojectionCostFixedCamera(Vec2d(310, 250), cam));
  double pose[7] = {0.99, 0.1, -0.05, 0.02, 0.3, -0.2, 0.1};
  const double n = std::sqrt(pose[0] * pose[0] + pose[1] * pose[1] + pose[2] * pose[2] + pose[3] * pose[3]);
  for (int k = 0; k < 4; ++k) pose[k] /= n;
  double X[3] = {0.5, 0.4, 6};
  double* full_blocks[3] = {pose, X, cam.data()};
  double* fixed_blocks[2] = {pose, X};
  double r1[2], r2[2], jp1[14], jx1[6], jc1[10], jp2[14], jx2[6];
  double* j1[3] = {jp1, jx1, jc1};
  double* j2[2] = {jp2, jx2};
  ASSERT_TRUE(full->Evaluate(full_blocks, r1, j1));
  ASSERT_TRUE(fixed->Evaluate(fixed_blocks, r2, j2));
  for (int r = 0; r < 2; ++r) EXPECT_EQ(r1[r], r2[r]);
  for (int k = 0; k < 14; ++k) EXPECT_EQ(jp1[k], jp2[k]);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(jx1[k], jx2[k]);
  EXPECT_THROW(model->NewReprojectionCostFixedCamera(Vec2d(0, 0), {500, 1, 2}), InvalidArgument);
}

// The analytic cost against Ceres' autodiff of the templated projection (the
// definition of the model) on random poses, points and cameras.
struct AutodiffRadialResidual {
  template <typename T>
  bool operator()(const T* pose, const T* point, const T* params, T* residual) const {
    T p[3];
    ceres::UnitQuaternionRotatePoint(pose, point, p);
    for (int k = 0; k < 3; ++k) p[k] += pose[4 + k];
    T pixel[2];
    PerspectiveRadial::Project(params, p, pixel);
    residual[0] = pixel[0] - T(observed.x());
    residual[1] = pixel[1] - T(observed.y());
    return true;
  }
  Vec2d observed;
};

TEST(PerspectiveRadial, AnalyticCostEqualsAutodiff) {
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  synth::Rng rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec2d observed(rng.Uniform(0, 640), rng.Uniform(0, 480));
    std::vector<double> cam = {rng.Uniform(300, 900), rng.Uniform(300, 340), rng.Uniform(220, 260),
                               rng.Uniform(-0.2, 0.2), rng.Uniform(-0.05, 0.05)};
    double pose[7] = {1, rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5),
                      rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)};
    const double n = std::sqrt(pose[0] * pose[0] + pose[1] * pose[1] + pose[2] * pose[2] + pose[3] * pose[3]);
    for (int k = 0; k < 4; ++k) pose[k] /= n;
    double X[3] = {rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(5, 10)};
    std::unique_ptr<ceres::CostFunction> analytic(model->NewReprojectionCost(observed));
    std::unique_ptr<ceres::CostFunction> fixed(model->NewReprojectionCostFixedCamera(observed, cam));
    ceres::AutoDiffCostFunction<AutodiffRadialResidual, 2, 7, 3, 5> reference(new AutodiffRadialResidual{observed});
    double* blocks[3] = {pose, X, cam.data()};
    double ra[2], rr[2], rf[2], jpa[14], jxa[6], jca[10], jpr[14], jxr[6], jcr[10], jpf[14], jxf[6];
    double* ja[3] = {jpa, jxa, jca};
    double* jr[3] = {jpr, jxr, jcr};
    double* jf[2] = {jpf, jxf};
    ASSERT_TRUE(analytic->Evaluate(blocks, ra, ja));
    ASSERT_TRUE(reference.Evaluate(blocks, rr, jr));
    ASSERT_TRUE(fixed->Evaluate(blocks, rf, jf));
    const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
    for (int r = 0; r < 2; ++r) EXPECT_TRUE(near(ra[r], rr[r])) << ra[r] << " vs " << rr[r];
    for (int k = 0; k < 14; ++k) EXPECT_TRUE(near(jpa[k], jpr[k])) << "pose " << k << ": " << jpa[k] << " vs " << jpr[k];
    for (int k = 0; k < 6; ++k) EXPECT_TRUE(near(jxa[k], jxr[k])) << "point " << k;
    for (int k = 0; k < 10; ++k) EXPECT_TRUE(near(jca[k], jcr[k])) << "camera " << k;
    for (int k = 0; k < 14; ++k) EXPECT_EQ(jpf[k], jpa[k]);
    for (int k = 0; k < 6; ++k) EXPECT_EQ(jxf[k], jxa[k]);
    // Residual only (no Jacobians requested) is the same number.
    double r0[2];
    ASSERT_TRUE(analytic->Evaluate(blocks, r0, nullptr));
    EXPECT_EQ(r0[0], ra[0]);
    EXPECT_EQ(r0[1], ra[1]);
  }
}

// The point block of the cost against core's analytic ProjectJacobian.
TEST(PerspectiveRadial, PointJacobianMatchesIntrinsicsProjectJacobian) {
  const Intrinsics in = TestCamera();
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  std::vector<double> cam = model->ParamsFromIntrinsics(in);
  std::unique_ptr<ceres::CostFunction> cost(model->NewReprojectionCost(Vec2d(0, 0)));
  double pose[7] = {1, 0, 0, 0, 0, 0, 0};
  double X[3] = {0.7, -0.4, 3.0};
  std::vector<double*> blocks = {pose, X, cam.data()};
  double residual[2], jp[14], jx[6], jc[10];
  double* jac[3] = {jp, jx, jc};
  ASSERT_TRUE(cost->Evaluate(blocks.data(), residual, jac));
  const Mat23d expected = in.ProjectJacobian(Vec3d(X[0], X[1], X[2]));
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(jx[r * 3 + k], expected(r, k), 1e-9);
}

}  // namespace
}  // namespace v2m::sfm
