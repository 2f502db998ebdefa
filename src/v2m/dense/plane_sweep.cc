#include "v2m/dense/plane_sweep.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace v2m::dense {

SweepCost ParseSweepCost(const std::string& name) {
  if (name == "sad") return SweepCost::kSad;
  if (name == "zncc" || name == "ncc") return SweepCost::kZncc;
  if (name == "census") return SweepCost::kCensus;
  throw InvalidArgument("unknown cost '" + name + "' (expected sad, zncc or census)");
}

const char* SweepCostName(SweepCost cost) {
  switch (cost) {
    case SweepCost::kSad: return "sad";
    case SweepCost::kZncc: return "zncc";
    case SweepCost::kCensus: return "census";
  }
  return "?";
}

void PlaneSweepOptions::Check() const {
  if (window < 1 || window > 9 || window % 2 == 0) throw InvalidArgument("plane sweep: window must be odd, 1 … 9");
  if (!(sad_truncation >= 1 && sad_truncation <= 255)) throw InvalidArgument("plane sweep: sad_truncation must be in [1, 255]");
  if (cost_scale < 1 || cost_scale >= kMaxCost) throw InvalidArgument("plane sweep: cost_scale must be in [1, 2046]");
  if (offset < 0 || offset + cost_scale >= kMaxCost)
    throw InvalidArgument("plane sweep: offset + cost_scale must stay below " + std::to_string(kMaxCost));
  aggregation.Check();
}

Mat3d SweepHomography(const ViewTransfer& transfer, double depth) {
  Mat3d G = transfer.H;
  G.col(2) += transfer.e / depth;
  return G;
}

