// Multi-view data costs of a reference frame by a plane sweep (dissertation
// Alg. 8.1, Sec. 4.5.3; spec §8.3.2–8.3.3).
//
// For every depth label d_j and neighbour k the fronto-parallel plane at depth
// d_j of the reference induces the homography
//
//   G_kj = H_0k + e_k · [0 0 1] / d_j          (from (4.3): x̌_k ≃ H_0k x̌ + e_k / d)
//
// which maps every reference pixel into I_k. The neighbour is sampled there
// (bilinear interpolation, opt.i; or rounding), compared with the reference
// pixel by pixel, and the comparisons are summed over a win × win window by
// running box filters (horizontal, then vertical), so that the work per pixel
// and label does not grow with the window. Costs, each normalised to [0, 1]:
//
//   sad     (1/(w·ε_max)) Σ_ω min(|I_0 − I_k|, ε_max)                 (2.4)
//   zncc    (1 − ZNCC)/2 over the window; 0.5 where a window is flat   (2.6)
//   census  Hamming distance of the 5 × 5 census codes of I_0 and I_k
//           (nearest sample), summed over the window, / (24·w)
//
// A window touching a sample outside I_k (or behind camera k) gives c_k = ∞.
// The K view costs of a label are combined by the rule (4.20)
// (view_aggregation.h). The result is stored as integers:
//
//   cost = min(round(E · cost_scale) + offset, kMaxCost − 1),  ∞ → kMaxCost
//
// `offset` leaves room below for the negative triangulation term E_T
// (triangulation_prior.h). Pixels closer than win/2 to the reference border
// get kMaxCost for every label (no full window).
//
// The sweep runs over fixed bands of rows in parallel; the result does not
// depend on the thread count.
#pragma once

#include "v2m/core/projection.h"
#include "v2m/dense/cost_volume.h"
#include "v2m/dense/banded_volume.h"
#include "v2m/dense/label_ranges.h"
#include "v2m/dense/view_aggregation.h"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace v2m::dense {

enum class SweepCost { kSad, kZncc, kCensus };
// "sad", "zncc" (also "ncc"), "census"; InvalidArgument otherwise.
SweepCost ParseSweepCost(const std::string& name);
const char* SweepCostName(SweepCost cost);

struct PlaneSweepOptions {
  SweepCost cost = SweepCost::kSad;
  int window = 3;                 // odd, 1 … 9
  // ε_max in grey levels (thesis: 15 or 40). 15: on the synthetic urban
  // flight 90.9 % within 1 % vs 88.7 % with 40 (frames 10, 30; docs/dense_multiview.md).
  double sad_truncation = 15;
  bool bilinear = true;           // opt.i
  ViewAggregation aggregation;
  int cost_scale = 1024;          // integer value of a normalised cost of 1
  int offset = 0;

  void Check() const;  // InvalidArgument naming the field
};

// A neighbour: 8-bit grey image and the transfer from the reference into it.
struct SweepView {
  cv::Mat grey;  // CV_8UC1
  ViewTransfer transfer;
};

// reference: CV_8UC1. ranges (optional, label_ranges.h): pixel x is evaluated
// for labels lo(x) … hi(x) only and gets kMaxCost for the others; the costs
// it does get equal those of a sweep without ranges. Throws InvalidArgument
// for empty or non-8-bit images, no views, ranges of another size, or bad
// options.
CostVolume PlaneSweep(const cv::Mat& reference, const std::vector<SweepView>& views,
                      const InverseDepthLabels& labels, const PlaneSweepOptions& options,
                      const LabelRanges* ranges = nullptr);

// The same sweep into a volume that stores only the ranges (banded_volume.h):
// its rows equal PlaneSweep(…, &ranges)'s.
BandedCostVolume PlaneSweepBanded(const cv::Mat& reference, const std::vector<SweepView>& views,
                                  const InverseDepthLabels& labels, const PlaneSweepOptions& options,
                                  const LabelRanges& ranges);

// The same sweep one band of kRowBand rows at a time (band b holds rows
// b·kRowBand … min(H, (b + 1)·kRowBand) − 1), for cost sources that recompute
// their rows instead of storing the volume (sweep_cost_source.h). Each band
// equals the same rows of PlaneSweep(…, ranges). Compute() is const and may
// run concurrently on different buffers. The inputs must outlive the object.
class PlaneSweepBands {
 public:
  // Throws InvalidArgument as PlaneSweep does.
  PlaneSweepBands(const cv::Mat& reference, const std::vector<SweepView>& views, const InverseDepthLabels& labels,
                  const PlaneSweepOptions& options, const LabelRanges* ranges = nullptr);
  ~PlaneSweepBands();
  PlaneSweepBands(const PlaneSweepBands&) = delete;
  PlaneSweepBands& operator=(const PlaneSweepBands&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  int labels() const { return labels_; }
  int bands() const { return (height_ + kRowBand - 1) / kRowBand; }
  // rows: a W × (≥ kRowBand) × labels volume; its row i receives image row
  // b·kRowBand + i.
  void Compute(int band, CostVolume& rows) const;

 private:
  struct Impl;
  int width_, height_, labels_;
  std::unique_ptr<Impl> impl_;
};

// G_kj of the file comment (row-major 3 × 3).
Mat3d SweepHomography(const ViewTransfer& transfer, double depth);

}  // namespace v2m::dense
