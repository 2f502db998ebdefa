// ComputeDepthMap end to end on a rendered slanted plane with exact depth:
// the simultaneous volume and the median fusion of pairwise maps
// (Sec. 4.5.2), with a neighbour whose image shows something else.
#include "v2m/dense/multiview.h"

#include "v2m/core/error.h"
#include "v2m/dense/depth_range_sweep.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>

namespace v2m::dense {
namespace {

constexpr int kW = 128, kH = 96;
constexpr double kF = 100;

// The plane Z = 10 + 0.15 X of the world; cameras at `c`, looking along +Z.
double RayDepth(const Vec3d& c, double u, double v) {
  const double dx = (u - kW / 2.0) / kF;
  return (10 + 0.15 * c.x() - c.z()) / (1 - 0.15 * dx);  // t of X = c + t·(dx, dy, 1)
}

// Smooth random texture on the plane (bilinear between random grey levels
// on a 0.25-unit grid, ≈ 2.5 px in the images).
double Texture(double X, double Y, std::uint32_t seed) {
  auto h = [seed](int i, int j) {
    std::uint32_t v = static_cast<std::uint32_t>(i) * 73856093u ^ static_cast<std::uint32_t>(j) * 19349663u ^ seed;
    v ^= v >> 13, v *= 0x5bd1e995u, v ^= v >> 15;
    return static_cast<double>(v & 0xFF);
  };
  const double gx = X / 0.25, gy = Y / 0.25;
  const int i = static_cast<int>(std::floor(gx)), j = static_cast<int>(std::floor(gy));
  const double fx = gx - i, fy = gy - j;
  return (1 - fy) * ((1 - fx) * h(i, j) + fx * h(i + 1, j)) + fy * ((1 - fx) * h(i, j + 1) + fx * h(i + 1, j + 1));
}

Mat34d Camera(const Vec3d& c) {
  Mat3d K;
  K << kF, 0, kW / 2.0, 0, kF, kH / 2.0, 0, 0, 1;
  Mat34d Rt;
  Rt << Mat3d::Identity(), -c;
  return K * Rt;
}

cv::Mat Render(const Vec3d& c, std::uint32_t seed) {
  cv::Mat m(kH, kW, CV_8UC3);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const double t = RayDepth(c, u, v);
      const double X = c.x() + t * (u - kW / 2.0) / kF, Y = c.y() + t * (v - kH / 2.0) / kF;
      const auto g = static_cast<std::uint8_t>(std::lround(Texture(X, Y, seed)));
      m.at<cv::Vec3b>(v, u) = cv::Vec3b(g, g, g);
    }
  return m;
}

// Frame 0 is the reference; `centres` the neighbours, `garbage[k]` renders
// neighbour k with another texture (a view that matches nothing).
MultiViewInput Scene(const std::vector<Vec3d>& centres, const std::vector<bool>& garbage) {
  MultiViewInput in;
  auto add = [&](const Vec3d& c, std::uint32_t seed) {
    FrameView f;
    f.name = "frame" + std::to_string(in.frames.size());
    f.P = Camera(c), f.width = kW, f.height = kH;
    in.frames.push_back(f);
    in.images.push_back(Render(c, seed));
  };
  add(Vec3d::Zero(), 1);
  for (std::size_t k = 0; k < centres.size(); ++k) add(centres[k], garbage[k] ? 99 : 1);
  // Sparse points on the plane (for the depth range).
  for (int v = 8; v < kH; v += 20)
    for (int u = 8; u < kW; u += 20) {
      const double t = RayDepth(Vec3d::Zero(), u, v);
      in.point_ids.push_back(in.points.size());
      in.points.emplace_back(t * (u - kW / 2.0) / kF, t * (v - kH / 2.0) / kF, t);
    }
  return in;
}

MultiViewOptions Options(MultiViewMode mode) {
  MultiViewOptions o;
  o.mode = mode;
  o.prior = false;  // the data alone must decide (the prior would snap the plane)
  o.labels = 48;
  o.subsequence.min_shared_points = 0;
  return o;
}

struct Score {
  double within = 0, density = 0;  // over the interior pixels
};

Score Evaluate(const DepthMap& d, double tolerance = 0.01) {
  long long n = 0, good = 0, valid = 0;
  for (int y = 20; y < kH - 20; ++y)
    for (int x = 20; x < kW - 20; ++x, ++n) {
      const double e = d.at(x, y), t = RayDepth(Vec3d::Zero(), x, y);
      valid += e > 0;
      good += e > 0 && std::abs(e - t) <= tolerance * t;
    }
  return {static_cast<double>(good) / n, static_cast<double>(valid) / n};
}

const std::vector<Vec3d> kGood = {{-1.5, 0, 0}, {1.5, 0, 0}, {0, -1.2, 0}, {0, 1.2, 0}};

TEST(MultiView, MedianOfPairwiseMapsRejectsAViewOfSomethingElse) {
  // Six neighbours, the first and the last in frame order of another
  // texture: neither "the first pair", "the last pair" nor the mean of all
  // pairs would pass.
  std::vector<Vec3d> centres = {{1.0, 1.0, 0}};
  centres.insert(centres.end(), kGood.begin(), kGood.end());
  centres.push_back({-1.0, -1.0, 0});
  const MultiViewInput in = Scene(centres, {true, false, false, false, false, true});
  // The odd view alone matches nothing: its pairwise map is mostly wrong.
  const MultiViewInput alone = Scene({{1.0, 1.0, 0}}, {true});
  EXPECT_LT(Evaluate(ComputeDepthMap(alone, 0, Options(MultiViewMode::kVolume)).depth).within, 0.3);

  const MultiViewResult r = ComputeDepthMap(in, 0, Options(MultiViewMode::kPairwiseMedian));
  EXPECT_EQ(r.pairwise_maps, 6);
  const Score s = Evaluate(r.depth);
  EXPECT_GT(s.within, 0.95);  // measured 100 %
  // The volume mode on the same input, as the peer.
  EXPECT_GT(Evaluate(ComputeDepthMap(in, 0, Options(MultiViewMode::kVolume)).depth).within, 0.95);
}

TEST(MultiView, MedianLeavesPixelsUndefinedWhereThePairsDisagree) {
  // Two neighbours, min 2 agreeing pairs: two views of the plane agree
  // almost everywhere; a view of something else agrees only by chance (a
  // pairwise depth within ε = 2 % of the good one, over a depth range of
  // ± 50 %).
  MultiViewOptions o = Options(MultiViewMode::kPairwiseMedian);
  o.depth_range = std::make_pair(6.5, 15.0);
  o.labels = 96;
  o.fusion.epsilon = 0.02;
  o.fusion.most_confident_up_to = 0;  // the median's own control (K = 2 would otherwise take the most confident pair)
  const Score agree = Evaluate(ComputeDepthMap(Scene({kGood[0], kGood[1]}, {false, false}), 0, o).depth);
  const Score disagree = Evaluate(ComputeDepthMap(Scene({kGood[0], kGood[1]}, {false, true}), 0, o).depth);
  EXPECT_GT(agree.density, 0.9);
  EXPECT_GT(agree.within, 0.9);
  EXPECT_LT(disagree.density, 0.2);  // measured 11 % (100 % with two good views)
  // With the most-confident rule for K ≤ 2 every pixel gets one of the two depths.
  o.fusion.most_confident_up_to = 2;
  EXPECT_GT(Evaluate(ComputeDepthMap(Scene({kGood[0], kGood[1]}, {false, true}), 0, o).depth).density, 0.9);
}

// Share of the strip 2 ≤ x ≤ 10 (rows 20 … H − 20) with a depth / within 1 %.
Score EvaluateLeftStrip(const DepthMap& d) {
  long long n = 0, good = 0, valid = 0;
  for (int y = 20; y < kH - 20; ++y)
    for (int x = 2; x <= 10; ++x, ++n) {
      const double e = d.at(x, y), t = RayDepth(Vec3d::Zero(), x, y);
      valid += e > 0;
      good += e > 0 && std::abs(e - t) <= 0.01 * t;
    }
  return {static_cast<double>(good) / n, static_cast<double>(valid) / n};
}

TEST(MultiView, WithManyNeighboursAStripSeenByOneOfThemGetsItsDepth) {
  // Three neighbours 1.5 to the right (they see the reference's left 13–16
  // pixels nowhere) and one to the left: the left strip is seen by that one
  // alone. K0 = 0 from 4 neighbours on (single_view_neighbours) gives it its
  // depth; K0 = 1 (never lowered) leaves it empty (∞ at every label).
  const MultiViewInput in = Scene({{-1.5, 0, 0}, {1.5, 0, 0}, {1.5, 0.3, 0}, {1.5, -0.3, 0}}, {false, false, false, false});
  MultiViewOptions o = Options(MultiViewMode::kVolume);
  const MultiViewResult r = ComputeDepthMap(in, 0, o);
  ASSERT_EQ(r.subsequence.neighbours.size(), 4u);
  const Score single = EvaluateLeftStrip(r.depth);
  EXPECT_GT(single.within, 0.9);
  EXPECT_GT(Evaluate(r.depth).within, 0.95);
  o.single_view_neighbours = 0;
  const Score k0_one = EvaluateLeftStrip(ComputeDepthMap(in, 0, o).depth);
  EXPECT_LT(k0_one.density, 0.1);
}

TEST(MultiView, TheWindowBorderTakesTheNearestDepth) {
  const MultiViewInput in = Scene(kGood, {false, false, false, false});
  MultiViewOptions o = Options(MultiViewMode::kVolume);
  o.fill_border = false;
  const DepthMap open = ComputeDepthMap(in, 0, o).depth;
  o.fill_border = true;
  const DepthMap filled = ComputeDepthMap(in, 0, o).depth;
  // The middle of the top row: no full 3 × 3 window, seen by the neighbours.
  for (int x = 40; x < kW - 40; ++x) {
    EXPECT_EQ(open.at(x, 0), 0.f) << x;
    EXPECT_EQ(filled.at(x, 0), filled.at(x, 1)) << x;
    EXPECT_NEAR(filled.at(x, 0), RayDepth(Vec3d::Zero(), x, 0), 0.01 * RayDepth(Vec3d::Zero(), x, 0)) << x;
    EXPECT_EQ(filled.at(x, 5), open.at(x, 5)) << x;  // the interior is unchanged
  }
}

// CostStorage: the recomputed costs equal the stored ones row for row and
// the penalties come from the same band sample, so the depth map must be
// bit-identical — with the prior, a label window and in the median mode.
TEST(MultiView, RecomputedCostsGiveTheStoredDepthMap) {
  const MultiViewInput in = Scene(kGood, {false, false, false, false});
  for (const int variant : {0, 1, 2, 3}) {  // 3: median mode with the C_0 confidence
    MultiViewOptions o = Options(variant >= 2 ? MultiViewMode::kPairwiseMedian : MultiViewMode::kVolume);
    o.prior = variant < 2;
    o.fusion.peak_confidence = variant == 3;
    o.label_window = variant == 1 ? 4 : 0;
    o.cost_storage = CostStorage::kStored;
    const MultiViewResult stored = ComputeDepthMap(in, 0, o);
    o.cost_storage = CostStorage::kRecomputed;
    const MultiViewResult recomputed = ComputeDepthMap(in, 0, o);
    o.cost_storage = CostStorage::kAuto;
    o.recompute_above_mib = 0;  // any volume is "too large"
    const MultiViewResult automatic = ComputeDepthMap(in, 0, o);
    EXPECT_FALSE(stored.recomputed_costs);
    EXPECT_TRUE(recomputed.recomputed_costs);
    EXPECT_TRUE(automatic.recomputed_costs);
    EXPECT_GT(Evaluate(stored.depth).within, 0.9) << variant;
    EXPECT_EQ(stored.p1, recomputed.p1) << variant;
    EXPECT_EQ(stored.p2, recomputed.p2) << variant;
    EXPECT_EQ(stored.depth.depth(), recomputed.depth.depth()) << variant;
    EXPECT_EQ(stored.depth.confidence(), recomputed.depth.confidence()) << variant;
    EXPECT_EQ(automatic.depth.depth(), recomputed.depth.depth()) << variant;
  }
  // The peak formula: one volume less.
  MultiViewOptions o;
  o.cost_storage = CostStorage::kStored;
  const std::size_t stored = MultiViewPeakBytes(640, 480, 127, 6, o);
  o.cost_storage = CostStorage::kRecomputed;
  const std::size_t recomputed = MultiViewPeakBytes(640, 480, 127, 6, o);
  EXPECT_NEAR(static_cast<double>(stored - recomputed), 640.0 * 480 * 128 * 2 * (1 - 2.0 * 16 / 480), 1e3);
  EXPECT_EQ(ParseCostStorage("recomputed"), CostStorage::kRecomputed);
  EXPECT_THROW(ParseCostStorage("disk"), InvalidArgument);
}

// The neighbours 20 % darker than the reference (an exposure change): the
// truncated SAD (ε_max = 10) sees a mismatch everywhere; with the gain
// measured on the sparse points the depth is that of equal exposures.
TEST(MultiView, ExposureGainUndoesADarkerNeighbour) {
  MultiViewInput in = Scene(kGood, {false, false, false, false});
  for (std::size_t k = 1; k < in.images.size(); ++k) in.images[k].convertTo(in.images[k], CV_8U, 0.8);
  MultiViewOptions o = Options(MultiViewMode::kVolume);
  ASSERT_EQ(o.sweep.cost, SweepCost::kSad);
  o.exposure_gain = false;
  const Score without = Evaluate(ComputeDepthMap(in, 0, o).depth);
  o.exposure_gain = true;
  const MultiViewResult r = ComputeDepthMap(in, 0, o);
  ASSERT_EQ(r.gains.size(), 4u);
  for (double g : r.gains) EXPECT_NEAR(g, 1.25, 0.02);
  const Score with = Evaluate(r.depth);
  EXPECT_GT(with.within, 0.95);
  EXPECT_LT(without.within, with.within - 0.2);
}

// Without sparse points the range comes from a coarse sweep of the wide
// range: it holds the plane's depths (9.4 … 10.7 over the image) with the
// margins and is far narrower than [5, 20].
TEST(MultiView, CoarseSweepNarrowsTheDepthRangeToTheScene) {
  const MultiViewInput in = Scene(kGood, {false, false, false, false});
  std::vector<cv::Mat> greys;
  std::vector<Mat34d> Pk;
  for (std::size_t k = 1; k < in.frames.size(); ++k) {
    cv::Mat g;
    cv::cvtColor(in.images[k], g, cv::COLOR_BGR2GRAY);
    greys.push_back(g);
    Pk.push_back(in.frames[k].P);
  }
  cv::Mat ref;
  cv::cvtColor(in.images[0], ref, cv::COLOR_BGR2GRAY);
  DepthRange wide;
  wide.d_min = 5, wide.d_max = 20, wide.median = 10;
  SweepRangeOptions so;
  so.scale = 2;
  const DepthRange r = DepthRangeFromSweep(ref, in.frames[0].P, greys, Pk, wide, DefaultMultiViewSweep(), so);
  double lo = 1e9, hi = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) lo = std::min(lo, RayDepth(Vec3d::Zero(), x, y)), hi = std::max(hi, RayDepth(Vec3d::Zero(), x, y));
  EXPECT_LE(r.d_min, lo);
  EXPECT_GE(r.d_max, hi);
  EXPECT_GE(r.d_min, 0.8 * lo);
  EXPECT_LE(r.d_max, 1.2 * hi);
  // Neighbours that show something else: whatever the sweep finds, the
  // range stays inside the wide one.
  const MultiViewInput other = Scene(kGood, {true, true, true, true});
  for (std::size_t k = 1; k < other.frames.size(); ++k) cv::cvtColor(other.images[k], greys[k - 1], cv::COLOR_BGR2GRAY);
  const DepthRange g = DepthRangeFromSweep(ref, in.frames[0].P, greys, Pk, wide, DefaultMultiViewSweep(), so);
  EXPECT_GE(g.d_min, wide.d_min);
  EXPECT_LE(g.d_max, wide.d_max);
}