namespace {

// Samples are compared in fixed point (1/16 grey level) so that the running
// window sums are exact integers whatever the order of additions.
constexpr int kFix = 16;
// A comparison whose sample lies outside I_k. Any window holding one sums to
// at least this, far above any real window sum (81 · 255 · 16 < 2^19), and
// 81 of them still fit in int32.
constexpr std::int32_t kOutside = std::int32_t{1} << 24;

// 5 × 5 census code (24 bits): bit set iff the neighbour is darker than the centre.
cv::Mat Census5x5(const cv::Mat& grey) {
  cv::Mat codes(grey.size(), CV_32SC1, cv::Scalar(0));
  for (int y = 2; y < grey.rows - 2; ++y)
    for (int x = 2; x < grey.cols - 2; ++x) {
      const std::uint8_t c = grey.at<std::uint8_t>(y, x);
      std::uint32_t code = 0;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          if (dx || dy) code = (code << 1) | (grey.at<std::uint8_t>(y + dy, x + dx) < c ? 1u : 0u);
      codes.at<std::int32_t>(y, x) = static_cast<std::int32_t>(code);
    }
  return codes;
}

// Columns [xa, xb) of a row of width W; the comparisons they read are those
// of [xa − r, xb + r) ∩ [0, W).
struct Span {
  int xa, xb;
};

// Running box sum of `win` along each of `rows` rows of width W (in → out,
// same layout), output columns of `span` only; columns without a full window
// get kOutside. Integer sums: the same values whatever the span or order.
void HorizontalBox(const std::int32_t* in, int W, int rows, int win, Span span, std::int32_t* out) {
  const int r = win / 2;
  const int xs = std::max(span.xa, r), xe = std::min(span.xb, W - r);
  for (int y = 0; y < rows; ++y) {
    const std::int32_t* a = in + static_cast<std::size_t>(y) * W;
    std::int32_t* o = out + static_cast<std::size_t>(y) * W;
    for (int x = span.xa; x < std::min(span.xb, xs); ++x) o[x] = kOutside;
    for (int x = std::max(span.xa, xe); x < span.xb; ++x) o[x] = kOutside;
    if (win <= 5) {
      // Direct sums, one pass per window column: up to 4 vectorised adds per
      // pixel beat the running sum's loop-carried dependency.
      for (int x = xs; x < xe; ++x) o[x] = a[x - r];
      for (int d = -r + 1; d <= r; ++d)
        for (int x = xs; x < xe; ++x) o[x] += a[x + d];
      continue;
    }
    // Larger windows: a running sum, so that the work per label does not
    // grow with the window.
    std::int32_t s = 0;
    for (int x = xs - r; x <= xs + r; ++x) s += a[x];
    for (int x = xs; x < xe; ++x) {
      o[x] = s;
      if (x + 1 < xe) s += a[x + r + 1] - a[x - r];
    }
  }
}

// Vertical running box: out row i = Σ in rows i … i + win − 1 (out has rows − win + 1 rows),
// columns of `span`.
void VerticalBox(const std::int32_t* in, int W, int rows, int win, Span span, std::int32_t* out,
                 std::vector<std::int32_t>& acc) {
  acc.assign(W, 0);
  for (int y = 0; y < win; ++y)
    for (int x = span.xa; x < span.xb; ++x) acc[x] += in[static_cast<std::size_t>(y) * W + x];
  for (int i = 0; i + win <= rows; ++i) {
    std::int32_t* o = out + static_cast<std::size_t>(i) * W;
    for (int x = span.xa; x < span.xb; ++x) o[x] = acc[x];
    if (i + win < rows) {
      const std::int32_t* add = in + static_cast<std::size_t>(i + win) * W;
      const std::int32_t* sub = in + static_cast<std::size_t>(i) * W;
      for (int x = span.xa; x < span.xb; ++x) acc[x] += add[x] - sub[x];
    }
  }
}

struct ViewImages {
  cv::Mat grey_f;  // CV_32F for bilinear sampling (ZNCC, nearest sampling)
  std::vector<std::uint32_t> quads;  // bilinear SAD (BilinearQuads)
  cv::Mat census;  // CV_32S, census only
  const cv::Mat* grey = nullptr;
};

// The reference rows of a band (ya … ya + rows_in − 1, may leave the image):
// fixed-point grey values and census codes, −1 / flag 0 outside.
struct RefRows {
  std::vector<std::int32_t> grey;
  std::vector<std::uint32_t> census;
  std::vector<std::uint8_t> row_inside;
};

// Visits the samples of view `v` on the band rows under homography G:
// sample(p, value) for bilinear / rounded grey values in fixed point (or the
// nearest census code), outside(p) where the sample leaves I_k.
template <bool kCensus, typename Sample, typename Outside>
void Warp(const ViewImages& v, const Mat3d& G, int W, int ya, int rows, Span cols, bool bilinear, Sample sample,
          Outside outside) {
  const int wk = v.grey_f.cols, hk = v.grey_f.rows;
  const float g00 = static_cast<float>(G(0, 0)), g10 = static_cast<float>(G(1, 0)), g20 = static_cast<float>(G(2, 0));
  const float umax = kCensus ? wk - 2.5f : wk - 1.f, vmax = kCensus ? hk - 2.5f : hk - 1.f;
  const float umin = kCensus ? 1.5f : 0.f;
  const float* img = v.grey_f.ptr<float>(0);
  const std::size_t stride = v.grey_f.step1();
  for (int i = 0; i < rows; ++i) {
    const double y = ya + i;
    const double bx = G(0, 1) * y + G(0, 2), by = G(1, 1) * y + G(1, 2), bw = G(2, 1) * y + G(2, 2);
    const std::size_t row = static_cast<std::size_t>(i) * W;
    for (int x = cols.xa; x < cols.xb; ++x) {
      // Exact per pixel (no incremental drift): three multiply-adds.
      const float nx = static_cast<float>(bx) + g00 * x, ny = static_cast<float>(by) + g10 * x,
                  nw = static_cast<float>(bw) + g20 * x;
      const std::size_t p = row + x;
      if (!(nw > 1e-9f)) { outside(p); continue; }
      const float inv = 1.f / nw, u = nx * inv, vv = ny * inv;
      if (!(u >= umin && vv >= umin && u <= umax && vv <= vmax)) { outside(p); continue; }
      if constexpr (kCensus) {
        sample(p, v.census.at<std::int32_t>(static_cast<int>(vv + 0.5f), static_cast<int>(u + 0.5f)));
      } else if (!bilinear) {
        sample(p, v.grey->at<std::uint8_t>(static_cast<int>(vv + 0.5f), static_cast<int>(u + 0.5f)) * kFix);
      } else {
        const int x0 = std::min(static_cast<int>(u), wk - 2), y0 = std::min(static_cast<int>(vv), hk - 2);
        const float fx = u - x0, fy = vv - y0;
        const float* a = img + static_cast<std::size_t>(y0) * stride + x0;
        const float* b = a + stride;
        const float s = (1 - fy) * ((1 - fx) * a[0] + fx * a[1]) + fy * ((1 - fx) * b[0] + fx * b[1]);
        sample(p, static_cast<std::int32_t>(s * kFix + 0.5f));
      }
    }
  }
}

// The four bilinear taps I(x, y), I(x+1, y), I(x, y+1), I(x+1, y+1) of every
// pixel packed into one 32-bit word (bytes in that order): one load per
// sample instead of four — the loads are what the vectorised SAD row spends
// its time on (emulated gathers). Last row / column: unused padding.
std::vector<std::uint32_t> BilinearQuads(const cv::Mat& grey) {
  const int w = grey.cols, h = grey.rows;
  std::vector<std::uint32_t> q(static_cast<std::size_t>(w) * h, 0);
  for (int y = 0; y + 1 < h; ++y) {
    const std::uint8_t* a = grey.ptr<std::uint8_t>(y);
    const std::uint8_t* b = grey.ptr<std::uint8_t>(y + 1);
    for (int x = 0; x + 1 < w; ++x)
      q[static_cast<std::size_t>(y) * w + x] = a[x] | (a[x + 1] << 8) | (b[x] << 16) | (static_cast<std::uint32_t>(b[x + 1]) << 24);
  }
  return q;
}

// One row of truncated absolute differences against bilinear samples, written
// branch-free so that the compiler can vectorise it; the AVX2 clone is chosen
// at run time and gives the same numbers (no FMA contraction in ISO C++
// mode, same operation order, the taps are the same small integers as
// floats). no-trapping-math lets GCC if-convert the selects (the discarded
// samples of outside pixels never trap anyway).
__attribute__((target_clones("avx2", "default"), optimize("no-trapping-math"))) void SadRow(
    const std::uint32_t* __restrict quads, int wk, int hk, float bx, float by, float bw, float g00, float g10,
    float g20, const std::int32_t* __restrict ref, std::int32_t trunc, int x0, int x1, std::int32_t* __restrict out) {
  const float umax = wk - 1.f, vmax = hk - 1.f;
  for (int x = x0; x < x1; ++x) {
    const float xf = static_cast<float>(x);
    const float nx = bx + g00 * xf, ny = by + g10 * xf, nw = bw + g20 * xf;
    const float inv = 1.f / (nw > 1e-9f ? nw : 1.f);
    const float u = nx * inv, v = ny * inv;
    const bool ok = (nw > 1e-9f) & (u >= 0.f) & (v >= 0.f) & (u <= umax) & (v <= vmax) & (ref[x] >= 0);
    const float uc = ok ? u : 0.f, vc = ok ? v : 0.f;  // any in-image position when outside
    const int ix = std::min(static_cast<int>(uc), wk - 2), iy = std::min(static_cast<int>(vc), hk - 2);
    const float fx = uc - ix, fy = vc - iy;
    const std::uint32_t q = quads[iy * wk + ix];
    const float a0 = static_cast<float>(q & 0xFF), a1 = static_cast<float>((q >> 8) & 0xFF),
                b0 = static_cast<float>((q >> 16) & 0xFF), b1 = static_cast<float>(q >> 24);
    const float s = (1 - fy) * ((1 - fx) * a0 + fx * a1) + fy * ((1 - fx) * b0 + fx * b1);
    const std::int32_t d = std::abs(static_cast<std::int32_t>(s * kFix + 0.5f) - ref[x]);
    out[x] = ok ? std::min(d, trunc) : kOutside;
  }
}

// Census row: nearest census code of the neighbour, Hamming distance to the
// reference's code by a SWAR popcount (vectorisable, unlike std::popcount
// without AVX-512); same bounds and rounding as Warp<true>.
__attribute__((target_clones("avx2", "default"), optimize("no-trapping-math"))) void CensusRow(
    const std::int32_t* codes, int stride, int wk, int hk, float bx, float by, float bw, float g00, float g10,
    float g20, const std::uint32_t* ref_codes, const std::int32_t* ref_grey, int x0, int x1, std::int32_t* out) {
  const float umax = wk - 2.5f, vmax = hk - 2.5f;
  for (int x = x0; x < x1; ++x) {
    const float xf = static_cast<float>(x);
    const float nx = bx + g00 * xf, ny = by + g10 * xf, nw = bw + g20 * xf;
    const float inv = 1.f / (nw > 1e-9f ? nw : 1.f);
    const float u = nx * inv, v = ny * inv;
    const bool ok = (nw > 1e-9f) & (u >= 1.5f) & (v >= 1.5f) & (u <= umax) & (v <= vmax) & (ref_grey[x] >= 0);
    const int ui = ok ? static_cast<int>(u + 0.5f) : 2, vi = ok ? static_cast<int>(v + 0.5f) : 2;
    std::uint32_t d = static_cast<std::uint32_t>(codes[vi * stride + ui]) ^ ref_codes[x];
    d = d - ((d >> 1) & 0x55555555u);
    d = (d & 0x33333333u) + ((d >> 2) & 0x33333333u);
    d = (((d + (d >> 4)) & 0x0F0F0F0Fu) * 0x01010101u) >> 24;
    out[x] = ok ? static_cast<std::int32_t>(d) : kOutside;
  }
}

// One view's window sums folded into the running sums of (4.20): costs
// normalised by `norm`, counted when below `accept` (outside samples never).
__attribute__((target_clones("avx2", "default"), optimize("no-trapping-math"))) void AccumulateRow(
    const std::int32_t* __restrict box, int n, float norm, float accept, float* __restrict sum,
    float* __restrict count) {
  for (int p = 0; p < n; ++p) {
    const float c = box[p] >= kOutside ? 2.f : static_cast<float>(box[p]) * norm;
    const bool ok = c < accept;
    sum[p] += ok ? c : 0.f;
    count[p] += ok ? 1.f : 0.f;
  }
}

// (4.20) of a row (ViewAggregation::Finish, same float operations) to the
// stored integer costs: min(round(E·scale) + offset, kMaxCost − 1), ∞ → kMaxCost.
__attribute__((target_clones("avx2", "default"), optimize("no-trapping-math"))) void FinishRow(
    const float* __restrict sum, const float* __restrict count, int n, float b1, float k0, float scale, int offset,
    std::uint16_t* __restrict out) {
  for (int p = 0; p < n; ++p) {
    const bool ok = count[p] > k0;
    const float e = sum[p] / (ok ? b1 * (count[p] - k0) + 1.f : 1.f);
    const int v = std::min(static_cast<int>(e * scale + 0.5f) + offset, kMaxCost - 1);
    out[p] = static_cast<std::uint16_t>(ok ? v : kMaxCost);
  }
}

class Sweeper {
 public:
  Sweeper(const cv::Mat& reference, const std::vector<SweepView>& views, const InverseDepthLabels& labels,
          const PlaneSweepOptions& o)
      : ref_(reference), views_(views), labels_(labels), o_(o), W_(reference.cols), H_(reference.rows) {
    images_.resize(views.size());
    for (std::size_t k = 0; k < views.size(); ++k) {
      images_[k].grey = &views[k].grey;
      if (o.cost == SweepCost::kSad && o.bilinear) images_[k].quads = BilinearQuads(views[k].grey);
      else views[k].grey.convertTo(images_[k].grey_f, CV_32F);
      if (o.cost == SweepCost::kCensus) images_[k].census = Census5x5(views[k].grey);
    }
    if (o.cost == SweepCost::kCensus) ref_census_ = Census5x5(reference);
  }

