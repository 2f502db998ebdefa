// Multi-view data costs recomputed on demand instead of stored: the low-memory
// way of feeding SGM (MultiViewOptions::cost_storage).
//
// SGM reads every row of the data costs twice, once in each of its two
// concurrent sweeps (sgm.h). With a stored cost volume the peak is two
// volumes (the costs and SGM's aggregated sums, ≈ 2 · W·H·S·2 bytes). This
// source keeps no volume: each reader recomputes the plane sweep (and adds
// the triangulation term E_T) one band of kRowBand rows at a time when it
// reaches the band, so the peak is SGM's volume plus one band per reader —
// at the price of running the sweep twice (once per SGM sweep, on its own
// thread). The rows equal those of PlaneSweep + AddPriorTerm exactly, so SGM
// gives the same depth map either way.
#pragma once

#include "v2m/dense/banded_volume.h"
#include "v2m/dense/cost_volume.h"
#include "v2m/dense/plane_sweep.h"
#include "v2m/dense/triangulation_prior.h"

#include <cstddef>
#include <memory>
#include <vector>

namespace v2m::dense {

class SweepCostSource : public CostSource {
 public:
  // tri: the triangulation whose E_T is added (nullptr: none). Every argument
  // must outlive the source.
  SweepCostSource(const PlaneSweepBands& bands, const InverseDepthLabels& labels, const Triangulation* tri,
                  const PriorOptions& prior);

  int width() const override { return bands_.width(); }
  int height() const override { return bands_.height(); }
  int labels() const override { return bands_.labels(); }
  std::unique_ptr<CostRowReader> Rows(int y0, int y1, bool top_down) const override;

  // Band b's rows (sweep + E_T) into rows 0 … of `rows` (W × ≥ kRowBand).
  void ComputeBand(int band, CostVolume& rows) const;
  int bands() const { return bands_.bands(); }
  // Memory one reader holds (its band buffer).
  std::size_t ReaderBytes() const;

 private:
  const PlaneSweepBands& bands_;
  const InverseDepthLabels& depth_labels_;
  const Triangulation* tri_;
  const PriorOptions& prior_;
};

// The automatic penalties (Sec. 4.5.4) need the winner-takes-all labels of
// the costs before SGM starts; with recomputed costs a full pass would be a
// third sweep. Both storages therefore estimate them on the same sample: the
// rows of every `every`-th band (bands 0, every, 2·every, …), so the choice
// of storage never changes the depth map.
//
// The sampled rows of stored costs, as stored costs (not owned).
class SampledBands : public StoredCosts {
 public:
  SampledBands(const StoredCosts& costs, int every);
  int width() const override { return costs_.width(); }
  int height() const override { return static_cast<int>(rows_.size()); }
  int labels() const override { return costs_.labels(); }
  std::unique_ptr<CostRowReader> Rows(int y0, int y1, bool top_down) const override;
  std::uint16_t at(int x, int y, int label) const override { return costs_.at(x, rows_.at(y), label); }

 private:
  const StoredCosts& costs_;
  std::vector<int> rows_;  // sample row → row of `costs`
};

// The same rows of a recomputing source, computed (in parallel; the result
// does not depend on the thread count) and stacked into one volume.
CostVolume SampleBands(const SweepCostSource& source, int every);

}  // namespace v2m::dense
