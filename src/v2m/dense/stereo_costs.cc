#include "v2m/dense/stereo_costs.h"

#include "v2m/core/error.h"
#include "v2m/dense/kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace v2m::dense {

CostType ParseCostType(const std::string& name) {
  if (name == "census") return CostType::kCensus;
  if (name == "sad") return CostType::kSad;
  if (name == "ncc") return CostType::kNcc;
  throw InvalidArgument("cost '" + name + "': expected census, sad or ncc");
}

const char* CostTypeName(CostType type) {
  switch (type) {
    case CostType::kCensus: return "census";
    case CostType::kSad: return "sad";
    case CostType::kNcc: return "ncc";
  }
  return "?";
}

int CensusBits(int census_width, int census_height) { return census_width * census_height - 1; }

int StereoCostOptions::EffectiveWindow() const {
  if (window > 0) return window;
  return type == CostType::kCensus ? 3 : 5;
}

StereoCostOptions StereoCostOptions::Resolved() const {
  StereoCostOptions o = *this;
  if (o.census_width == 0 && o.census_height == 0) o.census_width = 9, o.census_height = 7;
  return o;
}

int StereoCostOptions::RawMax() const {
  const int w = EffectiveWindow();
  const StereoCostOptions r = Resolved();
  switch (type) {
    case CostType::kCensus: return CensusBits(r.census_width, r.census_height) * w * w;
    case CostType::kSad: return truncation * w * w;
    case CostType::kNcc: return max_cost;
  }
  return max_cost;
}

void StereoCostOptions::Check() const {
  const int w = EffectiveWindow();
  if (w < 1 || w % 2 == 0 || w > 31)
    throw InvalidArgument("cost window " + std::to_string(w) + ": expected an odd size 1 … 31");
  if (type == CostType::kCensus) {
    const StereoCostOptions r = Resolved();
    const int cw = r.census_width, ch = r.census_height;
    if (cw < 3 || ch < 3 || cw % 2 == 0 || ch % 2 == 0)
      throw InvalidArgument("census window " + std::to_string(cw) + "x" + std::to_string(ch) +
                            ": expected odd sides ≥ 3");
    if (CensusBits(cw, ch) > 64)
      throw InvalidArgument("census window " + std::to_string(cw) + "x" + std::to_string(ch) +
                            ": more than 64 bits (at most 9x7 or 7x9 or 8x8-sized)");
  }
  if (type == CostType::kSad && (truncation < 1 || truncation > 255))
    throw InvalidArgument("SAD truncation " + std::to_string(truncation) + ": expected 1 … 255 grey levels");
  if (type == CostType::kNcc && w > 15)
    throw InvalidArgument("NCC window " + std::to_string(w) + ": expected at most 15");
  if (max_cost < 1 || max_cost > kMaxCost)
    throw InvalidArgument("max cost " + std::to_string(max_cost) + ": expected 1 … " + std::to_string(kMaxCost));
  if (type == CostType::kNcc && w < 3) throw InvalidArgument("NCC window " + std::to_string(w) + ": expected ≥ 3");
  if (RawMax() > 65535)
    throw InvalidArgument("cost window " + std::to_string(w) + " too large for 16-bit window sums of this cost");
}

void CensusRowPlanes(const cv::Mat& image, int y, int cw, int ch, std::uint8_t* planes) {
  const int W = image.cols, H = image.rows;
  std::vector<const std::uint8_t*> rows(static_cast<std::size_t>(ch));
  for (int v = 0; v < ch; ++v) rows[v] = image.ptr<std::uint8_t>(std::clamp(y + v - ch / 2, 0, H - 1));
  std::vector<std::uint8_t> ext(internal::CensusExtBytes(W, cw, ch));
  internal::ActiveKernels().census_planes(rows.data(), W, cw, ch, planes, ext.data());
}

namespace {

// dst[i] = src[n − 1 − i], eight bytes at a time (a byte-wise reversed loop
// is not vectorised and was a tenth of the census cost time).
void ReverseBytes(const std::uint8_t* src, int n, std::uint8_t* dst) {
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t v;
    std::memcpy(&v, src + n - 8 - i, 8);
    v = __builtin_bswap64(v);
    std::memcpy(dst + i, &v, 8);
  }
  for (; i < n; ++i) dst[i] = src[n - 1 - i];
}

