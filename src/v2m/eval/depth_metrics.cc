#include "v2m/eval/depth_metrics.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace v2m::eval {

namespace {

bool Known(float d) { return std::isfinite(d) && d > 0; }

void CheckThreshold(double value, const char* name) {
  if (!std::isfinite(value) || value < 0)
    throw InvalidArgument(std::string("depth evaluation: ") + name + " = " + std::to_string(value) +
                          " must be finite and >= 0");
}

// Per-pixel errors are computed where they are used instead of stored: a
// sequence's stacked frames (DepthAggregate) hold tens of millions of pixels,
// and four doubles per pixel plus three copies for the quantiles were most of
// the peak of `video2mesh eval` and of the report (1.1 GB at demo size).
struct PixelError {
  double absolute = 0, relative = 0, label = 0;
};

PixelError ErrorAt(float d, float g, const DepthEvalOptions& o) {
  PixelError e;
  e.absolute = std::abs(static_cast<double>(d) - g);
  e.relative = e.absolute / g;
  if (o.labels) e.label = std::abs(o.labels->Label(d) - o.labels->Label(g));
  return e;
}

bool IsBad(double e, const DepthEvalOptions& o) {
  return o.threshold_inclusive ? e >= o.label_threshold : e > o.label_threshold;
}

// Per pixel: 1 where the label error is bad even against the best of the 3×3
// ground-truth neighbours (N_B with tolerance), else 0. Empty without labels.
std::vector<std::uint8_t> TolerantBad(const DepthMap& est, const DepthMap& gt, const DepthEvalOptions& o) {
  if (!o.labels) return {};
  const int w = gt.width(), h = gt.height();
  std::vector<std::uint8_t> bad(static_cast<std::size_t>(w) * h, 0);
  ParallelFor(0, h, [&](std::int64_t y0, std::int64_t y1) {
    for (int y = static_cast<int>(y0); y < y1; ++y) {
      for (int x = 0; x < w; ++x) {
        const float d = est.at(x, y), g = gt.at(x, y);
        if (!Known(d) || !Known(g)) continue;
        const double j = o.labels->Label(d);
        double best = std::abs(j - o.labels->Label(g));
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
            const float gn = gt.at(xx, yy);
            if (Known(gn)) best = std::min(best, std::abs(j - o.labels->Label(gn)));
          }
        }
        bad[static_cast<std::size_t>(y) * w + x] = IsBad(best, o);
      }
    }
  });
  return bad;
}

// Summary of one error of the valid pixels in the region, gathered in pixel
// order (one error at a time, so only one copy is alive).
template <typename Pick>
Summary SummarizeValid(const DepthMap& est, const DepthMap& gt, const DepthEvalOptions& o,
                            const std::vector<std::uint8_t>* mask, std::int64_t valid, Pick pick) {
  std::vector<double> values;
  values.reserve(static_cast<std::size_t>(valid));
  const std::size_t n = gt.depth().size();
  for (std::size_t i = 0; i < n; ++i) {
    if (mask && (*mask)[i] == 0) continue;
    const float d = est.depth()[i], g = gt.depth()[i];
    if (Known(d) && Known(g)) values.push_back(pick(ErrorAt(d, g, o)));
  }
  return Summarize(values);
}

DepthStats Accumulate(const DepthMap& est, const DepthMap& gt, const std::vector<std::uint8_t>& tolerant_bad,
                      const DepthEvalOptions& o, const std::vector<std::uint8_t>* mask) {
  depth_internal::DepthCounts counts(o);
  const std::size_t n = gt.depth().size();
  for (std::size_t i = 0; i < n; ++i) {
    if (mask && (*mask)[i] == 0) continue;
    counts.Add(est.depth()[i], gt.depth()[i], o.labels && tolerant_bad[i]);
  }
  DepthStats s;
  counts.Into(&s);
  s.relative_error = SummarizeValid(est, gt, o, mask, s.valid_pixels, [](const PixelError& p) { return p.relative; });
  s.absolute_error = SummarizeValid(est, gt, o, mask, s.valid_pixels, [](const PixelError& p) { return p.absolute; });
  if (o.labels)
    s.label_error = SummarizeValid(est, gt, o, mask, s.valid_pixels, [](const PixelError& p) { return p.label; });
  return s;
}

}  // namespace

