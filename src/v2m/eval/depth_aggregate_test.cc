#include "v2m/eval/depth_aggregate.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace v2m::eval
