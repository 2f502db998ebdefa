#include "v2m/dense/peak_confidence.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <cmath>

namespace v2m::dense {

float PeakConfidence(const std::uint16_t* costs, int labels, int j, double sigma) {
  const int c0 = costs[j];
  if (c0 >= kMaxCost) return 0.f;
  const double inv_s2 = 1 / (sigma * sigma);
  // Terms beyond 6σ (< 2.4e-16 each) are left out: most labels, no exp().
  const double cut = 6 * sigma;
  double sum = 0;
  for (int l = 0; l < labels; ++l) {
    if (costs[l] >= kMaxCost) continue;
    const double d = std::max(costs[l] - c0, 0);  // −min(c(j*) − c(l), 0)
    if (d < cut) sum += std::exp(-d * d * inv_s2);
  }
  return static_cast<float>(1 / sum);  // sum ≥ 1: the chosen label's own term
}

std::vector<float> PeakConfidenceMap(const CostSource& costs, const std::vector<std::int16_t>& label, double sigma) {
  const int W = costs.width(), H = costs.height(), D = costs.labels(), stride = costs.stride();
  if (label.size() != static_cast<std::size_t>(W) * H)
    throw InvalidArgument("peak confidence: the label map's size differs from the cost volume's");
  if (!(sigma > 0)) throw InvalidArgument("peak confidence: sigma must be > 0");
  std::vector<float> out(label.size(), 0.f);
  ParallelFor(0, H, [&](std::int64_t y0, std::int64_t y1) {
    auto reader = costs.Rows(static_cast<int>(y0), static_cast<int>(y1), true);
    for (int y = static_cast<int>(y0); y < y1; ++y) {
      const std::uint16_t* row = reader->Next();
      for (int x = 0; x < W; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * W + x;
        if (label[i] >= 0) out[i] = PeakConfidence(row + static_cast<std::size_t>(x) * stride, D, label[i], sigma);
      }
    }
  });
  return out;
}

}  // namespace v2m::dense