class RectifiedCostSource;

// One reader: a few rows of matching terms (ring), the column sums, the row
// being returned, and per-row scratch.
class RectifiedReader final : public CostRowReader {
 public:
  RectifiedReader(const RectifiedCostSource& source, int y0, int y1, bool top_down);
  const std::uint16_t* Next() override;

 private:
  // The matching terms of image row `row` (computed on first use).
  const std::uint8_t* Terms(int row);
  const std::uint16_t* Products(int row);  // NCC
  void ComputeTerms(int row, std::uint8_t* m);
  void NccRow(int y);

  const RectifiedCostSource& s_;
  const internal::Kernels& k_;
  int y_, step_;
  bool started_ = false;
  int radius_, ring_n_;
  std::vector<int> ring_row_;
  AlignedArray<std::uint8_t> ring_;     // census / sad: ring_n × W × S
  AlignedArray<std::uint16_t> ring16_;  // ncc: ring_n × W × S
  AlignedArray<std::uint16_t> colsum_;  // W × S
  AlignedArray<std::uint32_t> colsum32_;
  AlignedArray<std::uint16_t> raw_;     // S
  AlignedArray<std::uint16_t> out_;     // W × S
  // per-row scratch
  std::vector<std::uint8_t> right_rev_;
  std::vector<std::uint8_t> planes_l_, planes_r_, planes_rev_;
  std::vector<std::uint64_t> desc_l_, desc_rev_;
  std::vector<std::int64_t> sl_, sll_, sr_, srr_;
  std::vector<const std::uint8_t*> census_rows_;
  std::vector<std::uint8_t> census_ext_;
};

class RectifiedCostSource final : public CostSource {
 public:
  RectifiedCostSource(const cv::Mat& left, const cv::Mat& right, int labels, const StereoCostOptions& o)
      : left_(left.clone()), right_(right.clone()), labels_(labels), o_(o) {
    const int raw_max = o.RawMax();
    const std::uint32_t mul = static_cast<std::uint32_t>((static_cast<std::uint64_t>(o.max_cost) << 16) / raw_max);
    a_ = static_cast<std::uint16_t>(mul >> 16);
    b_ = static_cast<std::uint16_t>(mul & 0xFFFF);
    window_ = o.EffectiveWindow();
    planes_ = o.type == CostType::kCensus ? (CensusBits(o.census_width, o.census_height) + 3) / 4 : 0;
  }
  int width() const override { return left_.cols; }
  int height() const override { return left_.rows; }
  int labels() const override { return labels_; }
  std::unique_ptr<CostRowReader> Rows(int y0, int y1, bool top_down) const override {
    if (y0 < 0 || y1 > height() || y0 >= y1) throw InvalidArgument("cost rows: bad range");
    return std::make_unique<RectifiedReader>(*this, y0, y1, top_down);
  }

  cv::Mat left_, right_;
  int labels_;
  StereoCostOptions o_;
  std::uint16_t a_ = 0, b_ = 0;
  int window_ = 1, planes_ = 0;
};

