#include "v2m/sfm/bearing_vectors.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::sfm {
namespace {

TEST(BearingVectors, RoundTripThroughTheDistortedCamera) {
  Intrinsics K = InitialIntrinsics(640, 480, 520.0);
  K.cx = 322.5;
  K.distortion.k1 = -0.12;
  K.distortion.k2 = 0.03;
  for (const Vec3d& X : {Vec3d(0, 0, 5), Vec3d(1.2, -0.8, 4), Vec3d(-2, 1.4, 3.5)}) {
    const Vec3d b = PixelToBearing(K, K.Project(X));
    EXPECT_NEAR(b.norm(), 1, 1e-12);
    EXPECT_LT(AngleBetween(b, X), 1e-9);
  }
}

TEST(BearingVectors, PrincipalPointIsTheAxisAndNoiseAngle) {
  const Intrinsics K = InitialIntrinsics(640, 480, 500.0);
  EXPECT_LT(AngleBetween(PixelToBearing(K, Vec2d(319.5, 239.5)), Vec3d::UnitZ()), 1e-12);
  // One pixel right of the centre subtends atan(1/f).
  EXPECT_NEAR(AngleBetween(PixelToBearing(K, Vec2d(320.5, 239.5)), Vec3d::UnitZ()), std::atan(1 / 500.0), 1e-12);
  EXPECT_DOUBLE_EQ(PixelNoiseToAngle(K, 0.5), 0.001);
}

TEST(BearingVectors, InitialIntrinsicsDefaultIsColmapsPrior) {
  const Intrinsics K = InitialIntrinsics(640, 480);
  EXPECT_DOUBLE_EQ(K.fx, 768);
  EXPECT_DOUBLE_EQ(K.fy, 768);
  EXPECT_DOUBLE_EQ(K.cx, 319.5);
  EXPECT_DOUBLE_EQ(K.cy, 239.5);
  EXPECT_TRUE(K.distortion.IsZero());
  EXPECT_DOUBLE_EQ(InitialIntrinsics(360, 640).fx, 768);  // portrait: the larger side
  EXPECT_THROW(InitialIntrinsics(640, 480, 0.0), InvalidArgument);
  EXPECT_THROW(InitialIntrinsics(640, 480, -5.0), InvalidArgument);
  EXPECT_THROW(InitialIntrinsics(0, 480), InvalidArgument);
}

TEST(BearingVectors, TrackBearingsFollowTheObservations) {
  const Intrinsics K = InitialIntrinsics(640, 480, 500.0);
  TrackSet tracks;
  tracks.width = 640, tracks.height = 480;
  tracks.frame_names = {"a", "b"};
  tracks.tracks.resize(2);
  tracks.tracks[0].observations = {{0, Vec2d(10, 20)}, {1, Vec2d(30, 40)}};
  tracks.tracks[1].observations = {{1, Vec2d(600, 400)}};
  const auto b = TrackBearings(tracks, K);
  ASSERT_EQ(b.size(), 2u);
  ASSERT_EQ(b[0].size(), 2u);
  ASSERT_EQ(b[1].size(), 1u);
  EXPECT_LT(AngleBetween(b[0][1], K.Unproject(Vec2d(30, 40))), 1e-12);
  EXPECT_LT(AngleBetween(b[1][0], K.Unproject(Vec2d(600, 400))), 1e-12);
}

}  // namespace
}  // namespace v2m::sfm
