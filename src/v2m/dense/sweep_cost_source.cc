#include "v2m/dense/sweep_cost_source.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <algorithm>
#include <cstring>

namespace v2m::dense {

namespace {

class SweepRowReader : public CostRowReader {
 public:
  SweepRowReader(const SweepCostSource& source, int y0, int y1, bool top_down)
      : source_(source),
        rows_(source.width(), std::min(kRowBand, source.height()), source.labels()),
        y_(top_down ? y0 : y1 - 1),
        step_(top_down ? 1 : -1) {}

  const std::uint16_t* Next() override {
    const int band = y_ / kRowBand;
    if (band != band_) {
      source_.ComputeBand(band, rows_);
      band_ = band;
    }
    const std::uint16_t* row = rows_.row(y_ - band * kRowBand);
    y_ += step_;
    return row;
  }

 private:
  const SweepCostSource& source_;
  CostVolume rows_;
  int band_ = -1;
  int y_, step_;
};

}  // namespace

SweepCostSource::SweepCostSource(const PlaneSweepBands& bands, const InverseDepthLabels& labels,
                                 const Triangulation* tri, const PriorOptions& prior)
    : bands_(bands), depth_labels_(labels), tri_(tri), prior_(prior) {
  if (labels.count() != bands.labels()) throw InvalidArgument("sweep cost source: labels differ from the sweep's");
  if (tri && !tri->triangles.empty() && (tri->width != bands.width() || tri->height != bands.height()))
    throw InvalidArgument("sweep cost source: triangulation and sweep differ in size");
}

std::unique_ptr<CostRowReader> SweepCostSource::Rows(int y0, int y1, bool top_down) const {
  if (y0 < 0 || y1 > height() || y0 >= y1) throw InvalidArgument("sweep cost source: bad row range");
  return std::make_unique<SweepRowReader>(*this, y0, y1, top_down);
}

void SweepCostSource::ComputeBand(int band, CostVolume& rows) const {
  bands_.Compute(band, rows);
  if (!tri_) return;
  const int y0 = band * kRowBand;
  AddPriorTermRows(*tri_, prior_, depth_labels_, y0, std::min(height(), y0 + kRowBand), rows);
}

std::size_t SweepCostSource::ReaderBytes() const {
  return static_cast<std::size_t>(width()) * std::min(kRowBand, height()) * stride() * sizeof(std::uint16_t);
}

namespace {

// Rows of the sampled bands of an image of `height` rows.
std::vector<int> SampledRows(int height, int every) {
  if (every < 1) throw InvalidArgument("band sample: every must be ≥ 1");
  std::vector<int> rows;
  for (int y0 = 0; y0 < height; y0 += every * kRowBand)
    for (int y = y0; y < std::min(height, y0 + kRowBand); ++y) rows.push_back(y);
  return rows;
}

// Reads the sampled rows one at a time through readers of the underlying
// costs, reopened where the sample skips rows.
class SampledRowReader : public CostRowReader {
 public:
  SampledRowReader(const StoredCosts& costs, const std::vector<int>& rows, int y0, int y1, bool top_down)
      : costs_(costs), rows_(rows), i_(top_down ? y0 : y1 - 1), step_(top_down ? 1 : -1) {}

  const std::uint16_t* Next() override {
    const int y = rows_[static_cast<std::size_t>(i_)];
    if (!reader_ || y != next_) {
      // The run of consecutive rows that starts (or ends) at y.
      int a = i_, b = i_;
      const int n = static_cast<int>(rows_.size());
      if (step_ > 0)
        while (b + 1 < n && rows_[b + 1] == rows_[b] + 1) ++b;
      else
        while (a > 0 && rows_[a - 1] == rows_[a] - 1) --a;
      reader_ = costs_.Rows(rows_[a], rows_[b] + 1, step_ > 0);
    }
    next_ = y + step_;
    i_ += step_;
    return reader_->Next();
  }

 private:
  const StoredCosts& costs_;
  const std::vector<int>& rows_;
  std::unique_ptr<CostRowReader> reader_;
  int next_ = -1;
  int i_, step_;
};

}  // namespace

SampledBands::SampledBands(const StoredCosts& costs, int every)
    : costs_(costs), rows_(SampledRows(costs.height(), every)) {}

std::unique_ptr<CostRowReader> SampledBands::Rows(int y0, int y1, bool top_down) const {
  if (y0 < 0 || y1 > height() || y0 >= y1) throw InvalidArgument("band sample: bad row range");
  return std::make_unique<SampledRowReader>(costs_, rows_, y0, y1, top_down);
}

CostVolume SampleBands(const SweepCostSource& source, int every) {
  // The bands whose first rows SampledRows picks (one definition of the sample).
  const std::vector<int> rows = SampledRows(source.height(), every);
  std::vector<int> picked;
  for (int y : rows)
    if (y % kRowBand == 0) picked.push_back(y / kRowBand);
  CostVolume stack(source.width(), static_cast<int>(rows.size()), source.labels());
  const std::size_t row_elems = static_cast<std::size_t>(source.width()) * stack.stride();
  ParallelFor(0, static_cast<std::int64_t>(picked.size()), [&](std::int64_t i0, std::int64_t i1) {
    CostVolume band(source.width(), std::min(kRowBand, source.height()), source.labels());
    for (std::int64_t i = i0; i < i1; ++i) {
      const int b = picked[static_cast<std::size_t>(i)];
      source.ComputeBand(b, band);
      const int n = std::min(kRowBand, source.height() - b * kRowBand);
      // Bands before b are full except possibly the last one, which is last.
      const int out_row = static_cast<int>(i) * kRowBand;
      std::memcpy(stack.row(out_row), band.row(0), row_elems * n * sizeof(std::uint16_t));
    }
  });
  return stack;
}

}  // namespace v2m::dense