RectifiedReader::RectifiedReader(const RectifiedCostSource& s, int y0, int y1, bool top_down)
    : s_(s), k_(internal::ActiveKernels()), y_(top_down ? y0 : y1 - 1), step_(top_down ? 1 : -1) {
  const int W = s.width(), S = s.stride();
  const std::size_t row = static_cast<std::size_t>(W) * S;
  radius_ = s.window_ / 2;
  const bool ncc = s.o_.type == CostType::kNcc;
  ring_n_ = radius_ > 0 || ncc ? 2 * radius_ + 2 : 1;
  ring_row_.assign(ring_n_, -1);
  if (ncc) {
    ring16_.Reset(ring_n_ * row);
    colsum32_.Reset(row);
    sl_.resize(W), sll_.resize(W), sr_.resize(W), srr_.resize(W);
  } else {
    ring_.Reset(ring_n_ * row);
    if (radius_ > 0) colsum_.Reset(row);
  }
  raw_.Reset(S);
  out_.Reset(row);
  const std::size_t ext = static_cast<std::size_t>(W + S + 32);
  right_rev_.resize(ext);
  if (s.planes_ > 0) {
    planes_l_.resize(static_cast<std::size_t>(s.planes_) * W);
    planes_r_.resize(static_cast<std::size_t>(s.planes_) * W);
    planes_rev_.resize(static_cast<std::size_t>(s.planes_) * ext);
    if (k_.level == SimdLevel::kScalar) desc_l_.resize(W), desc_rev_.resize(ext);
    census_rows_.resize(static_cast<std::size_t>(s.o_.census_height));
    census_ext_.resize(internal::CensusExtBytes(W, s.o_.census_width, s.o_.census_height));
  }
}

void RectifiedReader::ComputeTerms(int row, std::uint8_t* m) {
  const int W = s_.width(), S = s_.stride();
  const std::size_t ext = right_rev_.size();
  if (s_.o_.type == CostType::kSad) {
    const std::uint8_t* r = s_.right_.ptr<std::uint8_t>(row);
    ReverseBytes(r, W, right_rev_.data());
    std::memset(right_rev_.data() + W, r[0], ext - W);
    k_.sad_row(s_.left_.ptr<std::uint8_t>(row), right_rev_.data(), W, S, s_.o_.truncation, m);
    return;
  }
  const int P = s_.planes_, cw = s_.o_.census_width, ch = s_.o_.census_height, H = s_.height();
  for (const auto& [img, planes] : {std::pair{&s_.left_, &planes_l_}, std::pair{&s_.right_, &planes_r_}}) {
    for (int v = 0; v < ch; ++v) census_rows_[v] = img->ptr<std::uint8_t>(std::clamp(row + v - ch / 2, 0, H - 1));
    k_.census_planes(census_rows_.data(), W, cw, ch, planes->data(), census_ext_.data());
  }
  // Left descriptors for the portable kernel (the AVX2 one reads the planes),
  // plane by plane (contiguous, so the compiler vectorises it).
  if (!desc_l_.empty()) {
    std::fill(desc_l_.begin(), desc_l_.end(), std::uint64_t{0});
    for (int p = 0; p < P; ++p) {
      const std::uint8_t* plane = planes_l_.data() + static_cast<std::size_t>(p) * W;
      for (int x = 0; x < W; ++x) desc_l_[x] |= static_cast<std::uint64_t>(plane[x]) << (4 * p);
    }
  }
  // Reversed right row, extended by clamping: nibble planes (AVX2) or
  // descriptors (portable).
  for (int p = 0; p < P; ++p) {
    const std::uint8_t* src = planes_r_.data() + static_cast<std::size_t>(p) * W;
    std::uint8_t* dst = planes_rev_.data() + static_cast<std::size_t>(p) * ext;
    ReverseBytes(src, W, dst);
    std::memset(dst + W, src[0], ext - W);
  }
  if (!desc_rev_.empty())
    for (std::size_t i = 0; i < ext; ++i) {
      const std::size_t xr = static_cast<std::size_t>(std::clamp(W - 1 - static_cast<int>(i), 0, W - 1));
      std::uint64_t d = 0;
      for (int p = 0; p < P; ++p) d |= static_cast<std::uint64_t>(planes_r_[static_cast<std::size_t>(p) * W + xr]) << (4 * p);
      desc_rev_[i] = d;
    }
  k_.census_row(desc_l_.data(), planes_l_.data(), desc_rev_.data(), planes_rev_.data(), P, static_cast<int>(ext), W, S,
                m);
}

const std::uint8_t* RectifiedReader::Terms(int row) {
  const int slot = row % ring_n_;
  std::uint8_t* m = ring_.data() + static_cast<std::size_t>(slot) * s_.width() * s_.stride();
  if (ring_row_[slot] != row) {
    ComputeTerms(row, m);
    ring_row_[slot] = row;
  }
  return m;
}

