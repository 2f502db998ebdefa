#include "v2m/eval/stats.h"

#include "v2m/core/error.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace v2m::eval {

double Quantile(std::vector<double>& values, double q) {
  if (values.empty()) throw InvalidArgument("Quantile: no values");
  if (!(q >= 0 && q <= 1)) throw InvalidArgument("Quantile: q = " + std::to_string(q) + " is outside [0, 1]");
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const double frac = pos - static_cast<double>(lo);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(lo), values.end());
  const double a = values[lo];
  if (frac == 0 || lo + 1 >= values.size()) return a;
  // The next order statistic is the minimum of the upper part.
  const double b = *std::min_element(values.begin() + static_cast<std::ptrdiff_t>(lo) + 1, values.end());
  return a + frac * (b - a);
}

Summary Summarize(std::vector<double>& values) {
  Summary s;
  s.count = static_cast<std::int64_t>(values.size());
  if (values.empty()) return s;
  double sum = 0, sum2 = 0, mx = values.front();
  for (double v : values) {
    sum += v;
    sum2 += v * v;
    mx = std::max(mx, v);
  }
  const double n = static_cast<double>(values.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sum2 / n);
  s.max = mx;
  s.median = Quantile(values, 0.5);
  s.p90 = Quantile(values, 0.9);
  return s;
}

Summary SummarizeCopy(std::vector<double> values) { return Summarize(values); }

namespace {
constexpr int kBins = (SummaryAccumulator::kMaxExponent - SummaryAccumulator::kMinExponent) *
                      SummaryAccumulator::kBinsPerOctave;
}  // namespace

SummaryAccumulator::SummaryAccumulator() : bins_(kBins, 0) {}

void SummaryAccumulator::Add(double v) {
  if (!(v >= 0) || !std::isfinite(v))
    throw InvalidArgument("SummaryAccumulator: value " + std::to_string(v) + " is negative or not finite");
  ++count_;
  sum_ += v;
  sum2_ += v * v;
  max_ = std::max(max_, v);
  if (v == 0) {
    ++zeros_;
    return;
  }
  const double position = (std::log2(v) - kMinExponent) * kBinsPerOctave;
  const int bin = static_cast<int>(std::clamp(std::floor(position), 0.0, static_cast<double>(kBins - 1)));
  ++bins_[static_cast<std::size_t>(bin)];
}

double SummaryAccumulator::OrderStatistic(std::int64_t k) const {
  if (k < zeros_) return 0;
  std::int64_t seen = zeros_;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[static_cast<std::size_t>(b)];
    if (k < seen) return std::min(std::exp2((b + 0.5) / kBinsPerOctave + kMinExponent), max_);
  }
  return max_;
}

// Type 7, as Quantile above, on the approximated order statistics.
double SummaryAccumulator::Quantile(double q) const {
  const double pos = q * static_cast<double>(count_ - 1);
  const auto lo = static_cast<std::int64_t>(std::floor(pos));
  const double frac = pos - static_cast<double>(lo);
  const double a = OrderStatistic(lo);
  if (frac == 0 || lo + 1 >= count_) return a;
  return a + frac * (OrderStatistic(lo + 1) - a);
}

Summary SummaryAccumulator::Finish() const {
  Summary s;
  s.count = count_;
  if (count_ == 0) return s;
  const double n = static_cast<double>(count_);
  s.mean = sum_ / n;
  s.rms = std::sqrt(sum2_ / n);
  s.max = max_;
  s.median = Quantile(0.5);
  s.p90 = Quantile(0.9);
  return s;
}

nlohmann::json ToJson(const Summary& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"rms", s.rms},
          {"median", s.median}, {"p90", s.p90}, {"max", s.max}};
}

}  // namespace v2m::eval
