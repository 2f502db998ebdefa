// The confidence C_0 of a chosen label (dissertation (4.19), spec §8.2 item 6)
// for the pairwise maps of the median mode:
//
//   C_0(x) = [ Σ_{j ≠ j*} exp(−(min(c(x, j*) − c(x, j), 0))² / σ²) ]^(−1)
//
// high for a single sharp minimum, low when several labels are nearly as
// good. We report C_0 / (1 + C_0) = [Σ_{all j} …]^(−1) (the chosen label's own
// term is 1), which keeps the order of C_0 and lies in (0, 1]: 1 for a
// minimum that no other label comes near, 1/n for n equally good labels.
// Labels with cost kMaxCost contribute nothing; σ is in the volume's
// integer cost units (the spec's 0.1 on [0, 1] costs = 0.1 · cost_scale).
#pragma once

#include "v2m/dense/banded_volume.h"

#include <cstdint>
#include <vector>

namespace v2m::dense {

// costs: one curve of `labels` values; j: the chosen label. 0 when the chosen
// cost is kMaxCost.
float PeakConfidence(const std::uint16_t* costs, int labels, int j, double sigma);

// Per pixel of `costs` at label[i] (−1 = none → 0). Throws InvalidArgument
// when the label map has another size or σ ≤ 0.
std::vector<float> PeakConfidenceMap(const CostSource& costs, const std::vector<std::int16_t>& label, double sigma);

}  // namespace v2m::dense
