#include "v2m/dense/plane_sweep.h"

#include "v2m/core/error.h"
#include "v2m/dense/volume_optimiser.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace v2m::dense {
namespace {

constexpr int kW = 80, kH = 60;
constexpr double kF = 60, kDepth = 10;

// A random texture with pixel-level detail at integer coordinates.
std::uint8_t Texture(int x, int y) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^ static_cast<std::uint32_t>(y) * 19349663u;
  h ^= h >> 13, h *= 0x5bd1e995u, h ^= h >> 15;
  return static_cast<std::uint8_t>(h & 0xFF);
}

Mat3d K() {
  Mat3d k;
  k << kF, 0, kW / 2.0, 0, kF, kH / 2.0, 0, 0, 1;
  return k;
}

Mat34d Camera(const Vec3d& center) {
  Mat34d Rt;
  Rt << Mat3d::Identity(), -center;
  return K() * Rt;
}

// The fronto-parallel plane z = kDepth seen from a camera translated so that
// the reference pixel x appears at x + (sx, sy): I_k(u, v) = T(u − sx, v − sy).
cv::Mat ShiftedImage(int sx, int sy) {
  cv::Mat m(kH, kW, CV_8UC1);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) m.at<std::uint8_t>(v, u) = Texture(u - sx, v - sy);
  return m;
}

// Neighbour whose image is shifted by (sx, sy) px at depth kDepth: centre
// t = −shift·kDepth/f (x_k = x − f·t/d).
SweepView View(const ReferenceView& ref, int sx, int sy) {
  const Vec3d c(-sx * kDepth / kF, -sy * kDepth / kF, 0);
  return {ShiftedImage(sx, sy), ViewTransfer::Between(ref, Camera(c))};
}

// Labels with d_j* = kDepth exactly: 1/d from 2/d* (shift 2·3 px) to
// 2/(3 d*) (2 px) in S steps.
InverseDepthLabels Labels(int S) { return InverseDepthLabels(kDepth / 2, kDepth * 1.5, S); }

class PlaneSweepTest : public ::testing::TestWithParam<SweepCost> {};

TEST_P(PlaneSweepTest, FrontoParallelPlaneGivesTheExactLabel) {
  const ReferenceView ref(Camera(Vec3d::Zero()));
  const cv::Mat reference = ShiftedImage(0, 0);
  const std::vector<SweepView> views = {View(ref, 3, 0), View(ref, -3, 0), View(ref, 0, 3), View(ref, 0, -3)};
  // S = 4: one label = 1 px of shift; S = 8: half a pixel (bilinear samples).
  const int S = GetParam() == SweepCost::kCensus ? 4 : 8;
  const InverseDepthLabels labels = Labels(S);
  const int expected = S == 4 ? 3 : 6;
  ASSERT_NEAR(labels.Depth(expected), kDepth, 1e-9);
  PlaneSweepOptions o;
  o.cost = GetParam();
  const CostVolume volume = PlaneSweep(reference, views, labels, o);
  const LabelMap wta = WinnerTakesAll(volume, false);
  int checked = 0, exact = 0;
  for (int y = 10; y < kH - 10; ++y)
    for (int x = 10; x < kW - 10; ++x, ++checked) exact += wta.label[y * kW + x] == expected;
  EXPECT_EQ(exact, checked) << SweepCostName(GetParam());
  // SAD and census are exactly zero at the true plane (integer samples).
  if (GetParam() != SweepCost::kZncc) {
    EXPECT_EQ(volume.at(40, 30, expected), 0);
  }
}

TEST_P(PlaneSweepTest, LabelRangesGiveTheSameCostsInsideAndInfinityOutside) {
  const ReferenceView ref(Camera(Vec3d::Zero()));
  const cv::Mat reference = ShiftedImage(0, 0);
  const std::vector<SweepView> views = {View(ref, 3, 0), View(ref, -3, 0), View(ref, 0, 3)};
  const InverseDepthLabels labels = Labels(8);
  // Window 3 (direct horizontal sums) and 7 (running sums).
  for (const int window : {3, 7}) {
    SCOPED_TRACE(window);
    PlaneSweepOptions o;
    o.cost = GetParam();
    o.window = window;
    const CostVolume full = PlaneSweep(reference, views, labels, o);
    // Ranges that vary per pixel (narrow, empty-tiled columns, full).
    LabelRanges r;
    r.width = kW, r.height = kH;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const int lo = x < 32 ? (x + y) % 7 : x < 64 ? 8 : 0, hi = x < 32 ? lo + 2 : 8;
        r.lo.push_back(static_cast<std::int16_t>(lo)), r.hi.push_back(static_cast<std::int16_t>(std::min(hi, 8)));
      }
    const CostVolume ranged = PlaneSweep(reference, views, labels, o, &r);
    long long inside = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        for (int j = 0; j <= 8; ++j) {
          const std::size_t p = static_cast<std::size_t>(y) * kW + x;
          if (j >= r.lo[p] && j <= r.hi[p]) {
            ASSERT_EQ(ranged.at(x, y, j), full.at(x, y, j)) << x << " " << y << " " << j;
            ++inside;
          } else {
            ASSERT_EQ(ranged.at(x, y, j), kMaxCost) << x << " " << y << " " << j;
          }
        }
    EXPECT_NEAR(static_cast<double>(inside) / (kW * kH * 9), r.EvaluatedShare(9), 1e-12);
    // The ranged volume stores only the ranges and reads the same rows.
    const BandedCostVolume stored = PlaneSweepBanded(reference, views, labels, o, r);
    EXPECT_LT(stored.bytes(), ranged.bytes());
    auto rows = stored.Rows(0, kH, false);
    for (int y = kH - 1; y >= 0; --y) {
      const std::uint16_t* row = rows->Next();
      for (int x = 0; x < kW; ++x)
        for (int j = 0; j < ranged.stride(); ++j) {
          ASSERT_EQ(row[x * ranged.stride() + j], ranged.pixel(x, y)[j]) << x << " " << y << " " << j;
          if (j <= 8) {
            ASSERT_EQ(stored.at(x, y, j), ranged.at(x, y, j));
          }
        }
  }
  r.lo.pop_back();
  EXPECT_THROW(PlaneSweep(reference, views, labels, o, &r), InvalidArgument);
  }
}

