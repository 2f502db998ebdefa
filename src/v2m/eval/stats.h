// Summary statistics of a list of non-negative errors or distances, shared by
// every metric of the eval module.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <vector>

namespace v2m::eval {

// count, mean, root mean square, median, 90th percentile and maximum of a set
// of values. Quantiles interpolate linearly between order statistics
// (position q·(n−1) in the sorted list, "type 7" of Hyndman & Fan, numpy's
// default), so the median of an even count is the mean of the middle two.
// All fields are 0 when count == 0.
struct Summary {
  std::int64_t count = 0;
  double mean = 0;
  double rms = 0;
  double median = 0;
  double p90 = 0;
  double max = 0;
};

// Summary of `values` (any order; the vector is reordered, not resized).
// Sums are accumulated in index order, so the result does not depend on how
// the values were computed in parallel.
Summary Summarize(std::vector<double>& values);
// Same on a copy.
Summary SummarizeCopy(std::vector<double> values);

// The q-quantile (0 ≤ q ≤ 1) of values by the rule above; reorders values.
// Throws InvalidArgument when values is empty or q is outside [0, 1].
double Quantile(std::vector<double>& values, double q);

// The Summary of a stream of non-negative values in constant memory (for the
// pooled figures of thousands of depth maps): count, mean, rms and max exact
// (summed in the order of Add, as Summarize does), median and p90 from a
// histogram of log2(value) with kBinsPerOctave bins per octave. Each order
// statistic is taken as its bin's geometric centre (clamped to the exact
// maximum), so a quantile is within a factor 2^(1/(2·kBinsPerOctave)) —
// 0.14 % — of Summarize's, for values in [2^−64, 2^64] (values outside are
// clamped into the end bins; exact zeros are kept apart and exact).
class SummaryAccumulator {
 public:
  static constexpr int kBinsPerOctave = 256;
  static constexpr int kMinExponent = -64, kMaxExponent = 64;
  static constexpr double kQuantileRelativeError = 0.0013548;  // 2^(1/512) − 1

  SummaryAccumulator();
  // Throws InvalidArgument for a negative or non-finite value.
  void Add(double value);
  Summary Finish() const;

 private:
  double Quantile(double q) const;
  double OrderStatistic(std::int64_t k) const;  // k-th smallest, 0-based, approximated as above

  std::int64_t count_ = 0, zeros_ = 0;
  double sum_ = 0, sum2_ = 0, max_ = 0;
  std::vector<std::int64_t> bins_;
};

nlohmann::json ToJson(const Summary& summary);

}  // namespace v2m::eval
