#include "v2m/eval/depth_aggregate.h"

#include <gtest/gtest.h>

#include <random>

namespace v2m::eval {
namespace {

DepthMap Constant(int w, int h, float d) {
  DepthMap m(w, h);
  std::fill(m.depth().begin(), m.depth().end(), d);
  return m;
}

double WithinOnePercent(const nlohmann::json& stats) {
  for (const auto& w : stats["within"])
    if (std::abs(w["tolerance"].get<double>() - 0.01) < 1e-12) return w["of_truth"].get<double>();
  return -1;
}

// Two frames, one exact and one 3 % off in its top half: the pooled figures
// are those of all their pixels, N_B sums the frames' counts, and the weak
// mask of the second frame stays on the second frame's pixels.
TEST(DepthAggregate, PoolsTheFramesPixelsAndSumsTheirLabelCounts) {
  const int w = 20, h = 10;
  const DepthMap truth = Constant(w, h, 10.f);
  DepthMap off = truth;
  for (int y = 0; y < h / 2; ++y)
    for (int x = 0; x < w; ++x) off.at(x, y) = 10.3f;
  DepthEvalOptions o;
  o.labels = InverseDepthLabels(5, 20, 64);
  std::vector<DepthRegion> weak = {{"weak texture", std::vector<std::uint8_t>(w * h, 0)}};
  for (int x = 0; x < w; ++x) weak[0].mask[static_cast<std::size_t>(h - 1) * w + x] = 1;  // bottom row: exact
  DepthAggregate aggregate;
  EXPECT_TRUE(aggregate.empty());
  const DepthEvaluation exact = EvaluateDepth(truth, truth, o, {}), half = EvaluateDepth(off, truth, o, weak);
  aggregate.Add(truth, truth, exact, {});
  aggregate.Add(off, truth, half, weak);
  DepthEvaluation total;
  const nlohmann::json s = aggregate.Summary(64, &total);
  EXPECT_FALSE(aggregate.empty());
  EXPECT_DOUBLE_EQ(WithinOnePercent(s["all"]), 0.75);  // 300 of 400 ground-truth pixels
  EXPECT_EQ(total.all.truth_pixels, 2 * w * h);  // the separator rows hold no truth
  EXPECT_EQ(s["label_metrics"]["bad"].get<std::int64_t>(), exact.all.bad + half.all.bad);
  EXPECT_GT(half.all.bad, 0);
  ASSERT_EQ(total.regions.size(), 1u);
  EXPECT_DOUBLE_EQ(WithinOnePercent(ToJson(total.regions[0].second)), 1.0);
}

// The pooled figures are those of the frames stacked into one map and
// evaluated at once (what the aggregate did before it streamed): the same
// counts, fractions, means and maxima, the quantiles within the stated bound.
TEST(DepthAggregate, EqualsTheEvaluationOfTheStackedFrames) {
  const int w = 37, h = 23, frames = 7;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> depth(2, 50), noise(-0.08f, 0.08f), u(0, 1);
  DepthMap stacked_truth(w, h * frames), stacked_estimate(w, h * frames);
  std::vector<std::uint8_t> stacked_weak(static_cast<std::size_t>(w) * h * frames, 0);
  DepthAggregate aggregate;
  for (int f = 0; f < frames; ++f) {
    DepthMap truth(w, h), estimate(w, h);
    std::vector<DepthRegion> weak = {{"weak texture", std::vector<std::uint8_t>(w * h, 0)}};
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float g = u(rng) < 0.1f ? 0.f : depth(rng);                    // some pixels without truth
        const float d = u(rng) < 0.15f ? 0.f : (u(rng) < 0.05f ? 0.3f * g : g * (1 + noise(rng)));
        truth.at(x, y) = stacked_truth.at(x, f * h + y) = g;
        estimate.at(x, y) = stacked_estimate.at(x, f * h + y) = d;
        const std::uint8_t m = (x + f) % 3 == 0;
        weak[0].mask[static_cast<std::size_t>(y) * w + x] = m;
        stacked_weak[static_cast<std::size_t>(f * h + y) * w + x] = m;
      }
    const bool with_region = f != 2;  // a frame without a weak mask
    if (!with_region)
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) stacked_weak[static_cast<std::size_t>(f * h + y) * w + x] = 0;
    const auto regions = with_region ? weak : std::vector<DepthRegion>{};
    aggregate.Add(estimate, truth, EvaluateDepth(estimate, truth, {}, regions), regions);
  }
  DepthEvaluation pooled;
  aggregate.Summary(64, &pooled);
  const DepthEvaluation exact = EvaluateDepth(stacked_estimate, stacked_truth, {}, {{"weak texture", stacked_weak}});
  ASSERT_EQ(pooled.regions.size(), 1u);
  const std::pair<const DepthStats*, const DepthStats*> pairs[] = {{&pooled.all, &exact.all},
                                                                   {&pooled.regions[0].second, &exact.regions[0].second}};
  for (const auto& [p, e] : pairs) {
    EXPECT_EQ(p->region_pixels, e->region_pixels);
    EXPECT_EQ(p->truth_pixels, e->truth_pixels);
    EXPECT_EQ(p->valid_pixels, e->valid_pixels);
    EXPECT_EQ(p->estimated_pixels, e->estimated_pixels);
    EXPECT_EQ(p->relative_bad, e->relative_bad);
    EXPECT_EQ(p->eps_b, e->eps_b);
    ASSERT_EQ(p->within.size(), e->within.size());
    for (std::size_t k = 0; k < p->within.size(); ++k) EXPECT_EQ(p->within[k].of_truth, e->within[k].of_truth);
    for (const auto& [ps, es] : {std::pair{p->relative_error, e->relative_error}, {p->absolute_error, e->absolute_error}}) {
      EXPECT_EQ(ps.count, es.count);
      EXPECT_EQ(ps.mean, es.mean);
      EXPECT_EQ(ps.max, es.max);
      EXPECT_NEAR(ps.median, es.median, SummaryAccumulator::kQuantileRelativeError * es.median);
      EXPECT_NEAR(ps.p90, es.p90, SummaryAccumulator::kQuantileRelativeError * es.p90);
    }
  }
}

}  // namespace
}  // namespace v2m::eval
