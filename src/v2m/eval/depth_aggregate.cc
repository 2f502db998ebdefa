#include "v2m/eval/depth_aggregate.h"

namespace v2m::eval {

void DepthAggregate::Add(const DepthMap& estimate, const DepthMap& truth, const DepthEvaluation& e,
                         const std::vector<DepthRegion>& regions) {
  ++frames_;
  if (e.all.has_label_metrics) {
    bad_ += e.all.bad;
    bad_tolerant_ += e.all.bad_tolerant;
    label_valid_ += e.all.valid_pixels;
    label_truth_ += e.all.truth_pixels;
  }
  all_.Add(estimate, truth);
  if (!regions.empty()) {
    any_weak_ = true;
    weak_.Add(estimate, truth, &regions[0].mask);
  }
}

nlohmann::json DepthAggregate::Summary(int labels, DepthEvaluation* total) const {
  DepthEvaluation stacked;
  stacked.all = all_.Finish();
  if (any_weak_) stacked.regions.emplace_back("weak texture", weak_.Finish());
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