// A volume of at most few_views neighbours is matched with few_views_window;
// more neighbours keep sweep.window. Both windows give the plane's depth.
TEST(MultiView, FewNeighboursUseTheWiderWindow) {
  MultiViewOptions o = Options(MultiViewMode::kVolume);
  ASSERT_EQ(o.sweep.window, 3);
  ASSERT_EQ(o.few_views_window, 7);
  const MultiViewResult two = ComputeDepthMap(Scene({kGood[0], kGood[1]}, {false, false}), 0, o);
  const MultiViewResult four = ComputeDepthMap(Scene(kGood, {false, false, false, false}), 0, o);
  EXPECT_EQ(two.window, 7);
  EXPECT_EQ(four.window, 3);
  EXPECT_GT(Evaluate(two.depth).within, 0.95);
  EXPECT_GT(Evaluate(four.depth).within, 0.95);
  o.few_views_window = 0;
  EXPECT_EQ(ComputeDepthMap(Scene({kGood[0], kGood[1]}, {false, false}), 0, o).window, 3);
  o.few_views_window = 4;
  EXPECT_THROW(ComputeDepthMap(Scene({kGood[0], kGood[1]}, {false, false}), 0, o), InvalidArgument);
}

TEST(MultiView, ParseMode) {
  EXPECT_EQ(ParseMultiViewMode("volume"), MultiViewMode::kVolume);
  EXPECT_EQ(ParseMultiViewMode("median"), MultiViewMode::kPairwiseMedian);
  EXPECT_THROW(ParseMultiViewMode("mean"), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
