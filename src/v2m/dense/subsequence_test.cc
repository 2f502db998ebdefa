// Subsequence choice, depth range and label count, and their bad inputs.
#include "v2m/dense/depth_range.h"
#include "v2m/dense/subsequence.h"

#include "v2m/core/error.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

namespace v2m::dense {
namespace {

constexpr int kW = 200, kH = 150;

Mat34d Camera(const Vec3d& center, const Mat3d& R = Mat3d::Identity()) {
  Mat3d K;
  K << 150, 0, 100, 0, 150, 75, 0, 0, 1;
  Mat34d Rt;
  Rt << R, -R * center;
  return K * Rt;
}

// Frames along the x axis, 0.5 m apart, looking along +z at a scene 20 m away.
std::vector<FrameView> Line(int count, double step = 0.5) {
  std::vector<FrameView> f;
  for (int i = 0; i < count; ++i) f.push_back({v2m::testing::Numbered("f", i), Camera(Vec3d(i * step, 0, 0)), kW, kH, {}});
  return f;
}

TEST(Subsequence, TakesTheNearestQualifyingFramesAroundTheReference) {
  const auto frames = Line(15);
  SubsequenceOptions o;
  o.neighbours = 6;
  const Subsequence s = ChooseSubsequence(frames, 7, 20, o);
  EXPECT_EQ(s.neighbours, (std::vector<int>{4, 5, 6, 8, 9, 10}));
}

TEST(Subsequence, RejectsTinyAndExcessiveBaselines) {
  auto frames = Line(15);
  frames[6].P = Camera(Vec3d(3.5 + 1e-4, 0, 0));  // almost at the reference's centre
  SubsequenceOptions o;
  o.neighbours = 4;
  o.max_baseline_ratio = 0.06;  // ≤ 1.2 m at 20 m
  const Subsequence s = ChooseSubsequence(frames, 7, 20, o);
  EXPECT_EQ(s.neighbours, (std::vector<int>{5, 8, 9}));  // 6: too close; 4, 10: too far
  EXPECT_EQ(s.rejected_baseline_small, 1);
}

TEST(Subsequence, ZeroBaselineIsAClearError) {
  std::vector<FrameView> frames(3, FrameView{"same", Camera(Vec3d::Zero()), kW, kH, {}});
  try {
    ChooseSubsequence(frames, 0, 20, SubsequenceOptions{});
    FAIL();
  } catch (const GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("no frame qualifies"), std::string::npos) << e.what();
  }
}

TEST(Subsequence, NeighboursThatDoNotOverlapAreRejected) {
  auto frames = Line(3);
  // Frame 2 looks the other way.
  frames[2].P = Camera(Vec3d(1, 0, 0), Eigen::AngleAxisd(3.14159, Vec3d::UnitY()).toRotationMatrix());
  SubsequenceOptions o;
  o.max_angle_deg = 180;
  const Subsequence s = ChooseSubsequence(frames, 0, 20, o);
  EXPECT_EQ(s.neighbours, std::vector<int>{1});
  EXPECT_EQ(s.rejected_overlap, 1);
}

TEST(Subsequence, SharedPointsAreRequiredWhenVisibilityIsKnown) {
  auto frames = Line(3);
  for (std::uint64_t i = 0; i < 50; ++i) frames[0].point_ids.push_back(i), frames[1].point_ids.push_back(i + 45);
  for (std::uint64_t i = 0; i < 50; ++i) frames[2].point_ids.push_back(i);
  const Subsequence s = ChooseSubsequence(frames, 0, 20, SubsequenceOptions{});
  EXPECT_EQ(s.neighbours, std::vector<int>{2});  // frame 1 shares 5 < 10
  EXPECT_EQ(SharedPoints(frames[0].point_ids, frames[1].point_ids), 5);
}

TEST(DepthRange, RobustPercentilesAndMargins) {
  std::vector<double> d;
  for (int i = 0; i <= 100; ++i) d.push_back(10 + 0.1 * i);  // 10 … 20
  d.push_back(1000);  // an outlier beyond the 99th percentile's reach
  DepthRangeOptions o;
  o.low_percentile = 0, o.high_percentile = 100.0 / 101;
  const DepthRange r = DepthRangeFromDepths(d, o, "f");
  EXPECT_NEAR(r.d_min, 0.9 * 10, 1e-12);
  EXPECT_NEAR(r.d_max, 1.1 * 20, 1e-9);
  EXPECT_TRUE(r.from_points);
}

TEST(DepthRange, BadInputs) {
  DepthRangeOptions o;
  EXPECT_THROW(DepthRangeFromDepths({}, o, "f"), GeometryError);                 // no point visible
  EXPECT_THROW(DepthRangeFromDepths(std::vector<double>(20, -3), o, "f"), GeometryError);  // all behind
  o.margin_near = 1, o.margin_far = 1;
  EXPECT_THROW(DepthRangeFromDepths(std::vector<double>(20, 5), o, "f"), GeometryError);   // empty range
  o.margin_near = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

TEST(DepthRange, VisibleDepthsKeepPointsInFrontAndInside) {
  const Mat34d P = Camera(Vec3d::Zero());
  const std::vector<Vec3d> points = {{0, 0, 10}, {0, 0, -10}, {100, 0, 10}, {1, 1, 20}};
  EXPECT_EQ(VisibleDepths(P, kW, kH, points), (std::vector<double>{10, 20}));
}

TEST(DepthRange, FallbackFromTheOpticalAxes) {
  // Two cameras 2 m apart converging on the point (1, 0, 10).
  const Vec3d target(1, 0, 10);
  auto look_at = [&](const Vec3d& c) {
    const Vec3d z = (target - c).normalized(), x = Vec3d::UnitY().cross(z).normalized(), y = z.cross(x);
    Mat3d R;
    R << x.transpose(), y.transpose(), z.transpose();
    return Camera(c, R);
  };
  const Mat34d P0 = look_at(Vec3d::Zero()), P1 = look_at(Vec3d(2, 0, 0));
  const DepthRange r = DepthRangeFromAxes(P0, {P1}, DepthRangeOptions{}, "f");
  EXPECT_NEAR(r.median, target.norm(), 1e-9);  // depth along the reference's axis
  EXPECT_NEAR(r.d_min, 0.5 * target.norm(), 1e-9);
  EXPECT_NEAR(r.d_max, 2 * target.norm(), 1e-9);
  // Parallel axes never meet: a clear error.
  EXPECT_THROW(DepthRangeFromAxes(Camera(Vec3d::Zero()), {Camera(Vec3d(1, 0, 0))}, DepthRangeOptions{}, "f"), GeometryError);
}

TEST(DepthRange, LabelCountIsTheLongestEpipolarSegment) {
  // Pure x translation by b: the segment of every pixel is f·b·(1/d_min − 1/d_max) long.
  const Mat34d P0 = Camera(Vec3d::Zero()), P1 = Camera(Vec3d(0.2, 0, 0));
  DepthRange r;
  r.d_min = 10, r.d_max = 40;
  const double expected = 150 * 0.2 * (1.0 / 10 - 1.0 / 40);  // 2.25 px
  EXPECT_EQ(EpipolarLabelCount(P0, kW, kH, {P1}, {Vec2d(kW, kH)}, r, 1, "f"), static_cast<int>(std::ceil(expected)));
  EXPECT_EQ(EpipolarLabelCount(P0, kW, kH, {P1}, {Vec2d(kW, kH)}, r, 4, "f"), 9);  // 4 × 2.25 exactly
  // A neighbour that sees nothing of the reference.
  const Mat34d away = Camera(Vec3d(0, 0, 0), Eigen::AngleAxisd(3.14159, Vec3d::UnitY()).toRotationMatrix());
  EXPECT_THROW(EpipolarLabelCount(P0, kW, kH, {away}, {Vec2d(kW, kH)}, r, 1, "f"), GeometryError);
  r.d_max = 5;  // empty range
  EXPECT_THROW(EpipolarLabelCount(P0, kW, kH, {P1}, {Vec2d(kW, kH)}, r, 1, "f"), GeometryError);
}

}  // namespace
}  // namespace v2m::dense
