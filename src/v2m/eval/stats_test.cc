#include "v2m/eval/stats.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <random>

namespace v2m::eval {
namespace {

TEST(Summarize, InterpolatedQuantiles) {
  std::vector<double> v = {4, 1, 3, 2};
  const Summary s = Summarize(v);
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);        // mean of the middle two
  EXPECT_DOUBLE_EQ(s.p90, 3 + 0.7 * 1);   // position 0.9·3 = 2.7
  EXPECT_DOUBLE_EQ(s.max, 4);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(30.0 / 4));
}

TEST(Summarize, EmptyAndSingle) {
  const Summary e = SummarizeCopy({});
  EXPECT_EQ(e.count, 0);
  EXPECT_EQ(e.max, 0);
  const Summary one = SummarizeCopy({7});
  EXPECT_EQ(one.median, 7);
  EXPECT_EQ(one.p90, 7);
  std::vector<double> none;
  EXPECT_THROW(Quantile(none, 0.5), InvalidArgument);
  std::vector<double> some = {1};
  EXPECT_THROW(Quantile(some, 1.5), InvalidArgument);
}

TEST(Summarize, Json) {
  const nlohmann::json j = ToJson(SummarizeCopy({1, 2, 3}));
  EXPECT_EQ(j["median"].get<double>(), 2);
  EXPECT_EQ(j["count"].get<int>(), 3);
}

// The streaming summary against the exact one on skewed data spanning many
// octaves, with zeros and ties: count, mean, rms and max identical, the
// quantiles within the stated relative error.
TEST(SummaryAccumulator, MatchesSummarizeWithinTheStatedBound) {
  std::mt19937 rng(11);
  std::lognormal_distribution<double> skewed(-6, 2.5);
  for (int n : {1, 2, 3, 10, 1000, 100000}) {
    std::vector<double> values;
    SummaryAccumulator acc;
    for (int i = 0; i < n; ++i) {
      const double v = i % 17 == 5 ? 0.0 : (i % 13 == 3 ? 0.25 : skewed(rng));
      values.push_back(v);
      acc.Add(v);
    }
    const Summary streamed = acc.Finish(), exact = Summarize(values);
    EXPECT_EQ(streamed.count, exact.count);
    EXPECT_EQ(streamed.mean, exact.mean) << n;  // the same sums in the same order
    EXPECT_EQ(streamed.rms, exact.rms) << n;
    EXPECT_EQ(streamed.max, exact.max) << n;
    const double bound = SummaryAccumulator::kQuantileRelativeError;
    EXPECT_NEAR(streamed.median, exact.median, bound * exact.median + 1e-300) << n;
    EXPECT_NEAR(streamed.p90, exact.p90, bound * exact.p90 + 1e-300) << n;
  }
  // The constant is the bound 2^(1/512) − 1, rounded up.
  const double half_bin = std::exp2(1.0 / (2 * SummaryAccumulator::kBinsPerOctave)) - 1;
  EXPECT_GE(SummaryAccumulator::kQuantileRelativeError, half_bin);
  EXPECT_LT(SummaryAccumulator::kQuantileRelativeError - half_bin, 1e-6);
}

TEST(SummaryAccumulator, EmptyZerosAndBadValues) {
  SummaryAccumulator empty;
  EXPECT_EQ(empty.Finish().count, 0);
  EXPECT_EQ(empty.Finish().median, 0);
  SummaryAccumulator zeros;
  for (int i = 0; i < 5; ++i) zeros.Add(0);
  zeros.Add(3);
  EXPECT_EQ(zeros.Finish().median, 0);  // exact: zeros are counted apart
  EXPECT_EQ(zeros.Finish().max, 3);
  EXPECT_THROW(zeros.Add(-1), InvalidArgument);
  EXPECT_THROW(zeros.Add(NAN), InvalidArgument);
}

}  // namespace
}  // namespace v2m::eval
