#include "v2m/dense/penalties.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/dense/kernels.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace v2m::dense {

void AutoPenaltyOptions::Check() const {
  if (!(quantile > 0 && quantile < 1)) throw InvalidArgument("auto-λ quantile: expected 0 < q < 1");
  if (!(factor > 0)) throw InvalidArgument("auto-λ factor: expected > 0");
  if (!(ratio >= 1)) throw InvalidArgument("auto-λ ratio λ2/λ1: expected ≥ 1");
  if (sample_rows < 1 || sample_period < sample_rows)
    throw InvalidArgument("auto-λ sampling: expected 1 ≤ sample_rows ≤ sample_period");
}

namespace {

constexpr int kC1Bins = 2 * kMaxCost + 1;
constexpr int kC2Bins = kMaxCost + 1;

struct Histograms {
  std::vector<long long> c1 = std::vector<long long>(kC1Bins, 0);
  std::vector<long long> c2 = std::vector<long long>(kC2Bins, 0);
  long long n = 0;
};

double Quantile(const std::vector<long long>& h, long long n, double q) {
  const long long rank = std::min<long long>(n - 1, static_cast<long long>(std::floor(q * static_cast<double>(n))));
  long long seen = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    seen += h[i];
    if (seen > rank) return static_cast<double>(i);
  }
  return static_cast<double>(h.size() - 1);
}

}  // namespace

Penalties AutoPenalties(const CostSource& costs, const AutoPenaltyOptions& o) {
  o.Check();
  const int W = costs.width(), H = costs.height(), D = costs.labels();
  const std::size_t S = static_cast<std::size_t>(costs.stride());
  if (D < 3) throw InvalidArgument("automatic λ: needs at least 3 labels");
  const std::int64_t bands = (H + o.sample_period - 1) / o.sample_period;
  const internal::Kernels& k = internal::ActiveKernels();
  // Per band histograms, merged in band order (integer counts: order-free anyway).
  std::vector<Histograms> partial(static_cast<std::size_t>(bands));
  ParallelFor(0, bands, [&](std::int64_t b0, std::int64_t b1) {
    for (std::int64_t b = b0; b < b1; ++b) {
      Histograms& h = partial[static_cast<std::size_t>(b)];
      const int y0 = static_cast<int>(b) * o.sample_period, y1 = std::min(H, y0 + o.sample_rows);
      auto reader = costs.Rows(y0, y1, true);
      std::vector<std::int16_t> best_j(static_cast<std::size_t>(W));
      std::vector<std::uint32_t> totals(static_cast<std::size_t>(W));
      for (int y = y0; y < y1; ++y) {
        const std::uint16_t* row = reader->Next();
        k.cost_stats_row(row, D - 1, W, D, static_cast<int>(S), best_j.data(), totals.data());
        for (int x = D - 1; x < W; ++x) {
          const std::uint16_t* c = row + static_cast<std::size_t>(x) * S;
          const int j = best_j[x];
          if (j == 0 || j == D - 1) continue;
          const std::uint16_t best = c[j];
          const long long total = totals[x];
          const int c1 = (c[j + 1] - best) + (c[j - 1] - best);
          const long long c2 = (total - static_cast<long long>(best) * D) / (D - 1);
          ++h.c1[static_cast<std::size_t>(c1)];
          ++h.c2[static_cast<std::size_t>(std::min<long long>(c2, kMaxCost))];
          ++h.n;
        }
      }
    }
  });
  Histograms all;
  for (const Histograms& h : partial) {
    for (int i = 0; i < kC1Bins; ++i) all.c1[i] += h.c1[i];
    for (int i = 0; i < kC2Bins; ++i) all.c2[i] += h.c2[i];
    all.n += h.n;
  }
  if (all.n == 0) throw InvalidArgument("automatic λ: no pixel to sample (image narrower than the disparity range?)");
  Penalties p;
  p.samples = all.n;
  p.c1_quantile = Quantile(all.c1, all.n, o.quantile);
  p.c2_quantile = Quantile(all.c2, all.n, o.quantile);
  const double base = o.statistic == AutoPenaltyOptions::Statistic::kC1 ? p.c1_quantile : p.c2_quantile;
  p.lambda1 = std::max(1.0, o.factor * base);
  p.lambda2 = o.ratio * p.lambda1;
  p.p1 = std::clamp(static_cast<int>(std::lround(p.lambda1)), 1, kMaxPenalty);
  p.p2 = std::clamp(static_cast<int>(std::lround(p.lambda2)), p.p1, kMaxPenalty);
  return p;
}

}  // namespace v2m::dense
