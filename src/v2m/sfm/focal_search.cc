#include "v2m/sfm/focal_search.h"

#include "v2m/core/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace v2m::sfm {
namespace {

int Points(const std::vector<const Reconstruction*>& chunk) {
  int n = 0;
  for (const Reconstruction* r : chunk) n += static_cast<int>(r->points.size());
  return n;
}

FocalPilot Pilot(const std::vector<const Reconstruction*>& chunk, const HierarchicalSfmOptions& global, int budget) {
  FocalPilot p;
  p.first_frame = chunk.front()->poses.begin()->first;
  p.last_frame = chunk.back()->poses.rbegin()->first;
  p.points = Points(chunk);
  std::vector<Reconstruction> parts;
  for (const Reconstruction* r : chunk) parts.push_back(*r);
  HierarchicalSfmOptions o = global;
  o.progress = nullptr;
  o.refine_intrinsics = true;
  o.feature_budget = budget;
  try {
    HierarchicalSfmSummary s;
    HierarchicalSfm(std::move(parts), o, &s);
    if (s.calibration.focal_stddev > 0) {
      p.focal = s.calibration.focal;
      p.focal_stddev = s.calibration.focal_stddev;
    } else {
      p.failure = s.calibration.note;
    }
  } catch (const GeometryError& e) {
    p.failure = e.what();
  }
  return p;
}

}  // namespace

void FocalSearchOptions::Check() const {
  const auto require = [](bool ok, const char* field, double value, const char* expected) {
    if (!ok) throw InvalidArgument(fmt::format("FocalSearchOptions.{} = {}: expected {}", field, value, expected));
  };
  require(chunk_runs >= 2, "chunk_runs", chunk_runs, ">= 2");
  require(max_chunks >= 1, "max_chunks", max_chunks, ">= 1");
  require(feature_budget >= 0, "feature_budget", feature_budget, ">= 0");
  require(std::isfinite(max_relative_stddev) && max_relative_stddev > 0, "max_relative_stddev", max_relative_stddev,
          "> 0");
  require(std::isfinite(min_change) && min_change >= 0, "min_change", min_change, ">= 0");
}

nlohmann::json FocalSearchResult::ToJson() const {
  nlohmann::json p = nlohmann::json::array();
  for (const FocalPilot& x : pilots) {
    nlohmann::json j = {{"first_frame", x.first_frame}, {"last_frame", x.last_frame}, {"points", x.points},
                        {"focal", x.focal}, {"focal_stddev", x.focal_stddev}};
    if (!x.failure.empty()) j["failure"] = x.failure;
    p.push_back(j);
  }
  return {{"focal", focal}, {"changed", changed}, {"note", note}, {"pilots", p}};
}

FocalSearchResult SearchInitialFocal(const std::vector<std::vector<const Reconstruction*>>& chunks, double guess,
                                     const HierarchicalSfmOptions& global, const FocalSearchOptions& o) {
  o.Check();
  FocalSearchResult result;
  result.focal = guess;
  if (!o.enabled) {
    result.note = "not searched";
    return result;
  }
  std::vector<std::size_t> order(chunks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return Points(chunks[a]) > Points(chunks[b]); });
  order.resize(std::min<std::size_t>(order.size(), static_cast<std::size_t>(o.max_chunks)));
  std::sort(order.begin(), order.end());
  const FocalPilot* best = nullptr;
  for (std::size_t i : order) result.pilots.push_back(Pilot(chunks[i], global, o.feature_budget));
  for (const FocalPilot& p : result.pilots)
    if (p.focal > 0 && (!best || p.focal_stddev / p.focal < best->focal_stddev / best->focal)) best = &p;
  if (!best || best->focal_stddev / best->focal > o.max_relative_stddev) {
    result.note = fmt::format("initial focal length {:.1f} px (the guess): no pilot of {} determined f within {:.1f} %",
                              guess, result.pilots.size(), 100 * o.max_relative_stddev);
    return result;
  }
  result.changed = std::abs(best->focal / guess - 1) > o.min_change;
  if (result.changed) result.focal = best->focal;
  result.note = fmt::format("initial focal length {:.1f} px: pilot on frames {}–{} gave {:.1f} ± {:.1f} px from the "
                            "guess {:.1f} px",
                            result.focal, best->first_frame, best->last_frame, best->focal, best->focal_stddev, guess);
  return result;
}

}  // namespace v2m::sfm