  // Output: the full `volume` (whose row 0 is image row volume_y0: a whole
  // volume, or the rows of one band), or `banded` (then `ranges` are its ranges).
  void Band(int y0, int y1, const LabelRanges* ranges, CostVolume* volume, BandedCostVolume* banded,
            int volume_y0 = 0) const {
    const int r = o_.window / 2, win = o_.window;
    const int ya = y0 - r, rows_in = (y1 + r) - ya;  // rows needed, may leave the image
    const int rows = y1 - y0;
    const std::size_t n_in = static_cast<std::size_t>(rows_in) * W_, n = static_cast<std::size_t>(rows) * W_;
    const int channels = o_.cost == SweepCost::kZncc ? 3 : 1;
    const RefRows ref = ReferenceRows(ya, rows_in);
    std::vector<std::int32_t> cmp(n_in * channels), hbox(n_in * channels), box(n * channels), acc;
    std::vector<float> sum(n);
    std::vector<float> count(n);  // accepted views (small integers, exact in float)
    std::vector<double> ref_s, ref_ss;
    if (o_.cost == SweepCost::kZncc) RefSums(ref, rows_in, ref_s, ref_ss);
    const double w = static_cast<double>(win) * win;
    const TileRanges tiles = BandTiles(y0, y1, ranges);
    std::vector<Span> spans;
    for (int j = 0; j < labels_.count(); ++j) {
      ActiveSpans(tiles, j, spans);
      std::fill(sum.begin(), sum.end(), 0.f);
      std::fill(count.begin(), count.end(), 0.f);
      for (std::size_t k = 0; k < views_.size() && !spans.empty(); ++k) {
        const Mat3d G = SweepHomography(views_[k].transfer, labels_.Depth(j));
        for (const Span sp : spans) {
          Compare(images_[k], G, ya, rows_in, {std::max(0, sp.xa - r), std::min(W_, sp.xb + r)}, ref, cmp);
          for (int c = 0; c < channels; ++c) {
            HorizontalBox(cmp.data() + c * n_in, W_, rows_in, win, sp, hbox.data() + c * n_in);
            VerticalBox(hbox.data() + c * n_in, W_, rows_in, win, sp, box.data() + c * n, acc);
          }
          Accumulate(rows, sp, box, ref_s, ref_ss, w, sum, count);
        }
      }
      Store(y0, rows, j, sum, count, spans, ranges, volume, banded, volume_y0);
    }
  }