namespace depth_internal {

DepthCounts::DepthCounts(const DepthEvalOptions& options) : o(options), within(options.relative_tolerances.size(), 0) {}

bool DepthCounts::Add(float d, float g, bool tolerant_bad, double* relative, double* absolute) {
  ++region;
  const bool has_gt = Known(g), has_est = Known(d);
  truth += has_gt;
  estimated += has_est;
  if (!has_gt || !has_est) return false;
  ++valid;
  const PixelError p = ErrorAt(d, g, o);
  const double e = p.relative;
  for (std::size_t k = 0; k < within.size(); ++k) within[k] += e <= o.relative_tolerances[k];
  if (e > o.relative_bad_threshold) {
    ++relative_bad;
    eps_b += e;
  }
  if (o.labels) {
    if (IsBad(p.label, o)) {
      ++bad;
      label_eps_b += p.label;
    }
    bad_tolerant += tolerant_bad;
  }
  if (relative) *relative = p.relative;
  if (absolute) *absolute = p.absolute;
  return true;
}

void DepthCounts::Into(DepthStats* s) const {
  const auto ratio = [](double a, std::int64_t b) { return b > 0 ? a / static_cast<double>(b) : 0.0; };
  s->region_pixels = region;
  s->truth_pixels = truth;
  s->estimated_pixels = estimated;
  s->valid_pixels = valid;
  s->density = ratio(static_cast<double>(valid), truth);
  s->coverage = ratio(static_cast<double>(estimated), region);
  s->within.clear();
  for (std::size_t k = 0; k < within.size(); ++k)
    s->within.push_back({o.relative_tolerances[k], ratio(static_cast<double>(within[k]), valid),
                         ratio(static_cast<double>(within[k]), truth)});
  s->relative_bad = relative_bad;
  s->relative_bad_permille = 1000 * ratio(static_cast<double>(relative_bad), valid);
  s->eps_b = ratio(eps_b, valid);
  if (o.labels) {
    s->has_label_metrics = true;
    const std::int64_t missing = truth - valid;
    s->bad = bad;
    s->bad_tolerant = bad_tolerant;
    s->bad_permille = 1000 * ratio(static_cast<double>(bad), valid);
    s->bad_tolerant_permille = 1000 * ratio(static_cast<double>(bad_tolerant), valid);
    s->bad_permille_of_truth = 1000 * ratio(static_cast<double>(bad + missing), truth);
    s->bad_tolerant_permille_of_truth = 1000 * ratio(static_cast<double>(bad_tolerant + missing), truth);
    s->label_eps_b = ratio(label_eps_b, valid);
  }
}

}  // namespace depth_internal

namespace {
DepthEvalOptions PooledOptions(DepthEvalOptions o) {
  o.Check();
  o.labels.reset();
  return o;
}
}  // namespace

PooledDepthStats::PooledDepthStats(DepthEvalOptions options) : counts_(PooledOptions(std::move(options))) {}

void PooledDepthStats::Add(const DepthMap& estimate, const DepthMap& truth, const std::vector<std::uint8_t>* mask) {
  if (estimate.width() != truth.width() || estimate.height() != truth.height() ||
      (mask && mask->size() != truth.depth().size()))
    throw InvalidArgument("pooled depth statistics: the estimate, the truth and the mask differ in size");
  const std::size_t n = truth.depth().size();
  for (std::size_t i = 0; i < n; ++i) {
    if (mask && (*mask)[i] == 0) continue;
    double relative = 0, absolute = 0;
    if (!counts_.Add(estimate.depth()[i], truth.depth()[i], false, &relative, &absolute)) continue;
    relative_.Add(relative);
    absolute_.Add(absolute);
  }
}

