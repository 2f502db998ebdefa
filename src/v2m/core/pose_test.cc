#include "v2m/core/pose.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace v2m {
namespace {

Mat3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

TEST(Pose, CenterAndTransformAgree) {
  std::mt19937 rng(1);
  const Pose pose = Pose::FromCenter(RandomRotation(rng), Vec3d(1, 2, 3));
  EXPECT_LT((pose.Center() - Vec3d(1, 2, 3)).norm(), 1e-14);
  EXPECT_LT(pose.Transform(Vec3d(1, 2, 3)).norm(), 1e-14);
}

TEST(Pose, QuaternionRoundTrip) {
  std::mt19937 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Pose pose{RandomRotation(rng), Vec3d::Random()};
    const Pose back = Pose::FromQuaternion(pose.Quaternion(), pose.t);
    EXPECT_LT((back.R - pose.R).norm(), 1e-14);
  }
  EXPECT_THROW(Pose::FromQuaternion(Vec4d::Zero(), Vec3d::Zero()), GeometryError);
}

TEST(Pose, CompositionAndInverse) {
  std::mt19937 rng(3);
  const Pose a{RandomRotation(rng), Vec3d(1, 0, 2)}, b{RandomRotation(rng), Vec3d(0, -1, 1)};
  const Vec3d X(0.3, 0.2, -0.7);
  EXPECT_LT(((a * b).Transform(X) - a.Transform(b.Transform(X))).norm(), 1e-14);
  EXPECT_LT(((a * a.Inverse()).Transform(X) - X).norm(), 1e-14);
}

TEST(Pose, RotationCheck) {
  std::mt19937 rng(4);
  const Mat3d R = RandomRotation(rng);
  EXPECT_TRUE(IsRotation(R));
  EXPECT_FALSE(IsRotation(-R));                 // det −1
  EXPECT_FALSE(IsRotation(1.01 * R));           // not orthonormal
  EXPECT_THROW(ValidatePose({-R, Vec3d::Zero()}, "frame 3"), GeometryError);
  EXPECT_THROW(ValidatePose({R, Vec3d(NAN, 0, 0)}, "frame 3"), GeometryError);
}

TEST(Pose, NearestRotationUndoesAPerturbation) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 1e-5);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3d R = RandomRotation(rng);
    Mat3d E;
    for (int k = 0; k < 9; ++k) E(k / 3, k % 3) = noise(rng);
    const Mat3d noisy = R + E;
    EXPECT_GT(RotationDeviation(noisy), 1e-6);  // the perturbation is seen
    const Mat3d repaired = NearestRotation(noisy);
    EXPECT_LT(RotationDeviation(repaired), 1e-14);
    // The correction is of the perturbation's size (the symmetric part of
    // RᵀE is removed, the antisymmetric part is a tiny rotation): ≤ 2 |E|.
    EXPECT_LT((repaired - R).norm(), 2 * E.norm());
  }
  const Mat3d R = RandomRotation(rng);
  EXPECT_LT((NearestRotation(R) - R).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(RotationDeviation(R), 1e-14);
  EXPECT_NEAR(RotationDeviation(1.01 * R), 1.01 * 1.01 * 1.01 - 1, 1e-12);  // |det − 1| > |RᵀR − I|
  EXPECT_EQ(RotationDeviation(Mat3d::Constant(NAN)), std::numeric_limits<double>::infinity());
  // A reflection's nearest rotation has det +1.
  EXPECT_NEAR(NearestRotation(-R).determinant(), 1, 1e-12);
}

TEST(DecomposeProjection, RoundTripWithAnyScaleAndSign) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Mat3d K;
    K << 600 + 200 * u(rng), 2 * u(rng), 320 + 20 * u(rng), 0, 600 + 200 * u(rng), 240 + 20 * u(rng), 0, 0, 1;
    const Pose pose{RandomRotation(rng), Vec3d(u(rng), u(rng), 5 + u(rng))};
    const double scale = (trial % 2 ? -1 : 1) * std::pow(10.0, 3 * u(rng));
    const Mat34d P = scale * K * pose.Matrix();
    const ProjectionDecomposition d = DecomposeProjection(P);
    EXPECT_LT((d.K - K).norm() / K.norm(), 1e-12) << trial;
    EXPECT_LT((d.pose.R - pose.R).norm(), 1e-12) << trial;
    EXPECT_LT((d.pose.t - pose.t).norm(), 1e-10) << trial;
    EXPECT_GT(d.K(0, 0), 0);
    EXPECT_GT(d.K(1, 1), 0);
    EXPECT_NEAR(d.pose.R.determinant(), 1, 1e-12);
  }
}

TEST(DecomposeProjection, SingularMatrixIsAGeometryError) {
  Mat34d P = Mat34d::Zero();
  P(0, 0) = 1;
  P(1, 1) = 1;
  EXPECT_THROW(DecomposeProjection(P), GeometryError);
  P(2, 2) = NAN;
  EXPECT_THROW(DecomposeProjection(P), GeometryError);
}

}  // namespace
}  // namespace v2m