const std::uint16_t* RectifiedReader::Products(int row) {
  const int W = s_.width(), S = s_.stride();
  const int slot = row % ring_n_;
  std::uint16_t* m = ring16_.data() + static_cast<std::size_t>(slot) * W * S;
  if (ring_row_[slot] != row) {
    const std::uint8_t* l = s_.left_.ptr<std::uint8_t>(row);
    const std::uint8_t* r = s_.right_.ptr<std::uint8_t>(row);
    for (int x = 0; x < W; ++x) {
      std::uint16_t* o = m + static_cast<std::size_t>(x) * S;
      for (int j = 0; j < S; ++j) o[j] = static_cast<std::uint16_t>(l[x] * r[std::max(x - j, 0)]);
    }
    ring_row_[slot] = row;
  }
  return m;
}

// Window sums of I and I² around every pixel of row y (clamped window).
void WindowSums(const cv::Mat& img, int y, int radius, std::int64_t* sum, std::int64_t* sq) {
  const int W = img.cols, H = img.rows;
  for (int x = 0; x < W; ++x) sum[x] = 0, sq[x] = 0;
  for (int v = -radius; v <= radius; ++v) {
    const std::uint8_t* row = img.ptr<std::uint8_t>(std::clamp(y + v, 0, H - 1));
    for (int x = 0; x < W; ++x)
      for (int u = -radius; u <= radius; ++u) {
        const std::int64_t p = row[std::clamp(x + u, 0, W - 1)];
        sum[x] += p, sq[x] += p * p;
      }
  }
}

void RectifiedReader::NccRow(int y) {
  const int W = s_.width(), H = s_.height(), S = s_.stride(), r = radius_;
  const std::size_t row = static_cast<std::size_t>(W) * S;
  std::uint32_t* col = colsum32_.data();
  if (!started_) {
    std::fill(col, col + row, 0u);
    for (int v = -r; v <= r; ++v) {
      const std::uint16_t* m = Products(std::clamp(y + v, 0, H - 1));
      for (std::size_t i = 0; i < row; ++i) col[i] += m[i];
    }
  } else {
    const int enter = std::clamp(step_ > 0 ? y + r : y - r, 0, H - 1);
    const int leave = std::clamp(step_ > 0 ? y - 1 - r : y + 1 + r, 0, H - 1);
    const std::uint16_t* add = Products(enter);
    const std::uint16_t* sub = Products(leave);
    for (std::size_t i = 0; i < row; ++i) col[i] = col[i] + add[i] - sub[i];
  }
  WindowSums(s_.left_, y, r, sl_.data(), sll_.data());
  WindowSums(s_.right_, y, r, sr_.data(), srr_.data());
  const std::int64_t n = static_cast<std::int64_t>(2 * r + 1) * (2 * r + 1);
  std::vector<std::uint32_t> raw(static_cast<std::size_t>(S));
  for (int x = 0; x < W; ++x) {
    if (x == 0) {
      for (int j = 0; j < S; ++j) {
        std::uint32_t v = static_cast<std::uint32_t>(r + 1) * col[j];
        for (int u = 1; u <= r; ++u) v += col[static_cast<std::size_t>(std::min(u, W - 1)) * S + j];
        raw[j] = v;
      }
    } else {
      const std::uint32_t* in = col + static_cast<std::size_t>(std::min(x + r, W - 1)) * S;
      const std::uint32_t* lv = col + static_cast<std::size_t>(std::max(x - 1 - r, 0)) * S;
      for (int j = 0; j < S; ++j) raw[j] = raw[j] + in[j] - lv[j];
    }
    std::uint16_t* o = out_.data() + static_cast<std::size_t>(x) * S;
    const std::int64_t vl = n * sll_[x] - sl_[x] * sl_[x];
    for (int j = 0; j < S; ++j) {
      const int xr = std::max(x - j, 0);
      const std::int64_t vr = n * srr_[xr] - sr_[xr] * sr_[xr];
      const int cmax = s_.o_.max_cost;
      int c = cmax;
      if (vl > 0 && vr > 0) {
        const std::int64_t num = n * static_cast<std::int64_t>(raw[j]) - sl_[x] * sr_[xr];
        float ncc = static_cast<float>(num) / std::sqrt(static_cast<float>(vl) * static_cast<float>(vr));
        ncc = std::clamp(ncc, -1.f, 1.f);
        c = static_cast<int>((1.f - ncc) * (0.5f * static_cast<float>(cmax)) + 0.5f);
        c = std::clamp(c, 0, cmax);
      }
      o[j] = static_cast<std::uint16_t>(c);
    }
  }
}

