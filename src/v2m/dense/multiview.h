// The depth map of one reference frame from its subsequence — the simultaneous
// multi-view method of the dissertation (Sec. 4.5.3, Alg. 8.1; spec §8.3),
// end to end:
//
//   1. visible sparse points → depth range [d_min, d_max] (depth_range.h),
//      subsequence (subsequence.h), S labels, inverse-linear depths d_j
//   2. plane-sweep data costs aggregated over the K views (plane_sweep.h;
//      K0 of (4.20) is lowered to 0 when K = 1 or K ≥ single_view_neighbours)
//   3. + the triangulation term E_T of the Delaunay triangulation of the
//      points in I_0 (triangulation_prior.h)
//   4. optimiser: local winner-takes-all, dynamic programming along rows
//      (Alg. 8.2, dp.h) or SGM with 8 / 16 paths (sgm.h) with automatic
//      penalties λ1 = factor · C1^q, λ2 = ratio · λ1 (Sec. 4.5.4)
//   5. sub-pixel step (parabola on the cost curve for WTA / DP; for SGM the
//      equiangular fit on the data costs at the label ± 1), 3 × 3 median (on
//      fractional labels), triangle consistency with γ (counts consistent
//      triangles; snaps them to d_T only with prior_options.snap), confidence
//
// Option label_window: per-pixel label ranges around the triangulation
// (label_ranges.h), evaluated by the sweep and stored banded (banded_volume.h).
//
// Mode kPairwiseMedian (Sec. 4.5.2) runs steps 2–5 once per neighbour with
// that neighbour alone (K pairwise depth maps of the same labels, costs and
// optimiser) and fuses them by the clustered median of median_fusion.h.
//
// Output depth is along the optical axis (DepthMap convention), 0 = none.
#pragma once

#include "v2m/core/depth_map.h"
#include "v2m/dense/depth_range.h"
#include "v2m/dense/median_fusion.h"
#include "v2m/dense/plane_sweep.h"
#include "v2m/dense/subsequence.h"
#include "v2m/dense/triangulation_prior.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace v2m::dense {

enum class MultiViewMethod { kLocal, kDp, kSgm };
MultiViewMethod ParseMultiViewMethod(const std::string& name);  // local | dp | sgm
const char* MultiViewMethodName(MultiViewMethod method);

// kVolume: one cost volume aggregated over all K views by (4.20) (Sec. 4.5.3,
// the default); kPairwiseMedian: K pairwise depth maps fused by the median
// (Sec. 4.5.2).
enum class MultiViewMode { kVolume, kPairwiseMedian };
MultiViewMode ParseMultiViewMode(const std::string& name);  // volume | median (also pairwise_median)
const char* MultiViewModeName(MultiViewMode mode);

// The plane sweep's settings of the multi-view method (they differ from
// PlaneSweepOptions' own defaults): ε_max = 10. Synthetic flight, frames
// 10–50, SGM SAD with the prior and without snapping: textured pixels within
// 1 % 93.69 % (ε_max 15) → 94.16 % (ε_max 10); docs/dense_multiview.md.
PlaneSweepOptions DefaultMultiViewSweep();

// Where SGM's data costs come from. kStored: one plane sweep into a cost
// volume (fast; peak ≈ 2 volumes). kRecomputed: the sweep is rerun band by
// band by each of SGM's two sweeps (sweep_cost_source.h; peak ≈ 1 volume,
// the sweep's CPU time twice). kAuto: kRecomputed when the stored volume
// would exceed MultiViewOptions::recompute_above_mib. The depth map is the
// same whichever is used. Only SGM can recompute; the local and DP methods
// always store.
enum class CostStorage { kStored, kRecomputed, kAuto };
CostStorage ParseCostStorage(const std::string& name);  // stored | recomputed | auto
const char* CostStorageName(CostStorage storage);

