// Automatic smoothness penalties from the data costs (dissertation Sec. 4.5.4,
// Table 6.8; spec §8.4).
//
// After the local (winner-takes-all) decision j(x) = argmin_j c(x, j):
//
//   C1(x) = |c(x, j) − c(x, j+1)| + |c(x, j) − c(x, j−1)|          (4.26)
//   C2(x) = (1/(D−1)) Σ_{j' ≠ j} |c(x, j) − c(x, j')|             (4.27)
//
// C1 says how much the chosen label beats its neighbours (how easily λ1 can
// over-smooth the pixel), C2 the same against all labels. The rule:
//
//   λ1 = factor · C^q   (C = C1 or C2, q-quantile over the sampled pixels)
//   λ2 = ratio · λ1
//
// λ2 may come out larger than the cost range; SGM's 16-bit arithmetic then
// needs the costs scaled down until λ2 ≤ 2047 (Sec. 4.5.3), which
// MatchRectified does (StereoCostOptions::max_cost).
//
// The thesis recommends λ1 ≈ 2.5·C1^0.9 or ≈ 1.5·C2^0.9 and λ2/λ1 = 2; our
// default (docs/dense.md explains the measurements behind it) is below.
// Pixels whose winner is the first or the last label, and pixels of the left
// border strip x < D − 1 (out-of-frame labels), are left out of the quantiles.
// The statistics are gathered on bands of rows (sample_rows of every
// sample_period rows), which is enough for a quantile and costs a fraction of
// a full cost pass.
#pragma once

#include "v2m/dense/cost_volume.h"

#include <string>

namespace v2m::dense {

struct AutoPenaltyOptions {
  enum class Statistic { kC1, kC2 };
  Statistic statistic = Statistic::kC1;
  double quantile = 0.9;
  // λ1 = factor · C^q, λ2 = ratio · λ1. The thesis' 2.5 and 2 put λ1 above
  // the whole range of our census costs; 1 and 4 were better on both Cones
  // and Aloe (docs/dense.md, "Penalties").
  double factor = 1;
  double ratio = 4;
  int sample_rows = 8;
  int sample_period = 64;

  void Check() const;
};

struct Penalties {
  // The rule's λ1, λ2 in the cost units of the sampled source, not clamped.
  double lambda1 = 0, lambda2 = 0;
  // The same clamped to 1 ≤ p1 ≤ p2 ≤ 2047.
  int p1 = 0, p2 = 0;
  double c1_quantile = 0, c2_quantile = 0;  // C1^q, C2^q in cost units
  long long samples = 0;
};

// Throws InvalidArgument if no pixel can be sampled (image narrower than D + 1).
Penalties AutoPenalties(const CostSource& costs, const AutoPenaltyOptions& options = {});

}  // namespace v2m::dense
