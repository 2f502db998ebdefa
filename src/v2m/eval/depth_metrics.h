// Depth maps against ground-truth depth maps of the same camera.
//
// Pixels: a pixel has ground truth when the truth is finite and > 0, an
// estimate when the estimate is finite and > 0 (0 = unknown, DepthMap's
// convention). "Valid" pixels have both. Every statistic is over the
// evaluated pixels: those with ground truth inside the region (the whole
// image, or a mask).
//
//   relative error    ε(x) = |d(x) − d_gt(x)| / d_gt(x)      (dissertation Sec. 6.3,
//                      spec/dense-matching.md §13.3); absolute error |d − d_gt|
//   ε-bad             x ∈ B_rel ⇔ ε(x) > relative_bad_threshold (0.05 in the dissertation)
//   ε_B               Σ_{x ∈ B_rel} ε(x) / #valid ("average error per pixel", §13.3 [E])
//   label error       e(x) = |j(d(x)) − j(d_gt(x))| with the inverse-linear labels
//                      j(d) of InverseDepthLabels (Sec. 4.5.3)
//   label error, 3×3  e₃(x) = min_{v ∈ {−1,0,1}²} |j(d(x)) − j(d_gt(x + v))| over the
//                      neighbours that have ground truth (eq. (6.1), "with correction
//                      for rounding errors")
//   N_B               #{x valid : e(x) > label_threshold} (or ≥ with threshold_inclusive),
//                      reported as a count and in per mille (‰) of the valid pixels and of
//                      the ground-truth pixels (a missing estimate counted as bad)
//   density           #valid / #ground-truth pixels; coverage = #estimated / #region pixels
//
// docs/evaluation.md gives each definition with its source.
#pragma once

#include "v2m/core/depth_map.h"
#include "v2m/core/projection.h"
#include "v2m/eval/stats.h"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace v2m::eval {

struct DepthEvalOptions {
  // Depth labels for N_B; without them the label metrics are not computed.
  std::optional<InverseDepthLabels> labels;
  double label_threshold = 1.0;
  // false: bad ⇔ e > threshold (the "label error > 1", Middlebury's
  // convention); true: bad ⇔ e ≥ threshold (eq. (6.1) as printed).
  bool threshold_inclusive = false;
  // The dissertation's relative criterion for Gottesaue / Infrared.
  double relative_bad_threshold = 0.05;
  // Fractions of pixels with ε ≤ each of these.
  std::vector<double> relative_tolerances = {0.005, 0.01, 0.02, 0.05};

  // Throws InvalidArgument for a negative or non-finite threshold.
  void Check() const;
};

// A named region of the image: mask[y·width + x] != 0 marks the pixels in it
// (e.g. the weakly textured roofs of a synthetic scene).
struct DepthRegion {
  std::string name;
  std::vector<std::uint8_t> mask;
};

struct FractionWithin {
  double tolerance = 0;
  double of_valid = 0;  // #valid with ε ≤ tolerance / #valid
  double of_truth = 0;  // same / #ground-truth pixels (missing counted as outside)
};

struct DepthStats {
  std::int64_t region_pixels = 0;  // pixels in the region
  std::int64_t truth_pixels = 0;   // with ground truth
  std::int64_t estimated_pixels = 0;  // with an estimate (with or without ground truth)
  std::int64_t valid_pixels = 0;   // with both
  double density = 0;    // valid / truth
  double coverage = 0;   // estimated / region

  Summary relative_error;  // ε over the valid pixels (mean, rms = RMSE, median, p90, max)
  Summary absolute_error;  // |d − d_gt| over the valid pixels, scene units
  std::vector<FractionWithin> within;

  std::int64_t relative_bad = 0;       // #B_rel
  double relative_bad_permille = 0;    // of the valid pixels
  double eps_b = 0;                    // ε_B

  bool has_label_metrics = false;
  Summary label_error;             // e over the valid pixels
  std::int64_t bad = 0;            // N_B without tolerance
  std::int64_t bad_tolerant = 0;   // N_B with the 3×3 tolerance
  double bad_permille = 0;             // of the valid pixels
  double bad_tolerant_permille = 0;
  double bad_permille_of_truth = 0;    // (bad + missing) / truth pixels
  double bad_tolerant_permille_of_truth = 0;
  double label_eps_b = 0;          // Σ_{e > threshold} e / #valid
};

struct DepthEvaluation {
  DepthStats all;
  std::vector<std::pair<std::string, DepthStats>> regions;
};

// Throws InvalidArgument when the sizes of the maps or masks differ or a map is empty.
DepthEvaluation EvaluateDepth(const DepthMap& estimate, const DepthMap& truth,
                              const DepthEvalOptions& options = {},
                              const std::vector<DepthRegion>& regions = {});

namespace depth_internal {
// The counts and sums of DepthStats, pixel by pixel: shared by the exact
// per-map statistics and the pooled ones.
struct DepthCounts {
  explicit DepthCounts(const DepthEvalOptions& options);
  // Counts pixel (estimate d, truth g); when it is valid returns true and
  // gives its errors.
  bool Add(float d, float g, bool tolerant_bad, double* relative = nullptr, double* absolute = nullptr);
  void Into(DepthStats* stats) const;  // every field but the three Summary ones

  DepthEvalOptions o;
  std::int64_t region = 0, truth = 0, estimated = 0, valid = 0, relative_bad = 0, bad = 0, bad_tolerant = 0;
  std::vector<std::int64_t> within;
  double eps_b = 0, label_eps_b = 0;
};
}  // namespace depth_internal

// The DepthStats of many depth maps taken as one, in memory that does not grow
// with their number (the run's report over thousands of frames): counts,
// fractions, means and maxima exact, summed in the order of the calls and of
// the pixels; median and p90 within SummaryAccumulator's 0.14 %. No label
// metrics (their labels are per frame: the caller sums the frames' counts).
class PooledDepthStats {
 public:
  explicit PooledDepthStats(DepthEvalOptions options = {});
  // `mask` (width × height, non-zero = in the region) or the whole map.
  // Throws InvalidArgument when the sizes differ.
  void Add(const DepthMap& estimate, const DepthMap& truth, const std::vector<std::uint8_t>* mask = nullptr);
  DepthStats Finish() const;

 private:
  depth_internal::DepthCounts counts_;
  SummaryAccumulator relative_, absolute_;
};

nlohmann::json ToJson(const DepthStats& stats);
nlohmann::json ToJson(const DepthEvaluation& evaluation);

}  // namespace v2m::eval
