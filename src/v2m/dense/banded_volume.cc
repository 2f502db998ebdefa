#include "v2m/dense/banded_volume.h"

#include "v2m/core/error.h"

#include <algorithm>
#include <cstring>

namespace v2m::dense {

namespace {

std::size_t StoredCount(const LabelRanges& r) {
  std::size_t n = 0;
  for (std::size_t p = 0; p < r.lo.size(); ++p) n += static_cast<std::size_t>(std::max(0, r.hi[p] - r.lo[p] + 1));
  return n;
}

class BandedRowReader : public CostRowReader {
 public:
  BandedRowReader(const BandedCostVolume& v, int y0, int y1, bool top_down)
      : v_(v), y_(top_down ? y0 : y1 - 1), step_(top_down ? 1 : -1),
        row_(static_cast<std::size_t>(v.width()) * v.stride()) {}
  const std::uint16_t* Next() override {
    std::fill(row_.begin(), row_.end(), static_cast<std::uint16_t>(kMaxCost));
    const int W = v_.width(), S = v_.stride();
    const LabelRanges& r = v_.ranges();
    for (int x = 0; x < W; ++x) {
      const std::size_t p = static_cast<std::size_t>(y_) * W + x;
      std::uint16_t* out = row_.data() + static_cast<std::size_t>(x) * S;
      std::memcpy(out + r.lo[p], v_.stored_costs(x, y_), static_cast<std::size_t>(r.hi[p] - r.lo[p] + 1) * 2);
    }
    y_ += step_;
    return row_.data();
  }

 private:
  const BandedCostVolume& v_;
  int y_, step_;
  std::vector<std::uint16_t> row_;
};

}  // namespace

BandedCostVolume::BandedCostVolume(LabelRanges ranges, int labels) : ranges_(std::move(ranges)), labels_(labels) {
  const std::size_t n = static_cast<std::size_t>(ranges_.width) * ranges_.height;
  if (ranges_.width <= 0 || ranges_.height <= 0 || ranges_.lo.size() != n || ranges_.hi.size() != n || labels < 1)
    throw InvalidArgument("banded cost volume: bad size or label count");
  offset_.resize(n);
  std::size_t total = 0;
  for (std::size_t p = 0; p < n; ++p) {
    if (ranges_.lo[p] < 0 || ranges_.hi[p] >= labels || ranges_.hi[p] < ranges_.lo[p])
      throw InvalidArgument("banded cost volume: a label range leaves 0 … " + std::to_string(labels - 1));
    offset_[p] = total;
    total += static_cast<std::size_t>(ranges_.hi[p] - ranges_.lo[p] + 1);
  }
  data_.Reset(total);
  data_.Fill(static_cast<std::uint16_t>(kMaxCost));
}

std::unique_ptr<CostRowReader> BandedCostVolume::Rows(int y0, int y1, bool top_down) const {
  return std::make_unique<BandedRowReader>(*this, y0, y1, top_down);
}

std::size_t BandedCostVolume::bytes() const { return BandedVolumeBytes(ranges_); }

std::size_t BandedVolumeBytes(const LabelRanges& ranges) {
  return StoredCount(ranges) * sizeof(std::uint16_t) + ranges.lo.size() * (sizeof(std::size_t) + 2 * sizeof(std::int16_t));
}

}  // namespace v2m::dense
