// Median fusion of pairwise depth maps (dissertation Sec. 4.5.2; spec §8.2),
// the alternative to the simultaneous multi-view costs of plane_sweep.h.
//
// Every pixel x of the reference has up to K observations d_k(x), one per
// pairwise depth map (I_0, I_k) (0 = none), and optionally the prior's d_T(x).
// The cluster is found by the iterated weighted mean (4.18):
//
//   d̄ = Σ w_k d_k / Σ w_k,   w_k = 1 (valid) initially, then
//   w_k ← w_k · max(|d_k − d̄|, 1e-4·d̄)^(−β),   β = 2, `iterations` times
//
// (d_T enters with the initial weight `prior_weight`). Then
//
//   inliers = {k : |d_k − d̄| < ε·d̄},   d(x) = median(inliers)            (4.17)
//
// (the mean of the two middle values for an even count), accepted when at
// least `min_inliers` of the pairwise observations are inliers (d_T never
// counts towards that: the prior alone cannot confirm a depth). Otherwise
// the pixel stays undefined — the "self-control" of the median method.
// Confidence: the mean pairwise confidence of the inliers times the share of
// the K pairs that are inliers. (The pairwise confidence multiview.cc
// passes: the optimiser's 1 − best / second best, or with peak_confidence
// C_0 (4.19) of the pairwise costs, peak_confidence.h.)
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace v2m::dense {

struct MedianFusionOptions {
  double epsilon = 0.05;   // relative inlier tolerance ε (spec §15 item 18)
  int iterations = 4;      // of (4.18); the thesis uses 3–5
  double beta = 2;         // β of (4.18)
  int min_inliers = 0;     // 0 = max(2, ⌈K/3⌉) (the thesis' "max(K/3)"), capped at K
  double prior_weight = 2; // initial weight of d_T (> 1: the triangle is probably right)
  // Pairwise confidence: true = C_0 (4.19) with σ = confidence_sigma on
  // [0, 1] costs (spec §8.2: 0.1); false = the optimiser's 1 − best / second
  // best (default: on the flight the 50 % most confident fused pixels are
  // 99.7 % within 1 % with it vs 98.3 % with C_0, which also costs 1.35 s
  // CPU a frame with 6 pairs; docs/dense_multiview.md).
  bool peak_confidence = false;
  // With at most this many pairwise maps, a pixel takes the valid pairwise
  // depth of the highest confidence instead of the median (spec §8.2 item 6:
  // "for K ≤ 2 select the match of highest confidence"); its confidence is
  // that one's times the share of the K pairs within ε of it. 0 = off.
  // templeSparseRing (K = 1–3), --mode median: neighbour agreement 58.8 % of
  // 1.71 M checks (density 22.8 %) → 64.4 % of 2.11 M (25.5 %).
  int most_confident_up_to = 2;
  double confidence_sigma = 0.1;

  void Check() const;  // InvalidArgument naming the field
  // The acceptance threshold for K pairwise maps.
  int MinInliers(int K) const;
};

struct FusedDepth {
  std::vector<float> depth;       // 0 = undefined
  std::vector<float> confidence;  // [0, 1], 0 where undefined
  std::vector<std::uint8_t> inliers;
};

// depths[k], confidences[k]: pixel arrays of n values of pairwise map k
// (depth 0 = none); prior: n values of d_T (0 = none) or empty. Runs over
// fixed bands of pixels in parallel; the result does not depend on the
// thread count. Throws InvalidArgument when the arrays differ in size.
FusedDepth FuseMedian(const std::vector<std::vector<float>>& depths, const std::vector<std::vector<float>>& confidences,
                      const std::vector<float>& prior, const MedianFusionOptions& options);

}  // namespace v2m::dense