TEST(PlaneSweep, OptimisersGiveTheSameMapsOnABandedVolume) {
  const ReferenceView ref(Camera(Vec3d::Zero()));
  const cv::Mat reference = ShiftedImage(0, 0);
  const std::vector<SweepView> views = {View(ref, 3, 0), View(ref, -3, 0), View(ref, 0, 3)};
  const InverseDepthLabels labels = Labels(16);
  PlaneSweepOptions o;
  LabelRanges r;
  r.width = kW, r.height = kH;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const int lo = (x / 7 + y / 5) % 9;
      r.lo.push_back(static_cast<std::int16_t>(lo)), r.hi.push_back(static_cast<std::int16_t>(std::min(16, lo + 6)));
    }
  const CostVolume full = PlaneSweep(reference, views, labels, o, &r);
  const BandedCostVolume banded = PlaneSweepBanded(reference, views, labels, o, r);
  auto same = [](const LabelMap& a, const LabelMap& b) {
    ASSERT_EQ(a.label, b.label);
    ASSERT_EQ(a.fractional, b.fractional);
    ASSERT_EQ(a.confidence, b.confidence);
  };
  same(WinnerTakesAll(full, true), WinnerTakesAll(banded, true));
  same(OptimiseDp(full, 20, 60, true), OptimiseDp(banded, 20, 60, true));
  same(OptimiseSgm(FullVolumeCosts(full), 8, 20, 60, true, true), OptimiseSgm(banded, 8, 20, 60, true, true));
  const LabelMap wta = WinnerTakesAll(full, false);
  EXPECT_EQ(AutoVolumePenalties(full, wta, 1, 0.9, 2).p1, AutoVolumePenalties(banded, wta, 1, 0.9, 2).p1);
}

INSTANTIATE_TEST_SUITE_P(Costs, PlaneSweepTest, ::testing::Values(SweepCost::kSad, SweepCost::kZncc, SweepCost::kCensus));

TEST(PlaneSweep, HomographyMatchesTransfer) {
  const ReferenceView ref(Camera(Vec3d::Zero()));
  Mat34d Pk = Camera(Vec3d(1.5, -0.5, 0.3));
  Pk.leftCols<3>() = Pk.leftCols<3>() * Eigen::AngleAxisd(0.1, Vec3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  const ViewTransfer t = ViewTransfer::Between(ref, Pk);
  for (double d : {3.0, 10.0, 40.0}) {
    const Mat3d G = SweepHomography(t, d);
    for (const Vec2d& x : {Vec2d(0, 0), Vec2d(17.5, 33), Vec2d(79, 59)}) {
      Vec2d expected;
      ASSERT_TRUE(t.Transfer(x, d, &expected));
      const Vec3d h = G * x.homogeneous();
      EXPECT_NEAR((h.head<2>() / h.z() - expected).norm(), 0, 1e-9);
    }
  }
}

TEST(PlaneSweep, OutsideTheNeighbourIsInfinite) {
  const ReferenceView ref(Camera(Vec3d::Zero()));
  const cv::Mat reference = ShiftedImage(0, 0);
  // Both views shift by +3 px: the last columns leave both images, so no
  // view (K0 = 1 needs two) supports any label there.
  const std::vector<SweepView> views = {View(ref, 3, 0), View(ref, 3, 0)};
  PlaneSweepOptions o;
  const CostVolume volume = PlaneSweep(reference, views, Labels(8), o);
  for (int j = 0; j <= 8; ++j) EXPECT_EQ(volume.at(kW - 2, 30, j), kMaxCost);
  EXPECT_LT(volume.at(40, 30, 6), kMaxCost);
  // Border pixels without a full window.
  EXPECT_EQ(volume.at(0, 30, 6), kMaxCost);
}

TEST(PlaneSweep, BadInput) {
  const ReferenceView ref(Camera(Vec3d::Zero()));
  const cv::Mat reference = ShiftedImage(0, 0);
  PlaneSweepOptions o;
  EXPECT_THROW(PlaneSweep(reference, {}, Labels(8), o), InvalidArgument);
  cv::Mat colour(kH, kW, CV_8UC3);
  EXPECT_THROW(PlaneSweep(colour, {View(ref, 3, 0)}, Labels(8), o), InvalidArgument);
  o.window = 4;
  EXPECT_THROW(PlaneSweep(reference, {View(ref, 3, 0)}, Labels(8), o), InvalidArgument);
  EXPECT_THROW(ParseSweepCost("mi"), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
