#include "v2m/dense/sweep_cost_source.h"

#include "v2m/core/error.h"
#include "v2m/dense/volume_optimiser.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>

namespace v2m::dense {
namespace {

// 70 rows: four full bands of 16 and a short last one, so band edges, the
// short band and the window's margin rows are all exercised.
constexpr int kW = 64, kH = 70;

Mat34d Camera(const Vec3d& c) {
  Mat3d K;
  K << 60, 0, kW / 2.0, 0, 60, kH / 2.0, 0, 0, 1;
  Mat34d Rt;
  Rt << Mat3d::Identity(), -c;
  return K * Rt;
}

cv::Mat Noise(std::uint32_t seed) {
  cv::Mat m(kH, kW, CV_8UC1);
  std::mt19937 rng(seed);
  for (int i = 0; i < kH * kW; ++i) m.data[i] = static_cast<std::uint8_t>(rng() & 0xFF);
  return m;
}

struct Fixture {
  ReferenceView ref{Camera(Vec3d::Zero())};
  cv::Mat reference = Noise(1);
  std::vector<SweepView> views;
  InverseDepthLabels labels{5, 20, 23};  // 24 labels: two 16-lane blocks, padding lanes
  Triangulation tri;
  PriorOptions prior;
  PlaneSweepOptions sweep;