struct MultiViewOptions {
  SubsequenceOptions subsequence;
  DepthRangeOptions range;
  std::optional<std::pair<double, double>> depth_range;  // explicit [d_min, d_max]
  // Without sparse points, narrow the optical-axis fallback range by a coarse
  // sweep (depth_range_sweep.h). templeSparseRing: [0.28, 1.14] → about
  // [0.45, 0.70]; neighbour agreement within 1 % and confirmed object pixels
  // in docs/dense_multiview.md.
  bool range_from_sweep = true;
  int labels = 0;                  // S; 0 = longest epipolar segment
  double label_oversampling = 1;
  int max_labels = 256;            // S is clamped to this (with a warning)
  PlaneSweepOptions sweep = DefaultMultiViewSweep();
  // With at least this many neighbours K0 of (4.20) is lowered to 0 (a label
  // seen by a single neighbour is not ∞: occlusions, frame borders); 0 =
  // never (K0 = 1 is still lowered for K = 1). With K0 = 0 fewer agreeing
  // views give a lower cost, which pays with many neighbours and fails with
  // few: flight (K = 6) textured within 1 % 94.16 → 94.89 %; templeSparseRing
  // (K = 1–3) neighbour agreement 66 → 49 % if applied there.
  int single_view_neighbours = 4;
  bool prior = true;
  // Per-pixel label ranges around the triangulation (label_ranges.h): the
  // band of a triangle's vertex labels ± label_window; full range outside the
  // hull and in triangles whose band exceeds label_window_max_share of the
  // labels. 0 = off (every pixel evaluates every label).
  int label_window = 0;
  double label_window_max_share = 0.5;
  // With a label window, DP and SGM get a volume that stores only the
  // ranges (banded_volume.h; same depth maps, less memory). false = a full
  // volume with kMaxCost outside the ranges.
  bool store_ranges_only = true;
  CostStorage cost_storage = CostStorage::kAuto;
  double recompute_above_mib = 1024;  // kAuto's threshold on the stored cost volume
  PriorOptions prior_options;
  MultiViewMethod method = MultiViewMethod::kSgm;
  MultiViewMode mode = MultiViewMode::kVolume;
  MedianFusionOptions fusion;      // kPairwiseMedian only; d_T enters when `prior` is on
  int paths = 8;
  int p1 = 0, p2 = 0;              // 0 = automatic
  // λ1 = lambda_factor · (lambda_quantile quantile of C1), λ2 = lambda_ratio · λ1.
  // Factor 1 (was 2.5) since the SGM sub-pixel step uses the data costs:
  // frames 10–50 of the synthetic flight, SAD, 92.3 % within 1 % vs 90.9 %
  // (0.6: 92.0 %, 0.3: 91.3 %; docs/dense_multiview.md).
  double lambda_factor = 1, lambda_quantile = 0.9, lambda_ratio = 2;
  // Volume mode with at most few_views neighbours: λ1 uses this factor
  // instead (0 = lambda_factor always). The costs aggregated over 1–3 views
  // are noisier and more smoothing pays: templeSparseRing (K = 1–3)
  // neighbour agreement 65.1 % with factor 1, 67.8 % with 2.5; the flight
  // (K = 6) keeps factor 1 (docs/dense_multiview.md).
  int few_views = 3;
  double few_views_lambda_factor = 2.5;
  // The matching window of such a volume (0 = sweep.window always): with
  // 1–3 views a wider window disambiguates. templeSparseRing (K = 1–3),
  // object pixels confirmed by a neighbour within 1 %: 68.2 % with 3 × 3,
  // 75.1 % with 5 × 5, 79.3 % with 7 × 7, 78.1 % with 9 × 9
  // (docs/dense_multiview.md).
  int few_views_window = 7;
  bool subpixel = true;
  // SGM: sub-pixel by the equiangular fit through the data costs at the
  // chosen label ± 1 (false: the parabola through the aggregated sums).
  bool subpixel_from_data = true;
  bool median = true;
  // The frame of win/2 pixels without a full window takes the depth of the
  // nearest pixel that has one (border_fill.h).
  bool fill_border = true;
  // Pixels whose 5 × 5 reference window has a grey-level standard deviation
  // below this get no depth (0 = off). For scenes on a featureless
  // background (Middlebury's black cloth), where any depth matches.
  double min_contrast = 0;
  // SAD only: scale each neighbour by its exposure gain relative to the
  // reference, measured on the sparse points both see (exposure_gain.h).
  // Interior (exposure jitter up to 17 %), frames 12, 45, 88, depth within
  // 5 % floor / walls / objects: 0.26 / 0.17 / 0.62 without, 0.57 / 0.58 /
  // 0.92 with (census 0.40 / 0.26 / 0.90, ZNCC 0.40 / 0.33 / 0.90;
  // docs/dense_multiview.md).
  bool exposure_gain = true;

  void Check() const;  // InvalidArgument naming the field
};

// Whether ComputeDepthMap recomputes the costs (CostStorage) for a
// width × height reference with `labels` labels (S + 1).
bool RecomputesCosts(const MultiViewOptions& options, int width, int height, int labels);

// Every frame of the sequence; images are loaded by the caller.
struct MultiViewInput {
  std::vector<FrameView> frames;
  std::vector<cv::Mat> images;  // CV_8UC3 BGR, one per frame, all of one size
  // Sparse points: positions and ids (sorted by id, matching FrameView::point_ids).
  std::vector<std::uint64_t> point_ids;
  std::vector<Vec3d> points;
};

struct MultiViewResult {
  DepthMap depth;  // with confidence in [0, 1]
  Subsequence subsequence;
  DepthRange range;
  int S = 0;
  int window = 0;  // the matching window used (few_views_window or sweep.window)
  int p1 = 0, p2 = 0;
  int sparse_points = 0;  // points of I_0 used for range and prior
  int triangles = 0, consistent_triangles = 0, corrected_triangles = 0;  // summed over the pairs in kPairwiseMedian
  bool recomputed_costs = false;  // CostStorage: the costs were recomputed, not stored
  double evaluated_share = 1;  // share of the pixel-label pairs the sweep evaluated (label_window)
  int pairwise_maps = 0;                  // kPairwiseMedian: depth maps fused (= K)
  long long snapped_pixels = 0;
  std::size_t volume_bytes = 0, peak_bytes = 0;
  double seconds_sweep = 0, seconds_prior = 0, seconds_optimise = 0, seconds_total = 0;
  // Process CPU time of the same stages (all threads; the machine may be shared).
  double cpu_seconds_sweep = 0, cpu_seconds_prior = 0, cpu_seconds_optimise = 0, cpu_seconds_total = 0;
  std::vector<double> gains;  // exposure_gain: per neighbour, the gain applied
  std::vector<std::string> warnings;
};

// Throws v2m::Error subclasses naming the frame for bad input (no neighbour,
// empty depth range, images of different sizes, ...).
MultiViewResult ComputeDepthMap(const MultiViewInput& input, int reference, const MultiViewOptions& options);

// Peak bytes of ComputeDepthMap for a W × H reference, S + 1 labels, K
// neighbours (docs/dense_multiview.md gives the formula); stored_share: the
// share of the pixel-label pairs inside the label ranges (label_window).
std::size_t MultiViewPeakBytes(int width, int height, int S, int K, const MultiViewOptions& options,
                               double stored_share = 1);

}  // namespace v2m::dense
