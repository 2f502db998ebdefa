#include "v2m/eval/depth_aggregate.h"

#include <algorithm>

namespace v2m::eval {

void DepthAggregate::Add(const DepthMap& estimate, const DepthMap& truth, const DepthEvaluation& e,
                         const std::vector<DepthRegion>& regions) {
  if (frames_++ == 0) width_ = truth.width();
  if (e.all.has_label_metrics) {
    bad_ += e.all.bad;
    bad_tolerant_ += e.all.bad_tolerant;
    label_valid_ += e.all.valid_pixels;
    label_truth_ += e.all.truth_pixels;
  }
  // Appending keeps the stacking linear in the frames (a stacked map copied
  // per frame was quadratic in time and held two stacks at once).
  const std::size_t separator = static_cast<std::size_t>(width_);
  estimates_.insert(estimates_.end(), separator, 0.f);
  estimates_.insert(estimates_.end(), estimate.depth().begin(), estimate.depth().end());
  truths_.insert(truths_.end(), separator, 0.f);
  truths_.insert(truths_.end(), truth.depth().begin(), truth.depth().end());
  weak_.resize(truths_.size(), 0);
  if (!regions.empty())
    std::copy(regions[0].mask.begin(), regions[0].mask.end(),
              weak_.end() - static_cast<std::ptrdiff_t>(regions[0].mask.size()));
}

nlohmann::json DepthAggregate::Summary(int labels, DepthEvaluation* total) const {
  const int height = width_ > 0 ? static_cast<int>(truths_.size() / static_cast<std::size_t>(width_)) : 0;
  DepthMap estimates(width_, height), truths(width_, height);
  std::copy(estimates_.begin(), estimates_.end(), estimates.depth().begin());
  std::copy(truths_.begin(), truths_.end(), truths.depth().begin());
  std::vector<DepthRegion> regions;
  if (std::any_of(weak_.begin(), weak_.end(), [](std::uint8_t v) { return v != 0; }))
    regions.push_back({"weak texture", weak_});
  const DepthEvaluation stacked = EvaluateDepth(estimates, truths, {}, regions);
  nlohmann::json summary = ToJson(stacked);
  summary["label_metrics"] = {
      {"labels", labels},
      {"bad", bad_},
      {"bad_tolerant", bad_tolerant_},
      {"bad_permille", label_valid_ ? 1000.0 * bad_ / label_valid_ : 0.0},
      {"bad_tolerant_permille", label_valid_ ? 1000.0 * bad_tolerant_ / label_valid_ : 0.0},
      {"bad_permille_of_truth", label_truth_ ? 1000.0 * (bad_ + label_truth_ - label_valid_) / label_truth_ : 0.0}};
  if (total) *total = stacked;
  return summary;
}

}  // namespace v2m::eval