const std::uint16_t* RectifiedReader::Next() {
  const int y = y_;
  y_ += step_;
  const int W = s_.width(), H = s_.height(), S = s_.stride(), r = radius_;
  const std::size_t row = static_cast<std::size_t>(W) * S;
  if (s_.o_.type == CostType::kNcc) {
    NccRow(y);
  } else if (r == 0) {
    k_.scale_row(Terms(y), row, s_.a_, s_.b_, out_.data());
  } else {
    std::uint16_t* col = colsum_.data();
    if (!started_) {
      std::fill(col, col + row, std::uint16_t{0});
      for (int v = -r; v <= r; ++v) k_.accumulate(col, Terms(std::clamp(y + v, 0, H - 1)), nullptr, row);
    } else {
      const int enter = std::clamp(step_ > 0 ? y + r : y - r, 0, H - 1);
      const int leave = std::clamp(step_ > 0 ? y - 1 - r : y + 1 + r, 0, H - 1);
      const std::uint8_t* add = Terms(enter);
      k_.update_box_scale_row(col, add, Terms(leave), W, S, r, s_.a_, s_.b_, raw_.data(), out_.data());
      started_ = true;
      k_.finish_cost_row(out_.data(), W, s_.labels(), S);
      return out_.data();
    }
    k_.box_scale_row(col, W, S, r, s_.a_, s_.b_, raw_.data(), out_.data());
  }
  started_ = true;
  k_.finish_cost_row(out_.data(), W, s_.labels(), S);
  return out_.data();
}

}  // namespace

std::size_t RectifiedReaderBytes(int width, int labels, const StereoCostOptions& unresolved) {
  const StereoCostOptions o = unresolved.Resolved();
  const std::size_t W = static_cast<std::size_t>(width), S = static_cast<std::size_t>(PaddedLabels(labels));
  const std::size_t r = static_cast<std::size_t>(o.EffectiveWindow() / 2);
  const std::size_t ext = W + S + 32;
  std::size_t bytes = 2 * W * S + 2 * S + ext;  // out, raw, right_rev
  if (o.type == CostType::kNcc) {
    bytes += (2 * r + 2) * W * S * 2 + W * S * 4 + 4 * W * 8;
  } else {
    bytes += (r > 0 ? (2 * r + 2) * W * S + 2 * W * S : W * S);
    if (o.type == CostType::kCensus) {
      const std::size_t planes = static_cast<std::size_t>((CensusBits(o.census_width, o.census_height) + 3) / 4);
      bytes += 2 * planes * W + planes * ext + 8 * W + 8 * ext;
    }
  }
  return bytes;
}

std::unique_ptr<CostSource> MakeRectifiedCostSource(const cv::Mat& left, const cv::Mat& right, int labels,
                                                    const StereoCostOptions& unresolved) {
  const StereoCostOptions options = unresolved.Resolved();
  options.Check();
  if (left.empty() || right.empty()) throw InvalidArgument("stereo costs: empty image");
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1)
    throw InvalidArgument("stereo costs: expected 8-bit single-channel images");
  if (left.size() != right.size())
    throw InvalidArgument("stereo costs: left image " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                          " and right image " + std::to_string(right.cols) + "x" + std::to_string(right.rows) +
                          " differ in size");
  if (labels < 1 || labels > left.cols)
    throw InvalidArgument("stereo costs: " + std::to_string(labels) + " disparities for an image " +
                          std::to_string(left.cols) + " pixels wide");
  return std::make_unique<RectifiedCostSource>(left, right, labels, options);
}

}  // namespace v2m::dense
