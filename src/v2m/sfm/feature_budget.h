// The per-image feature budget of every bundle adjustment in steps 1–3 of
// spec §A.3 (item 4): at most n0 = 500 observations per image, chosen so that
// no image is starved.
//
// The points are visited in a random order (seeded); a point is dropped from
// the BA only if every image observing it has more than n0 selected
// observations, so an image never falls below min(n0, its original count).
// One pass; an image can stay above n0 when each of its remaining points is
// also seen by an image that is at or below n0 (then no point can go without
// starving someone) — the paper's "keeps a good point distribution".
#pragma once

#include "v2m/sfm/reconstruction.h"

#include <cstdint>
#include <map>
#include <vector>

namespace v2m::sfm {

struct FeatureBudgetOptions {
  int max_per_image = 500;  // n0; 0 = no budget (every point selected)
  std::uint64_t seed = 0;
  void Check() const;  // throws InvalidArgument for a negative budget
};

// The ids of the selected points, in increasing order. Only observations in
// frames of `reconstruction.poses` count; points without any are not selected.
std::vector<int> SelectPointsWithinBudget(const Reconstruction& reconstruction,
                                          const FeatureBudgetOptions& options);
// The same among `candidates` (ids of reconstruction.points) only.
std::vector<int> SelectPointsWithinBudget(const Reconstruction& reconstruction, const FeatureBudgetOptions& options,
                                          const std::vector<int>& candidates);

// Frame → number of observations of the given points (registered frames only).
std::map<int, int> ObservationsPerFrame(const Reconstruction& reconstruction, const std::vector<int>& point_ids);

}  // namespace v2m::sfm
