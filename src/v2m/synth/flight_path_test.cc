#include "v2m/synth/flight_path.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3d OpticalAxis(const Pose& p) { return p.R.row(2).transpose(); }
double TiltDeg(const Pose& p) { return std::acos(-OpticalAxis(p).z()) * 180 / kPi; }

ViewHints Hints() {
  ViewHints h;
  h.centre = Vec3d(5, -3, 0);
  h.half_extent = Vec2d(70, 60);
  return h;
}

TEST(LookPose, TiltHeadingAndImageAxes) {
  for (double tilt : {0.0, 0.3, 1.2, 89 * kPi / 180})
    for (double heading : {0.0, 1.0, -2.5}) {
      const Pose p = LookPose(Vec3d(1, 2, 30), heading, tilt);
      EXPECT_TRUE(IsRotation(p.R, 1e-12));
      EXPECT_NEAR(TiltDeg(p), tilt * 180 / kPi, 1e-9);
      EXPECT_LT((p.Center() - Vec3d(1, 2, 30)).norm(), 1e-12);
      // Image x is horizontal; image y points down in the world.
      EXPECT_NEAR(p.R.row(0).z(), 0, 1e-12);
      EXPECT_LE(p.R.row(1).z(), 1e-12);
      if (tilt > 0.1) {  // the axis points along the heading
        const Vec3d a = OpticalAxis(p);
        EXPECT_NEAR(std::atan2(a.y(), a.x()), std::remainder(heading, 2 * kPi), 1e-9);
      }
    }
}

TEST(FlightPath, OrbitLooksAtTheCentreFromConstantAltitude) {
  FlightOptions o;
  o.path = PathKind::kOrbit;
  o.frames = 60;
  o.altitude = 70;
  o.tilt_deg = 40;
  const Intrinsics k = MakeIntrinsics(640, 480, 60);
  const auto poses = MakeFlightPath(o, Hints(), k);
  ASSERT_EQ(poses.size(), 60u);
  double step = -1;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Vec3d c = poses[i].Center();
    EXPECT_NEAR(c.z(), 70, 1e-9);
    EXPECT_NEAR(TiltDeg(poses[i]), 40, 1e-9);
    // The optical axis meets the ground at the centre.
    const Vec3d a = OpticalAxis(poses[i]);
    const Vec3d ground = c + a * (-c.z() / a.z());
    EXPECT_LT((ground - Hints().centre).norm(), 1e-6);
    const double s = (poses[(i + 1) % poses.size()].Center() - c).norm();
    if (step < 0) step = s;
    EXPECT_NEAR(s, step, 1e-6);
  }
  // A slow flight: ~6° per frame, a few metres between frames.
  EXPECT_GT(step, 3);
  EXPECT_LT(step, 10);
}

TEST(FlightPath, LawnmowerCoversTheExtentInStrips) {
  FlightOptions o;
  o.path = PathKind::kLawnmower;
  o.frames = 80;
  o.altitude = 60;
  o.tilt_deg = 30;
  const auto poses = MakeFlightPath(o, Hints(), MakeIntrinsics(640, 480, 60));
  ASSERT_EQ(poses.size(), 80u);
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const Pose& p : poses) {
    const Vec3d c = p.Center();
    EXPECT_NEAR(c.z(), 60, 1e-9);
    EXPECT_NEAR(TiltDeg(p), 30, 1e-9);
    xmin = std::min(xmin, c.x());
    xmax = std::max(xmax, c.x());
    ymin = std::min(ymin, c.y());
    ymax = std::max(ymax, c.y());
  }
  EXPECT_NEAR(ymin, -63, 1e-6);
  EXPECT_NEAR(ymax, 57, 1e-6);
  EXPECT_LE(xmin, -65 + 1e-6);
  EXPECT_GE(xmax, 75 - 1e-6);
  // Equal arc-length spacing: consecutive centres are never far apart.
  for (std::size_t i = 0; i + 1 < poses.size(); ++i)
    EXPECT_LT((poses[i + 1].Center() - poses[i].Center()).norm(), 20);
}

TEST(FlightPath, LineLooksSidewaysAtEvenSpacing) {
  FlightOptions o;
  o.path = PathKind::kLine;
  o.frames = 11;
  o.altitude = 7;
  o.tilt_deg = 88;
  ViewHints h = Hints();
  h.line_offset = 20;
  const auto poses = MakeFlightPath(o, h, MakeIntrinsics(320, 240, 60));
  ASSERT_EQ(poses.size(), 11u);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Vec3d c = poses[i].Center();
    EXPECT_NEAR(c.y(), -23, 1e-9);
    EXPECT_NEAR(c.z(), 7, 1e-9);
    EXPECT_NEAR(c.x(), -65 + 14.0 * i, 1e-9);
    EXPECT_NEAR(OpticalAxis(poses[i]).x(), 0, 1e-12);
    EXPECT_GT(OpticalAxis(poses[i]).y(), 0.99);
  }
}

