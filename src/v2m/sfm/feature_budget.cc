#include "v2m/sfm/feature_budget.h"

#include "v2m/core/error.h"

#include <algorithm>
#include <random>

namespace v2m::sfm {

void FeatureBudgetOptions::Check() const {
  if (max_per_image < 0)
    throw InvalidArgument("feature budget: max_per_image = " + std::to_string(max_per_image) +
                          " must be >= 0 (0 = no budget)");
}

std::map<int, int> ObservationsPerFrame(const Reconstruction& rec, const std::vector<int>& point_ids) {
  std::map<int, int> count;
  for (int id : point_ids) {
    const auto it = rec.points.find(id);
    if (it == rec.points.end()) continue;
    for (const Observation& o : it->second.observations)
      if (rec.poses.count(o.frame)) ++count[o.frame];
  }
  return count;
}

std::vector<int> SelectPointsWithinBudget(const Reconstruction& rec, const FeatureBudgetOptions& options) {
  std::vector<int> all;
  all.reserve(rec.points.size());
  for (const auto& [id, point] : rec.points) all.push_back(id);
  return SelectPointsWithinBudget(rec, options, all);
}

std::vector<int> SelectPointsWithinBudget(const Reconstruction& rec, const FeatureBudgetOptions& options,
                                          const std::vector<int>& candidates) {
  options.Check();
  std::vector<int> ids;
  ids.reserve(candidates.size());
  for (int id : candidates) {
    const auto it = rec.points.find(id);
    if (it == rec.points.end()) continue;
    for (const Observation& o : it->second.observations)
      if (rec.poses.count(o.frame)) {
        ids.push_back(id);
        break;
      }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (options.max_per_image == 0) return ids;

  std::map<int, int> count = ObservationsPerFrame(rec, ids);
  // Fisher–Yates with mt19937_64, whose output the standard fixes (unlike
  // std::shuffle's), so the order is the same with every library.
  std::vector<int> order = ids;
  std::mt19937_64 rng(options.seed);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);

  std::map<int, bool> removed;
  for (int id : order) {
    const auto& observations = rec.points.at(id).observations;
    bool every_image_has_more = true;
    for (const Observation& o : observations) {
      const auto c = count.find(o.frame);
      if (c != count.end() && c->second <= options.max_per_image) {
        every_image_has_more = false;
        break;
      }
    }
    if (!every_image_has_more) continue;
    for (const Observation& o : observations) {
      const auto c = count.find(o.frame);
      if (c != count.end()) --c->second;
    }
    removed[id] = true;
  }
  std::vector<int> kept;
  kept.reserve(ids.size() - removed.size());
  for (int id : ids)
    if (!removed.count(id)) kept.push_back(id);
  return kept;
}

}  // namespace v2m::sfm
