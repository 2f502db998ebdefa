// A multi-view cost volume that stores only each pixel's label range
// (label_ranges.h): pixel x keeps the costs of labels lo(x) … hi(x); every
// other label reads as kMaxCost, exactly what the plane sweep writes there.
// With a label window of a few labels around the triangulation the volume
// shrinks to the evaluated share (≈ 25 % on the synthetic flight with
// w = 8), which is what brings the SGM peak (SGM's own aggregated volume +
// the cost volume) near one full volume.
//
// As a CostSource it expands rows to the full label stride (W × stride
// uint16, padding lanes kMaxCost), so the optimisers see the same rows as
// from a full volume.
#pragma once

#include "v2m/dense/cost_volume.h"
#include "v2m/dense/label_ranges.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace v2m::dense {

// Stored costs: rows by readers (CostSource) and single costs by at().
class StoredCosts : public CostSource {
 public:
  virtual std::uint16_t at(int x, int y, int label) const = 0;
};

// A full CostVolume (not owned).
class FullVolumeCosts : public StoredCosts {
 public:
  explicit FullVolumeCosts(const CostVolume& volume) : volume_(volume), source_(volume) {}
  int width() const override { return volume_.width(); }
  int height() const override { return volume_.height(); }
  int labels() const override { return volume_.labels(); }
  std::unique_ptr<CostRowReader> Rows(int y0, int y1, bool top_down) const override {
    return source_.Rows(y0, y1, top_down);
  }
  std::uint16_t at(int x, int y, int label) const override { return volume_.at(x, y, label); }

 private:
  const CostVolume& volume_;
  VolumeCostSource source_;
};

class BandedCostVolume : public StoredCosts {
 public:
  // All stored costs kMaxCost. Throws InvalidArgument when a range leaves
  // 0 … labels − 1 or is empty.
  BandedCostVolume(LabelRanges ranges, int labels);

  int width() const override { return ranges_.width; }
  int height() const override { return ranges_.height; }
  int labels() const override { return labels_; }
  std::unique_ptr<CostRowReader> Rows(int y0, int y1, bool top_down) const override;
  std::uint16_t at(int x, int y, int label) const override {
    const std::size_t p = Index(x, y);
    return label >= ranges_.lo[p] && label <= ranges_.hi[p] ? data_[offset_[p] + (label - ranges_.lo[p])]
                                                            : static_cast<std::uint16_t>(kMaxCost);
  }
  // The stored cost of label j at (x, y); j must be inside the pixel's range.
  std::uint16_t& cost(int x, int y, int label) {
    const std::size_t p = Index(x, y);
    return data_[offset_[p] + (label - ranges_.lo[p])];
  }
  bool stored(int x, int y, int label) const {
    const std::size_t p = Index(x, y);
    return label >= ranges_.lo[p] && label <= ranges_.hi[p];
  }
  const LabelRanges& ranges() const { return ranges_; }
  // The stored costs of (x, y): labels lo … hi, contiguous.
  const std::uint16_t* stored_costs(int x, int y) const { return data_.data() + offset_[Index(x, y)]; }
  std::size_t bytes() const;  // costs + offsets + ranges

 private:
  std::size_t Index(int x, int y) const { return static_cast<std::size_t>(y) * ranges_.width + x; }
  LabelRanges ranges_;
  int labels_ = 0;
  std::vector<std::size_t> offset_;  // first stored cost of each pixel
  AlignedArray<std::uint16_t> data_;
};

// Bytes of a BandedCostVolume for these ranges.
std::size_t BandedVolumeBytes(const LabelRanges& ranges);

}  // namespace v2m::dense