DepthStats PooledDepthStats::Finish() const {
  DepthStats s;
  counts_.Into(&s);
  s.relative_error = relative_.Finish();
  s.absolute_error = absolute_.Finish();
  return s;
}

void DepthEvalOptions::Check() const {
  CheckThreshold(label_threshold, "label_threshold");
  CheckThreshold(relative_bad_threshold, "relative_bad_threshold");
  for (double t : relative_tolerances) CheckThreshold(t, "relative tolerance");
}

DepthEvaluation EvaluateDepth(const DepthMap& estimate, const DepthMap& truth, const DepthEvalOptions& options,
                              const std::vector<DepthRegion>& regions) {
  options.Check();
  if (truth.empty()) throw InvalidArgument("depth evaluation: the ground-truth depth map is empty");
  if (estimate.width() != truth.width() || estimate.height() != truth.height()) {
    throw InvalidArgument("depth evaluation: the estimate is " + std::to_string(estimate.width()) + "x" +
                          std::to_string(estimate.height()) + " but the ground truth is " +
                          std::to_string(truth.width()) + "x" + std::to_string(truth.height()));
  }
  for (const auto& r : regions) {
    if (r.mask.size() != truth.depth().size()) {
      throw InvalidArgument("depth evaluation: region '" + r.name + "' has " + std::to_string(r.mask.size()) +
                            " mask entries, expected " + std::to_string(truth.depth().size()) + " (width x height)");
    }
  }
  const std::vector<std::uint8_t> tolerant_bad = TolerantBad(estimate, truth, options);
  DepthEvaluation out;
  out.all = Accumulate(estimate, truth, tolerant_bad, options, nullptr);
  for (const auto& r : regions)
    out.regions.emplace_back(r.name, Accumulate(estimate, truth, tolerant_bad, options, &r.mask));
  return out;
}

nlohmann::json ToJson(const DepthStats& s) {
  nlohmann::json within = nlohmann::json::array();
  for (const auto& f : s.within) within.push_back({{"tolerance", f.tolerance}, {"of_valid", f.of_valid}, {"of_truth", f.of_truth}});
  nlohmann::json j = {
      {"region_pixels", s.region_pixels},
      {"truth_pixels", s.truth_pixels},
      {"estimated_pixels", s.estimated_pixels},
      {"valid_pixels", s.valid_pixels},
      {"density", s.density},
      {"coverage", s.coverage},
      {"relative_error", ToJson(s.relative_error)},
      {"absolute_error", ToJson(s.absolute_error)},
      {"within", within},
      {"relative_bad", s.relative_bad},
      {"relative_bad_permille", s.relative_bad_permille},
      {"eps_b", s.eps_b},
  };
  if (s.has_label_metrics) {
    j["label_error"] = ToJson(s.label_error);
    j["n_b"] = {{"bad", s.bad},
                {"bad_tolerant", s.bad_tolerant},
                {"bad_permille", s.bad_permille},
                {"bad_tolerant_permille", s.bad_tolerant_permille},
                {"bad_permille_of_truth", s.bad_permille_of_truth},
                {"bad_tolerant_permille_of_truth", s.bad_tolerant_permille_of_truth},
                {"eps_b", s.label_eps_b}};
  }
  return j;
}

nlohmann::json ToJson(const DepthEvaluation& e) {
  nlohmann::json regions = nlohmann::json::array();
  for (const auto& [name, stats] : e.regions) {
    nlohmann::json r = ToJson(stats);
    r["name"] = name;
    regions.push_back(std::move(r));
  }
  return {{"all", ToJson(e.all)}, {"regions", regions}};
}

}  // namespace v2m::eval