TEST(FlightPath, RejectsBadOptions) {
  const Intrinsics k = MakeIntrinsics(64, 48, 60);
  FlightOptions o;
  o.frames = 1;
  EXPECT_THROW(MakeFlightPath(o, Hints(), k), InvalidArgument);
  o.frames = 10;
  o.tilt_deg = 89.5;
  EXPECT_THROW(MakeFlightPath(o, Hints(), k), InvalidArgument);
  o.tilt_deg = -1;
  EXPECT_THROW(MakeFlightPath(o, Hints(), k), InvalidArgument);
  o.tilt_deg = 20;
  o.altitude = 0;
  EXPECT_THROW(MakeFlightPath(o, Hints(), k), InvalidArgument);
  EXPECT_THROW(MakeIntrinsics(0, 48, 60), InvalidArgument);
  EXPECT_THROW(MakeIntrinsics(64, 48, 180), InvalidArgument);
  EXPECT_THROW(ParsePathKind("spiral"), InvalidArgument);
}

TEST(Intrinsics, PrincipalPointAtTheImageCentre) {
  const Intrinsics k = MakeIntrinsics(640, 480, 60);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  EXPECT_NEAR(k.fx, 320 / std::tan(30 * kPi / 180), 1e-9);
  EXPECT_EQ(k.fx, k.fy);
}

TEST(InterpolatePose, HalfwayBetweenTwoPoses) {
  const Pose a = LookPose(Vec3d(0, 0, 10), 0, 0.5), b = LookPose(Vec3d(2, 0, 10), 0.2, 0.5);
  const Pose m = InterpolatePose(a, b, 0.5);
  EXPECT_LT((m.Center() - Vec3d(1, 0, 10)).norm(), 1e-12);
  EXPECT_TRUE(IsRotation(m.R, 1e-9));
  const Pose same = InterpolatePose(a, b, 0);
  EXPECT_LT((same.R - a.R).norm(), 1e-12);
}

TEST(FlightPath, WalkLooksAroundWhileItGoesRoundTheEllipse) {
  FlightOptions o;
  o.path = PathKind::kWalk;
  o.frames = 100;
  o.altitude = 1.5;
  o.tilt_deg = 72;
  ViewHints h;
  h.centre = Vec3d(4, 3, 0);
  h.half_extent = Vec2d(2, 1.5);
  const auto poses = MakeFlightPath(o, h, MakeIntrinsics(640, 360, 70));
  ASSERT_EQ(poses.size(), 100u);
  double min_tilt = 90, max_tilt = 0, max_roll = 0, min_turn = 1e9, max_turn = -1e9;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Pose& p = poses[i];
    EXPECT_TRUE(IsRotation(p.R, 1e-9));
    const Vec3d c = p.Center();
    // On the ellipse up to the sway, at eye height up to the bob.
    const double r = std::hypot((c.x() - 4) / 2, (c.y() - 3) / 1.5);
    EXPECT_NEAR(r, 1.0, 0.04);
    EXPECT_NEAR(c.z(), 1.5, 0.021);
    min_tilt = std::min(min_tilt, TiltDeg(p));
    max_tilt = std::max(max_tilt, TiltDeg(p));
    max_roll = std::max(max_roll, std::abs(std::asin(p.R.row(0).z())) * 180 / kPi);
    // Heading relative to the direction of walking (counter-clockwise: the
    // ellipse's tangent), positive towards the inside of the loop.
    const double phi = std::atan2((c.y() - 3) / 1.5, (c.x() - 4) / 2);
    const Vec3d a = OpticalAxis(p);
    const double turn =
        std::remainder(std::atan2(a.y(), a.x()) - std::atan2(1.5 * std::cos(phi), -2 * std::sin(phi)), 2 * kPi) *
        180 / kPi;
    min_turn = std::min(min_turn, turn);
    max_turn = std::max(max_turn, turn);
  }
  EXPECT_NEAR(min_tilt, 64, 1.5);
  EXPECT_NEAR(max_tilt, 80, 1.5);
  EXPECT_GT(max_roll, 1.5);
  EXPECT_LT(max_roll, 2.5);
  EXPECT_NEAR(min_turn, 35 - 45, 6);
  EXPECT_NEAR(max_turn, 35 + 45, 6);
}

}  // namespace
}  // namespace v2m::synth
