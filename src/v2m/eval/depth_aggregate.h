// The figures of a sequence of depth maps taken as one, as `video2mesh eval`
// and the run's report give them: the pixels of all frames pooled
// (PooledDepthStats, in memory that does not grow with the number of frames:
// the quantiles within 0.14 %, everything else exact), the weak-texture
// region pooled alike, and N_B summed over the frames' own counts (its labels
// are per frame, over each frame's ground-truth depth range).
#pragma once

#include "v2m/core/depth_map.h"
#include "v2m/eval/depth_metrics.h"

#include <nlohmann/json.hpp>

#include <cstdint>

namespace v2m::eval {

class DepthAggregate {
 public:
  // `evaluation` is EvaluateDepth(estimate, truth, ..., regions) of the frame;
  // `regions` its weak-texture region (WeakTextureRegion) or none.
  void Add(const DepthMap& estimate, const DepthMap& truth, const DepthEvaluation& evaluation,
           const std::vector<DepthRegion>& regions);
  bool empty() const { return frames_ == 0; }

  // ToJson of the stacked evaluation plus "label_metrics" (the summed N_B, for
  // `labels` labels per frame). The stacked evaluation itself into `total`.
  nlohmann::json Summary(int labels, DepthEvaluation* total = nullptr) const;

 private:
  int frames_ = 0;
  bool any_weak_ = false;
  PooledDepthStats all_, weak_;
  std::int64_t bad_ = 0, bad_tolerant_ = 0, label_valid_ = 0, label_truth_ = 0;
};

}  // namespace v2m::eval
