#include "v2m/dense/label_ranges.h"

#include "v2m/core/error.h"

#include <algorithm>
#include <cmath>

namespace v2m::dense {

double LabelRanges::EvaluatedShare(int labels) const {
  if (lo.empty() || labels <= 0) return 0;
  double n = 0;
  for (std::size_t i = 0; i < lo.size(); ++i) n += std::max(0, hi[i] - lo[i] + 1);
  return n / (static_cast<double>(lo.size()) * labels);
}

LabelRanges PriorLabelRanges(const Triangulation& tri, const InverseDepthLabels& labels, int window, double max_share) {
  if (window < 1) throw InvalidArgument("label ranges: the window must be ≥ 1 label");
  if (!(max_share > 0 && max_share <= 1)) throw InvalidArgument("label ranges: max_share must be in (0, 1]");
  const int S = labels.S();
  LabelRanges r;
  r.width = tri.width, r.height = tri.height;
  const std::size_t n = static_cast<std::size_t>(tri.width) * tri.height;
  r.lo.assign(n, 0);
  r.hi.assign(n, static_cast<std::int16_t>(S));
  // Per triangle band, or "full" (lo 0, hi S) when it is too wide.
  std::vector<std::int16_t> tlo(tri.triangles.size(), 0), thi(tri.triangles.size(), static_cast<std::int16_t>(S));
  const double max_width = max_share * (S + 1);
  for (std::size_t t = 0; t < tri.triangles.size(); ++t) {
    double jmin = S, jmax = 0;
    for (int v : tri.triangles[t]) {
      const double j = std::clamp(labels.Label(tri.depths[v]), 0.0, static_cast<double>(S));
      jmin = std::min(jmin, j), jmax = std::max(jmax, j);
    }
    // (± 1e-6: a vertex exactly on a label stays on it despite rounding.)
    const int lo = std::max(0, static_cast<int>(std::floor(jmin + 1e-6)) - window);
    const int hi = std::min(S, static_cast<int>(std::ceil(jmax - 1e-6)) + window);
    if (hi - lo + 1 > max_width) continue;
    tlo[t] = static_cast<std::int16_t>(lo), thi[t] = static_cast<std::int16_t>(hi);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const int t = tri.label[i];
    if (t < 0) continue;
    r.lo[i] = tlo[static_cast<std::size_t>(t)], r.hi[i] = thi[static_cast<std::size_t>(t)];
  }
  return r;
}

}  // namespace v2m::dense
