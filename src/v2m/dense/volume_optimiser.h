// Optimisers on a stored multi-view cost volume (the matrix 𝒜 of the
// dissertation, Sec. 4.5.3): winner-takes-all, dynamic programming along rows
// (dp.h) and SGM (sgm.h, through a VolumeCostSource), with the automatic
// penalties of Sec. 4.5.4 and the sub-pixel parabola.
//
// Costs equal to kMaxCost mean "no view agrees" (∞ in (4.20)); a pixel whose
// chosen label has that cost gets no depth.
#pragma once

#include "v2m/dense/banded_volume.h"
#include "v2m/dense/cost_volume.h"

#include <cstdint>
#include <vector>

namespace v2m::dense {

struct LabelMap {
  int width = 0, height = 0;
  std::vector<std::int16_t> label;  // −1 = none
  std::vector<float> fractional;    // sub-pixel label (= label without refinement)
  std::vector<float> confidence;    // 1 − best / second best (|j − j*| > 1) of the cost curve
};

// argmin_j per pixel (ties: smallest j).
LabelMap WinnerTakesAll(const CostVolume& volume, bool subpixel);
LabelMap WinnerTakesAll(const StoredCosts& costs, bool subpixel);

// Automatic penalties from the winner-takes-all labels of `volume`:
// λ1 = factor · C1^q, λ2 = ratio · λ1 (4.26), clamped to 1 ≤ p1 ≤ p2 ≤ 2047.
// Unlike penalties.h (binocular) every pixel may be sampled: the multi-view
// volume has no out-of-frame strip; pixels whose winner is an end label, or
// whose neighbouring labels are ∞, are left out. Falls back to p1 = 8,
// p2 = 16 (logged) when no pixel qualifies.
struct VolumePenalties {
  int p1 = 0, p2 = 0;
  double c1_quantile = 0;
  long long samples = 0;
};
VolumePenalties AutoVolumePenalties(const CostVolume& volume, const LabelMap& wta, double factor, double quantile,
                                    double ratio);
VolumePenalties AutoVolumePenalties(const StoredCosts& costs, const LabelMap& wta, double factor, double quantile,
                                    double ratio);

LabelMap OptimiseDp(const CostVolume& volume, int p1, int p2, bool subpixel);
LabelMap OptimiseSgm(const CostVolume& volume, int paths, int p1, int p2, bool subpixel);
// The same on any stored costs (a full or a banded volume, banded_volume.h).
LabelMap OptimiseDp(const StoredCosts& costs, int p1, int p2, bool subpixel);
// subpixel_from_data: instead of the parabola through the aggregated sums
// (whose λ1 kinks pull the offset towards whole labels), the equiangular (V)
// fit through the data costs (with E_T) at the SGM label ± 1 — the model of
// L1-like costs (truncated SAD, census). On the synthetic flight, frames 10,
// 30, 50: textured pixels within 1 % 90.86 → 91.31 % (parabola on the data
// costs) → 91.66 % (V fit), N_B 111 → 102 ‰ (docs/dense_multiview.md).
// SGM needs only a CostSource: its sink receives each row's data costs, so
// the source may recompute its rows instead of storing them.
LabelMap OptimiseSgm(const CostSource& costs, int paths, int p1, int p2, bool subpixel,
                     bool subpixel_from_data = false);

}  // namespace v2m::dense
