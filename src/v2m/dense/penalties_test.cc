// The automatic penalties on volumes whose C1, C2 are known in closed form:
// c(x, j) = k·|j − j0| gives C1 = 2k and C2 = ⌊k·Σ_{j≠j0} |j − j0| / (D − 1)⌋.
#include "v2m/dense/penalties.h"

#include "v2m/core/error.h"
#include "v2m/dense/kernels.h"
#include "v2m/dense/simd.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace v2m::dense {
namespace {

// Rows of W pixels, D = 5 labels, minimum at j0 = 2; pixel x uses slope k_even
// or k_odd by its parity. Rows listed in `edge_rows` put the minimum at j = 0
// instead (such pixels must not be sampled).
CostVolume V(int W, int H, int k_even, int k_odd, int edge_row = -1) {
  const int D = 5;
  CostVolume v(W, H, D);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int k = x % 2 ? k_odd : k_even, j0 = y == edge_row ? 0 : 2;
      for (int j = 0; j < v.stride(); ++j)
        v.pixel(x, y)[j] = static_cast<std::uint16_t>(j < D ? k * std::abs(j - j0) : kMaxCost);
    }
  return v;
}

class CostStatsKernel : public ::testing::TestWithParam<SimdLevel> {};

// First smallest label and sum over the labels, against a plain loop, on
// random rows with many ties and padding lanes of kMaxCost.
TEST_P(CostStatsKernel, FirstMinimumAndSum) {
  if (GetParam() == SimdLevel::kAvx2 && DetectedSimdLevel() != SimdLevel::kAvx2) GTEST_SKIP() << "no AVX2";
  ScopedSimdLevel level(GetParam());
  std::mt19937 rng(11);
  for (int D : {3, 16, 21, 64, 224, 300}) {
    const int W = 9, S = PaddedLabels(D);
    std::vector<std::uint16_t> row(static_cast<std::size_t>(W) * S);
    for (int x = 0; x < W; ++x)
      for (int j = 0; j < S; ++j) row[x * S + j] = j < D ? static_cast<std::uint16_t>(rng() % 40 * 50) : kMaxCost;
    std::vector<std::int16_t> best(W, -1);
    std::vector<std::uint32_t> total(W, 0);
    internal::ActiveKernels().cost_stats_row(row.data(), 2, W, D, S, best.data(), total.data());
    for (int x = 2; x < W; ++x) {
      const std::uint16_t* c = row.data() + x * S;
      int j = 0;
      std::uint32_t t = 0;
      for (int i = 0; i < D; ++i) {
        t += c[i];
        if (c[i] < c[j]) j = i;
      }
      EXPECT_EQ(best[x], j) << "D " << D << " x " << x;
      EXPECT_EQ(total[x], t) << "D " << D << " x " << x;
    }
    EXPECT_EQ(best[0], -1);  // pixels before x0 untouched
  }
}

INSTANTIATE_TEST_SUITE_P(Simd, CostStatsKernel, ::testing::Values(SimdLevel::kScalar, SimdLevel::kAvx2),
                         [](const auto& info) { return std::string(SimdLevelName(info.param)); });

TEST(AutoPenalties, ClosedFormStatistics) {
  const CostVolume v = V(24, 8, 10, 10);
  AutoPenaltyOptions o;  // C1, q = 0.9
  o.factor = 2.5, o.ratio = 2;  // the thesis rule
  const Penalties p = AutoPenalties(VolumeCostSource(v), o);
  EXPECT_EQ(p.samples, 8 * (24 - 4));  // pixels x ≥ D − 1 of every row
  EXPECT_EQ(p.c1_quantile, 20);         // 2k
  EXPECT_EQ(p.c2_quantile, 15);         // 10·(2 + 1 + 1 + 2) / 4
  EXPECT_DOUBLE_EQ(p.lambda1, 50);
  EXPECT_DOUBLE_EQ(p.lambda2, 100);
  EXPECT_EQ(p.p1, 50);
  EXPECT_EQ(p.p2, 100);
  o.statistic = AutoPenaltyOptions::Statistic::kC2, o.factor = 1.5, o.ratio = 3;
  const Penalties q = AutoPenalties(VolumeCostSource(v), o);
  EXPECT_DOUBLE_EQ(q.lambda1, 22.5);
  EXPECT_DOUBLE_EQ(q.lambda2, 67.5);
  EXPECT_EQ(q.p1, 23);  // rounded half away from zero
  EXPECT_EQ(q.p2, 68);
}

TEST(AutoPenalties, QuantileSplitsTwoPopulations) {
  const CostVolume v = V(24, 8, 10, 30);  // C1 = 20 on half the pixels, 60 on the other half
  AutoPenaltyOptions o;
  o.quantile = 0.9;
  EXPECT_EQ(AutoPenalties(VolumeCostSource(v), o).c1_quantile, 60);
  o.quantile = 0.4;
  EXPECT_EQ(AutoPenalties(VolumeCostSource(v), o).c1_quantile, 20);
}

TEST(AutoPenalties, WinnersAtTheEdgeOfTheRangeAreNotSampled) {
  const CostVolume v = V(24, 8, 10, 10, /*edge_row=*/3);
  EXPECT_EQ(AutoPenalties(VolumeCostSource(v)).samples, 7 * 20);
}

TEST(AutoPenalties, SamplesOnlyTheConfiguredRows) {
  const CostVolume v = V(24, 64, 10, 10);
  AutoPenaltyOptions o;
  o.sample_rows = 4, o.sample_period = 32;  // rows 0–3 and 32–35
  EXPECT_EQ(AutoPenalties(VolumeCostSource(v), o).samples, 8 * 20);
}

TEST(AutoPenalties, RejectsWhatCannotBeSampled) {
  EXPECT_THROW(AutoPenalties(VolumeCostSource(V(4, 4, 1, 1))), InvalidArgument);  // 4 pixels wide, D = 5: no x ≥ D − 1
  AutoPenaltyOptions o;
  o.quantile = 1;
  EXPECT_THROW(AutoPenalties(VolumeCostSource(V(24, 4, 1, 1)), o), InvalidArgument);
  o = {};
  o.ratio = 0.5;
  EXPECT_THROW(AutoPenalties(VolumeCostSource(V(24, 4, 1, 1)), o), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