 private:
  RefRows ReferenceRows(int ya, int rows_in) const {
    RefRows ref;
    const std::size_t n_in = static_cast<std::size_t>(rows_in) * W_;
    ref.grey.assign(n_in, -1);
    ref.row_inside.assign(rows_in, 0);
    if (o_.cost == SweepCost::kCensus) ref.census.assign(n_in, 0);
    for (int i = 0; i < rows_in; ++i) {
      const int y = ya + i;
      if (y < 0 || y >= H_) continue;
      ref.row_inside[i] = 1;
      for (int x = 0; x < W_; ++x) {
        ref.grey[static_cast<std::size_t>(i) * W_ + x] = ref_.at<std::uint8_t>(y, x) * kFix;
        if (o_.cost == SweepCost::kCensus)
          ref.census[static_cast<std::size_t>(i) * W_ + x] = static_cast<std::uint32_t>(ref_census_.at<std::int32_t>(y, x));
      }
    }
    return ref;
  }

  // Reference window sums (ZNCC) on the band rows, in fixed point (rows
  // outside the image replicate the border; those pixels get no cost anyway).
  void RefSums(const RefRows& ref, int rows_in, std::vector<double>& s, std::vector<double>& ss) const {
    const std::size_t n_in = static_cast<std::size_t>(rows_in) * W_;
    std::vector<std::int32_t> a(n_in * 2), h(n_in * 2), acc;
    for (std::size_t p = 0; p < n_in; ++p) {
      const std::int32_t v = std::max(ref.grey[p], 0);
      a[p] = v;
      a[n_in + p] = v * v;
    }
    const int win = o_.window, rows = rows_in - win + 1;
    const std::size_t n = static_cast<std::size_t>(rows) * W_;
    std::vector<std::int32_t> b(n * 2);
    for (int c = 0; c < 2; ++c) {
      HorizontalBox(a.data() + c * n_in, W_, rows_in, win, {0, W_}, h.data() + c * n_in);
      VerticalBox(h.data() + c * n_in, W_, rows_in, win, {0, W_}, b.data() + c * n, acc);
    }
    s.assign(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
    ss.assign(b.begin() + static_cast<std::ptrdiff_t>(n), b.end());
  }

  // Per-sample comparisons of the band's input rows (channel-planar), fused
  // with the warp.
  void Compare(const ViewImages& v, const Mat3d& G, int ya, int rows_in, Span cols, const RefRows& ref,
               std::vector<std::int32_t>& cmp) const {
    const std::size_t n_in = static_cast<std::size_t>(rows_in) * W_;
    std::int32_t* c = cmp.data();
    const std::int32_t* g = ref.grey.data();
    switch (o_.cost) {
      case SweepCost::kSad: {
        const std::int32_t trunc = static_cast<std::int32_t>(std::lround(o_.sad_truncation * kFix));
        if (o_.bilinear) {
          for (int i = 0; i < rows_in; ++i) {
            const double y = ya + i;
            SadRow(v.quads.data(), v.grey->cols, v.grey->rows, static_cast<float>(G(0, 1) * y + G(0, 2)),
                   static_cast<float>(G(1, 1) * y + G(1, 2)), static_cast<float>(G(2, 1) * y + G(2, 2)),
                   static_cast<float>(G(0, 0)), static_cast<float>(G(1, 0)), static_cast<float>(G(2, 0)),
                   g + static_cast<std::size_t>(i) * W_, trunc, cols.xa, cols.xb, c + static_cast<std::size_t>(i) * W_);
          }
          break;
        }
        Warp<false>(v, G, W_, ya, rows_in, cols, o_.bilinear,
                    [&](std::size_t p, std::int32_t s) { c[p] = g[p] < 0 ? kOutside : std::min(std::abs(s - g[p]), trunc); },
                    [&](std::size_t p) { c[p] = kOutside; });
        break;
      }
      case SweepCost::kCensus: {
        const std::uint32_t* rc = ref.census.data();
        const std::int32_t* codes = v.census.ptr<std::int32_t>(0);
        const int stride = static_cast<int>(v.census.step1());
        for (int i = 0; i < rows_in; ++i) {
          const double y = ya + i;
          const std::size_t row = static_cast<std::size_t>(i) * W_;
          CensusRow(codes, stride, v.census.cols, v.census.rows, static_cast<float>(G(0, 1) * y + G(0, 2)),
                    static_cast<float>(G(1, 1) * y + G(1, 2)), static_cast<float>(G(2, 1) * y + G(2, 2)),
                    static_cast<float>(G(0, 0)), static_cast<float>(G(1, 0)), static_cast<float>(G(2, 0)), rc + row,
                    g + row, cols.xa, cols.xb, c + row);
        }
        break;
      }
      case SweepCost::kZncc:
        Warp<false>(v, G, W_, ya, rows_in, cols, o_.bilinear,
                    [&](std::size_t p, std::int32_t s) {
                      const bool ok = g[p] >= 0;
                      c[p] = ok ? s : kOutside;
                      c[n_in + p] = ok ? s * s : 0;
                      c[2 * n_in + p] = ok ? s * g[p] : 0;
                    },
                    [&](std::size_t p) { c[p] = kOutside, c[n_in + p] = 0, c[2 * n_in + p] = 0; });
        break;
    }
  }

  // Normalised cost of each band pixel for one view, folded into the rule's running sums.
  void Accumulate(int rows, Span cols, const std::vector<std::int32_t>& box, const std::vector<double>& ref_s,
                  const std::vector<double>& ref_ss, double w, std::vector<float>& sum,
                  std::vector<float>& count) const {
    for (int i = 0; i < rows; ++i) {
      const std::size_t a = static_cast<std::size_t>(i) * W_ + cols.xa, b = static_cast<std::size_t>(i) * W_ + cols.xb;
      AccumulatePixels(rows, a, b, box, ref_s, ref_ss, w, sum, count);
    }
  }

  void AccumulatePixels(int rows, std::size_t pa, std::size_t pb, const std::vector<std::int32_t>& box,
                        const std::vector<double>& ref_s, const std::vector<double>& ref_ss, double w,
                        std::vector<float>& sum, std::vector<float>& count) const {
    const std::size_t n = static_cast<std::size_t>(rows) * W_;
    const float accept = static_cast<float>(o_.aggregation.accept);
    if (o_.cost != SweepCost::kZncc) {
      const float norm = static_cast<float>(o_.cost == SweepCost::kSad ? 1.0 / (w * o_.sad_truncation * kFix) : 1.0 / (w * 24));
      AccumulateRow(box.data() + pa, static_cast<int>(pb - pa), norm, accept, sum.data() + pa, count.data() + pa);
      return;
    }
    for (std::size_t p = pa; p < pb; ++p) {
      if (box[p] >= kOutside) continue;
      const double sx = ref_s[p], sxx = ref_ss[p], sy = box[p], syy = box[n + p], sxy = box[2 * n + p];
      const double vx = sxx - sx * sx / w, vy = syy - sy * sy / w, cov = sxy - sx * sy / w;
      // Flat windows (σ below 1 grey level) carry no information: neutral cost.
      const double flat = w * kFix * kFix;
      const float c = vx < flat || vy < flat ? 0.5f : static_cast<float>((1 - cov / std::sqrt(vx * vy)) / 2);
      if (c < accept) sum[p] += c, count[p] += 1.f;
    }
  }

  // Label spans of the band's output pixels per tile of kTile columns: a
  // label is evaluated on the runs of tiles whose span holds it.
  static constexpr int kTile = 32;
  struct TileRanges {
    std::vector<int> lo, hi;
  };

  TileRanges BandTiles(int y0, int y1, const LabelRanges* ranges) const {
    const int n = (W_ + kTile - 1) / kTile;
    TileRanges t{std::vector<int>(n, 0), std::vector<int>(n, labels_.count() - 1)};
    if (!ranges) return t;
    for (int i = 0; i < n; ++i) {
      int lo = labels_.count(), hi = -1;
      for (int y = y0; y < y1; ++y)
        for (int x = i * kTile; x < std::min(W_, (i + 1) * kTile); ++x) {
          const std::size_t p = static_cast<std::size_t>(y) * W_ + x;
          lo = std::min<int>(lo, ranges->lo[p]), hi = std::max<int>(hi, ranges->hi[p]);
        }
      t.lo[i] = lo, t.hi[i] = hi;
    }
    return t;
  }

  void ActiveSpans(const TileRanges& t, int j, std::vector<Span>& spans) const {
    spans.clear();
    for (std::size_t i = 0; i < t.lo.size(); ++i) {
      if (j < t.lo[i] || j > t.hi[i]) continue;
      const int xa = static_cast<int>(i) * kTile, xb = std::min(W_, xa + kTile);
      if (!spans.empty() && spans.back().xb == xa) spans.back().xb = xb;
      else spans.push_back({xa, xb});
    }
  }

  // Writes label j of the band's pixels in `spans` (the volume holds kMaxCost
  // elsewhere: without ranges the one span is the whole row).
  void Store(int y0, int rows, int j, const std::vector<float>& sum, const std::vector<float>& count,
             const std::vector<Span>& spans, const LabelRanges* ranges, CostVolume* volume,
             BandedCostVolume* banded, int volume_y0) const {
    const int r = o_.window / 2;
    std::vector<std::uint16_t> v(W_);
    const float b1 = static_cast<float>(1 + o_.aggregation.b), k0 = static_cast<float>(o_.aggregation.k0);
    for (int i = 0; i < rows; ++i) {
      const int y = y0 + i;
      if (y < r || y >= H_ - r) {
        if (volume)
          for (const Span sp : spans)
            for (int x = sp.xa; x < sp.xb; ++x) volume->pixel(x, y - volume_y0)[j] = kMaxCost;
        continue;  // (a banded volume starts as kMaxCost)
      }
      const std::size_t row = static_cast<std::size_t>(i) * W_;
      FinishRow(sum.data() + row, count.data() + row, W_, b1, k0, static_cast<float>(o_.cost_scale), o_.offset, v.data());
      for (int x = 0; x < std::min(r, W_); ++x) v[x] = v[W_ - 1 - x] = kMaxCost;
      if (ranges) {
        const std::int16_t* lo = ranges->lo.data() + static_cast<std::size_t>(y) * W_;
        const std::int16_t* hi = ranges->hi.data() + static_cast<std::size_t>(y) * W_;
        for (int x = 0; x < W_; ++x)
          if (j < lo[x] || j > hi[x]) v[x] = kMaxCost;
      }
      if (banded) {
        for (const Span sp : spans)
          for (int x = sp.xa; x < sp.xb; ++x)
            if (banded->stored(x, y, j)) banded->cost(x, y, j) = v[x];
        continue;
      }
      std::uint16_t* out = volume->row(y - volume_y0) + j;
      const std::size_t stride = static_cast<std::size_t>(volume->stride());
      for (const Span sp : spans)
        for (int x = sp.xa; x < sp.xb; ++x) out[static_cast<std::size_t>(x) * stride] = v[x];
    }
  }

  const cv::Mat& ref_;
  const std::vector<SweepView>& views_;
  const InverseDepthLabels& labels_;
  const PlaneSweepOptions& o_;
  const int W_, H_;
  std::vector<ViewImages> images_;
  cv::Mat ref_census_;
};

}  // namespace

namespace {

void CheckSweepInput(const cv::Mat& reference, const std::vector<SweepView>& views, const PlaneSweepOptions& options,
                     const LabelRanges* ranges) {
  options.Check();
  if (reference.empty() || reference.type() != CV_8UC1) throw InvalidArgument("plane sweep: reference must be 8-bit grey");
  if (views.empty()) throw InvalidArgument("plane sweep: no neighbour views");
  if (views.size() > 255) throw InvalidArgument("plane sweep: at most 255 views");
  for (const SweepView& v : views)
    if (v.grey.empty() || v.grey.type() != CV_8UC1 || v.grey.cols < 2 || v.grey.rows < 2)
      throw InvalidArgument("plane sweep: every view must be an 8-bit grey image of at least 2 × 2 pixels");
  if (ranges && (ranges->width != reference.cols || ranges->height != reference.rows ||
                 ranges->lo.size() != reference.total() || ranges->hi.size() != reference.total()))
    throw InvalidArgument("plane sweep: the label ranges differ in size from the reference");
}

void RunBands(const cv::Mat& reference, const std::vector<SweepView>& views, const InverseDepthLabels& labels,
              const PlaneSweepOptions& options, const LabelRanges* ranges, CostVolume* volume,
              BandedCostVolume* banded) {
  const Sweeper sweeper(reference, views, labels, options);
  const int bands = (reference.rows + kRowBand - 1) / kRowBand;
  ParallelFor(0, bands, [&](std::int64_t b0, std::int64_t b1) {
    for (std::int64_t b = b0; b < b1; ++b) {
      const int y0 = static_cast<int>(b) * kRowBand;
      sweeper.Band(y0, std::min(reference.rows, y0 + kRowBand), ranges, volume, banded);
    }
  });
}

}  // namespace

struct PlaneSweepBands::Impl {
  Impl(const cv::Mat& reference, const std::vector<SweepView>& views, const InverseDepthLabels& labels,
       const PlaneSweepOptions& options, const LabelRanges* ranges)
      : options(options), ranges(ranges), sweeper(reference, views, labels, this->options) {}
  const PlaneSweepOptions options;  // a copy: the sweeper keeps a reference
  const LabelRanges* ranges;
  const Sweeper sweeper;
};

PlaneSweepBands::PlaneSweepBands(const cv::Mat& reference, const std::vector<SweepView>& views,
                                 const InverseDepthLabels& labels, const PlaneSweepOptions& options,
                                 const LabelRanges* ranges)
    : width_(reference.cols), height_(reference.rows), labels_(labels.count()) {
  CheckSweepInput(reference, views, options, ranges);
  impl_ = std::make_unique<Impl>(reference, views, labels, options, ranges);
}

PlaneSweepBands::~PlaneSweepBands() = default;

void PlaneSweepBands::Compute(int band, CostVolume& rows) const {
  const int y0 = band * kRowBand, y1 = std::min(height_, y0 + kRowBand);
  if (band < 0 || y0 >= height_) throw InvalidArgument("plane sweep: band out of range");
  if (rows.width() != width_ || rows.height() < y1 - y0 || rows.labels() != labels_)
    throw InvalidArgument("plane sweep: band buffer of the wrong size");
  // Labels a range excludes, and the padding lanes, read as kMaxCost (as in
  // PlaneSweep); without ranges the sweep overwrites every label.
  for (int i = 0; i < y1 - y0; ++i) {
    std::uint16_t* row = rows.row(i);
    const std::size_t stride = static_cast<std::size_t>(rows.stride());
    if (impl_->ranges) {
      std::fill(row, row + static_cast<std::size_t>(width_) * stride, static_cast<std::uint16_t>(kMaxCost));
      continue;
    }
    for (int x = 0; x < width_; ++x)
      std::fill(row + x * stride + labels_, row + (x + 1) * stride, static_cast<std::uint16_t>(kMaxCost));
  }
  impl_->sweeper.Band(y0, y1, impl_->ranges, &rows, nullptr, y0);
}

CostVolume PlaneSweep(const cv::Mat& reference, const std::vector<SweepView>& views, const InverseDepthLabels& labels,
                      const PlaneSweepOptions& options, const LabelRanges* ranges) {
  CheckSweepInput(reference, views, options, ranges);
  CostVolume volume(reference.cols, reference.rows, labels.count());
  // Padding lanes hold kMaxCost (cost_volume.h); with ranges so does every
  // label the sweep skips.
  for (int y = 0; y < reference.rows && ranges; ++y)
    std::fill(volume.row(y), volume.row(y) + static_cast<std::size_t>(reference.cols) * volume.stride(),
              static_cast<std::uint16_t>(kMaxCost));
  for (int y = 0; y < reference.rows && !ranges; ++y) {
    std::uint16_t* row = volume.row(y);
    for (int x = 0; x < reference.cols; ++x)
      std::fill(row + static_cast<std::size_t>(x) * volume.stride() + labels.count(),
                row + static_cast<std::size_t>(x + 1) * volume.stride(), static_cast<std::uint16_t>(kMaxCost));
  }
  RunBands(reference, views, labels, options, ranges, &volume, nullptr);
  return volume;
}

BandedCostVolume PlaneSweepBanded(const cv::Mat& reference, const std::vector<SweepView>& views,
                                  const InverseDepthLabels& labels, const PlaneSweepOptions& options,
                                  const LabelRanges& ranges) {
  CheckSweepInput(reference, views, options, &ranges);
  BandedCostVolume banded(ranges, labels.count());
  RunBands(reference, views, labels, options, &banded.ranges(), nullptr, &banded);
  return banded;
}

}  // namespace v2m::dense
