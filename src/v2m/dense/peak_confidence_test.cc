#include "v2m/dense/peak_confidence.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::dense {
namespace {

TEST(PeakConfidence, AnalyticValues) {
  // Neighbours one σ above the minimum: 1 / (1 + 2 e^−1).
  const std::uint16_t three[] = {200, 100, 200};
  EXPECT_NEAR(PeakConfidence(three, 3, 1, 100), 1 / (1 + 2 * std::exp(-1.0)), 1e-6);
  // A minimum no other label comes near: → 1.
  const std::uint16_t sharp[] = {1500, 1500, 10, 1500, 1500, 1500};
  EXPECT_NEAR(PeakConfidence(sharp, 6, 2, 100), 1.0, 1e-6);
  // n equally good labels: 1/n; ∞ labels do not count.
  const std::uint16_t flat[] = {300, 300, 300, 300, kMaxCost, kMaxCost};
  EXPECT_NEAR(PeakConfidence(flat, 6, 0, 100), 0.25, 1e-6);
  // A chosen label that is not the minimum: the better labels count fully.
  const std::uint16_t worse[] = {50, 1500, 100, 1500};
  EXPECT_NEAR(PeakConfidence(worse, 4, 2, 100), 0.5, 1e-3);
  // Chosen cost ∞: no confidence.
  EXPECT_EQ(PeakConfidence(flat, 6, 4, 100), 0.f);
}

TEST(PeakConfidence, FallsWhenASecondMinimumApproaches) {
  std::uint16_t c[] = {1000, 100, 1000, 1000, 900, 1000};
  float last = 2;
  for (int second = 900; second >= 100; second -= 100) {
    c[4] = static_cast<std::uint16_t>(second);
    const float conf = PeakConfidence(c, 6, 1, 400);
    EXPECT_LT(conf, last) << second;
    last = conf;
  }
  EXPECT_NEAR(last, 1 / (2 + 4 * std::exp(-std::pow(900.0 / 400, 2))), 1e-6);  // two equal minima
}

TEST(PeakConfidence, MapMatchesTheCurves) {
  CostVolume v(3, 2, 5);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int j = 0; j < 5; ++j) v.pixel(x, y)[j] = static_cast<std::uint16_t>(100 * std::abs(j - x - y) + 20 * y);
  const std::vector<std::int16_t> label = {0, 1, 2, 1, -1, 3};
  const std::vector<float> m = PeakConfidenceMap(FullVolumeCosts(v), label, 80);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * 3 + x;
      const float expect = label[i] < 0 ? 0.f : PeakConfidence(v.pixel(x, y), 5, label[i], 80);
      EXPECT_FLOAT_EQ(m[i], expect) << x << "," << y;
    }
  EXPECT_GT(m[0], m[5]);  // a minimum at the end label has one close neighbour, the other two
  EXPECT_THROW(PeakConfidenceMap(FullVolumeCosts(v), std::vector<std::int16_t>(5, 0), 80), InvalidArgument);
  EXPECT_THROW(PeakConfidenceMap(FullVolumeCosts(v), label, 0), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