  Fixture() {
    views.push_back({Noise(2), ViewTransfer::Between(ref, Camera(Vec3d(0.5, 0, 0)))});
    views.push_back({Noise(3), ViewTransfer::Between(ref, Camera(Vec3d(0, -0.4, 0.1)))});
    views.push_back({Noise(4), ViewTransfer::Between(ref, Camera(Vec3d(-0.3, 0.3, 0)))});
    // Points at several depths spread over the frame (a hull with slopes).
    std::vector<Vec2d> p;
    std::vector<double> d;
    std::mt19937 rng(7);
    for (int i = 0; i < 25; ++i) {
      p.emplace_back(2 + (rng() % (kW - 4)), 2 + (rng() % (kH - 4)));
      d.push_back(6 + (rng() % 1300) / 100.0);
    }
    tri = TriangulateInImage(p, d, kW, kH, false);
    sweep.offset = static_cast<int>(prior.amplitude);
  }
};

// The stored reference: PlaneSweep, then E_T on the whole volume.
CostVolume StoredCosts(const Fixture& f, const LabelRanges* ranges) {
  CostVolume v = PlaneSweep(f.reference, f.views, f.labels, f.sweep, ranges);
  AddPriorTerm(f.tri, f.prior, f.labels, v);
  return v;
}

void ExpectRowsEqual(const CostVolume& v, const CostSource& s, int y0, int y1, bool top_down) {
  auto reader = s.Rows(y0, y1, top_down);
  const std::size_t n = static_cast<std::size_t>(kW) * v.stride();
  for (int i = 0; i < y1 - y0; ++i) {
    const int y = top_down ? y0 + i : y1 - 1 - i;
    ASSERT_EQ(std::memcmp(reader->Next(), v.row(y), n * sizeof(std::uint16_t)), 0) << "row " << y;
  }
}

class SweepCostSourceTest : public ::testing::TestWithParam<SweepCost> {};

TEST_P(SweepCostSourceTest, RowsEqualTheStoredVolumeInEitherDirection) {
  Fixture f;
  f.sweep.cost = GetParam();
  ASSERT_FALSE(f.tri.triangles.empty());
  const CostVolume stored = StoredCosts(f, nullptr);
  const PlaneSweepBands bands(f.reference, f.views, f.labels, f.sweep);
  const SweepCostSource source(bands, f.labels, &f.tri, f.prior);
  ASSERT_EQ(source.stride(), stored.stride());
  ExpectRowsEqual(stored, source, 0, kH, true);
  ExpectRowsEqual(stored, source, 0, kH, false);
  // Readers opened in the middle of a band (as the optimisers' row ranges are).
  ExpectRowsEqual(stored, source, 5, 37, true);
  ExpectRowsEqual(stored, source, 21, kH, false);
}

TEST_P(SweepCostSourceTest, RowsEqualTheStoredVolumeWithLabelRanges) {
  Fixture f;
  f.sweep.cost = GetParam();
  const LabelRanges ranges = PriorLabelRanges(f.tri, f.labels, 3);
  const CostVolume stored = StoredCosts(f, &ranges);
  const PlaneSweepBands bands(f.reference, f.views, f.labels, f.sweep, &ranges);
  const SweepCostSource source(bands, f.labels, &f.tri, f.prior);
  ExpectRowsEqual(stored, source, 0, kH, true);
  ExpectRowsEqual(stored, source, 0, kH, false);
}

INSTANTIATE_TEST_SUITE_P(Costs, SweepCostSourceTest,
                         ::testing::Values(SweepCost::kSad, SweepCost::kZncc, SweepCost::kCensus),
                         [](const auto& info) { return std::string(SweepCostName(info.param)); });

TEST(SweepCostSource, SgmOnRecomputedCostsEqualsSgmOnTheStoredVolume) {
  Fixture f;
  const CostVolume stored = StoredCosts(f, nullptr);
  const PlaneSweepBands bands(f.reference, f.views, f.labels, f.sweep);
  const SweepCostSource source(bands, f.labels, &f.tri, f.prior);
  for (int paths : {8, 16}) {
    const LabelMap a = OptimiseSgm(FullVolumeCosts(stored), paths, 30, 90, true, true);
    const LabelMap b = OptimiseSgm(source, paths, 30, 90, true, true);
    EXPECT_EQ(a.label, b.label) << paths;
    EXPECT_EQ(a.fractional, b.fractional) << paths;
    EXPECT_EQ(a.confidence, b.confidence) << paths;
  }
}

TEST(SweepCostSource, BandSamplesOfBothStoragesAreTheSameRows) {
  Fixture f;
  const CostVolume stored = StoredCosts(f, nullptr);
  const PlaneSweepBands bands(f.reference, f.views, f.labels, f.sweep);
  const SweepCostSource source(bands, f.labels, &f.tri, f.prior);
  for (int every : {1, 2, 4}) {
    const FullVolumeCosts full(stored);
    const SampledBands sampled(full, every);
    const CostVolume stack = SampleBands(source, every);
    // Bands 0, every, …: rows 0–15, 16·every …; the short last band only
    // when its index is a multiple of `every`.
    int rows = 0;
    for (int b = 0; b * kRowBand < kH; b += every) rows += std::min(kRowBand, kH - b * kRowBand);
    ASSERT_EQ(sampled.height(), rows) << every;
    ASSERT_EQ(stack.height(), rows) << every;
    ExpectRowsEqual(stack, sampled, 0, rows, true);
    ExpectRowsEqual(stack, sampled, 3, rows - 2, false);
    EXPECT_EQ(sampled.at(7, kRowBand, 5), stored.at(7, kRowBand * every, 5)) << every;
    // The penalties estimated on either sample agree.
    const VolumePenalties p = AutoVolumePenalties(sampled, WinnerTakesAll(sampled, false), 1, 0.9, 2);
    const VolumePenalties q = AutoVolumePenalties(FullVolumeCosts(stack), WinnerTakesAll(stack, false), 1, 0.9, 2);
    EXPECT_EQ(p.p1, q.p1);
    EXPECT_EQ(p.samples, q.samples);
  }
}

TEST(SweepCostSource, RejectsMismatchedInputs) {
  Fixture f;
  const PlaneSweepBands bands(f.reference, f.views, f.labels, f.sweep);
  const InverseDepthLabels other(5, 20, 30);
  EXPECT_THROW(SweepCostSource(bands, other, nullptr, f.prior), InvalidArgument);
  const SweepCostSource source(bands, f.labels, nullptr, f.prior);
  EXPECT_THROW(source.Rows(0, kH + 1, true), InvalidArgument);
  EXPECT_THROW(SampleBands(source, 0), InvalidArgument);
  CostVolume small(kW, 4, f.labels.count());
  EXPECT_THROW(bands.Compute(0, small), InvalidArgument);
  EXPECT_THROW(bands.Compute(bands.bands(), small), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
