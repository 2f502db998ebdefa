#include "v2m/dense/stereo.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/dense/disparity_filters.h"
#include "v2m/dense/dp.h"
#include "v2m/dense/kernels.h"
#include "v2m/dense/sgm.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace v2m::dense {

StereoMethod ParseStereoMethod(const std::string& name) {
  if (name == "local") return StereoMethod::kLocal;
  if (name == "dp") return StereoMethod::kDp;
  if (name == "sgm") return StereoMethod::kSgm;
  throw InvalidArgument("method '" + name + "': expected sgm, dp or local");
}

const char* StereoMethodName(StereoMethod method) {
  switch (method) {
    case StereoMethod::kLocal: return "local";
    case StereoMethod::kDp: return "dp";
    case StereoMethod::kSgm: return "sgm";
  }
  return "?";
}

void StereoOptions::Check(int width) const {
  if (max_disparity <= 0 || max_disparity >= width)
    throw InvalidArgument("--max-disp " + std::to_string(max_disparity) + ": expected 1 … " +
                          std::to_string(width - 1) + " (less than the image width " + std::to_string(width) + ")");
  cost.Check();
  if (method == StereoMethod::kSgm && paths != 8 && paths != 16)
    throw InvalidArgument("--paths " + std::to_string(paths) + ": expected 8 or 16");
  if (p1 < 0 || p1 > kMaxPenalty)
    throw InvalidArgument("--p1 " + std::to_string(p1) + ": expected 0 (automatic) … " + std::to_string(kMaxPenalty));
  if (p2 < 0 || p2 > kMaxPenalty || (p2 > 0 && p1 > 0 && p2 < p1))
    throw InvalidArgument("--p2 " + std::to_string(p2) + ": expected 0 (automatic) or λ1 … " +
                          std::to_string(kMaxPenalty));
  if (p2_gradient < 0 || p2_gradient > 255)
    throw InvalidArgument("--p2-gradient " + std::to_string(p2_gradient) + ": expected 0 … 255");
  if (method != StereoMethod::kLocal && p1 == 0 && max_disparity < 3)
    throw InvalidArgument("automatic penalties need --max-disp ≥ 3 (or give --p1)");
  auto_penalty.Check();
  if (lr_max_diff < 0) throw InvalidArgument("--lr-max-diff: expected ≥ 0");
  if (uniqueness < 0 || uniqueness > 99) throw InvalidArgument("--uniqueness " + std::to_string(uniqueness) + ": expected 0 … 99");
}

namespace {

cv::Mat ToGrey(const cv::Mat& image, const char* which) {
  if (image.empty()) throw InvalidArgument(std::string(which) + " image is empty");
  if (image.depth() != CV_8U) throw InvalidArgument(std::string(which) + " image: expected 8-bit pixels");
  cv::Mat grey;
  switch (image.channels()) {
    case 1: grey = image; break;
    case 3: cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY); break;
    default: throw InvalidArgument(std::string(which) + " image: expected 1, 3 or 4 channels");
  }
  return grey.isContinuous() ? grey : grey.clone();
}

// The W × H maps the optimisers fill. The right image's labels are kept for
// the whole image only by DP (SGM and local check each row as it is done).
struct Maps {
  Maps(int W, int H, const StereoOptions& o)
      : left(static_cast<std::size_t>(W) * H),
        right(o.method == StereoMethod::kDp && o.lr_check ? static_cast<std::size_t>(W) * H : 0),
        unique(static_cast<std::size_t>(W) * H, 1), disparity(H, W, CV_32F),
        unique_rejects(static_cast<std::size_t>(H), 0), lr_rejects(static_cast<std::size_t>(H), 0) {
    if (o.confidence) confidence.create(H, W, CV_32F);
  }
  std::vector<std::int16_t> left, right;
  std::vector<std::uint8_t> unique;
  cv::Mat disparity, confidence;
  std::vector<int> unique_rejects, lr_rejects;  // per row
};

std::size_t ScratchElems(int W, int S) { return 2 * (static_cast<std::size_t>(W) + S + 32); }

// Per-thread scratch of the winner selection: the kernel's, and the right
// image's labels of the row.
struct WinnerScratch {
  std::vector<std::uint16_t> kernel;
  std::vector<std::int16_t> right;
  void Resize(int W, int S) {
    kernel.resize(ScratchElems(W, S));
    right.resize(static_cast<std::size_t>(W));
  }
};

// Winners of row y from its W × stride values, then the row's validity:
// uniqueness (when asked for) and the left–right check.
void WinnersOfRow(Maps& m, int y, const std::uint16_t* row, int W, int D, int S, const StereoOptions& o,
                  const internal::Kernels& k, WinnerScratch& scratch) {
  internal::WinnerRowArgs a;
  const std::size_t off = static_cast<std::size_t>(y) * W;
  a.row = row;
  a.width = W, a.labels = D, a.stride = S;
  a.uniqueness = o.uniqueness;
  a.subpixel = o.subpixel;
  a.left = m.left.data() + off;
  a.left_sub = m.disparity.ptr<float>(y);
  a.confidence = o.confidence ? m.confidence.ptr<float>(y) : nullptr;
  a.unique = o.uniqueness > 0 ? m.unique.data() + off : nullptr;
  a.right = o.lr_check ? scratch.right.data() : nullptr;
  a.scratch = scratch.kernel.data();
  k.winner_row(a);
  std::uint8_t* valid = m.unique.data() + off;
  if (o.uniqueness > 0) m.unique_rejects[y] = static_cast<int>(std::count(valid, valid + W, std::uint8_t{0}));
  if (o.lr_check)
    m.lr_rejects[y] = LeftRightCheckRow(a.left, a.right, W, o.lr_max_diff, o.keep_out_of_frame, valid);
}

// The data-cost view of a DP label: parabola (only at a local minimum) and
// the margin to the best label |j − j*| > 1.
void DpPixel(const std::uint16_t* c, int D, int j, bool subpixel, float* sub, float* conf) {
  std::uint16_t second = 0xFFFF;
  for (int i = 0; i < D; ++i)
    if (i < j - 1 || i > j + 1) second = std::min(second, c[i]);
  const int best = c[j];
  *conf = second == 0xFFFF ? 1.f : second == 0 || second <= best ? 0.f : static_cast<float>(second - best) / second;
  float v = static_cast<float>(j);
  if (subpixel && j > 0 && j < D - 1 && c[j - 1] >= best && c[j + 1] >= best) {
    const int denom = c[j - 1] + c[j + 1] - 2 * best;
    if (denom > 0) v += static_cast<float>(c[j - 1] - c[j + 1]) / static_cast<float>(2 * denom);
  }
  *sub = v;
}

// Right-reference costs of a row: cr(xr, j) = c(xr + j, j); labels with
// xr + j ≥ W (out of frame for the right image) get the best in-frame cost.
void RightCosts(const std::uint16_t* c, int W, int D, int S, std::uint16_t* cr) {
  for (int xr = 0; xr < W; ++xr) {
    std::uint16_t* o = cr + static_cast<std::size_t>(xr) * S;
    const int n = std::min(D, W - xr);
    std::uint16_t best = 0xFFFF;
    for (int j = 0; j < n; ++j) best = std::min(best, o[j] = c[static_cast<std::size_t>(xr + j) * S + j]);
    for (int j = n; j < D; ++j) o[j] = best;
    for (int j = D; j < S; ++j) o[j] = static_cast<std::uint16_t>(kMaxCost);
  }
}

}  // namespace

StereoCostOptions StereoCensusWindow(const StereoOptions& o) {
  StereoCostOptions c = o.cost;
  if (c.census_width == 0 && c.census_height == 0 && o.method == StereoMethod::kSgm) c.census_width = 7, c.census_height = 5;
  return c.Resolved();
}

std::size_t StereoPeakBytes(int W, int H, const StereoOptions& o) {
  // left labels, validity, disparity, [confidence], [DP: right labels]; per-row counts
  const std::size_t per_pixel = 2 + 1 + 4 + (o.confidence ? 4 : 0) + (o.method == StereoMethod::kDp && o.lr_check ? 2 : 0);
  const std::size_t maps = static_cast<std::size_t>(W) * H * per_pixel + 2 * sizeof(int) * static_cast<std::size_t>(H);
  const std::size_t row_scratch = ScratchElems(W, PaddedLabels(o.max_disparity)) * 2 + 2 * static_cast<std::size_t>(W);
  const std::size_t S = static_cast<std::size_t>(PaddedLabels(o.max_disparity));
  const std::size_t readers = 2 * RectifiedReaderBytes(W, o.max_disparity, StereoCensusWindow(o));
  switch (o.method) {
    case StereoMethod::kSgm: {
      SgmOptions s;
      s.paths = o.paths, s.p2_gradient = o.p2_gradient;
      return maps + SgmBytes(W, H, o.max_disparity, s) + readers + 2 * row_scratch;
    }
    case StereoMethod::kDp:
      return maps + readers + 2 * (W * S * 2 + static_cast<std::size_t>(W) * o.max_disparity + 16 * W);
    case StereoMethod::kLocal: return maps + readers + 2 * row_scratch;
  }
  return maps;
}

StereoResult MatchRectified(const cv::Mat& left_in, const cv::Mat& right_in, const StereoOptions& o,
                            SgmWorkspace* workspace) {
  const cv::Mat left = ToGrey(left_in, "left"), right = ToGrey(right_in, "right");
  if (left.size() != right.size())
    throw InvalidArgument("the left image (" + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                          ") and the right image (" + std::to_string(right.cols) + "x" + std::to_string(right.rows) +
                          ") differ in size");
  o.Check(left.cols);
  const int W = left.cols, H = left.rows, D = o.max_disparity, S = PaddedLabels(D);
  StereoCostOptions cost = StereoCensusWindow(o);
  auto costs = MakeRectifiedCostSource(left, right, D, cost);

  StereoResult result;
  if (o.method != StereoMethod::kLocal) {
    if (o.p1 == 0) {
      result.auto_penalties = AutoPenalties(*costs, o.auto_penalty);
      const double l1 = result.auto_penalties.lambda1;
      const double l2 = o.p2 > 0 ? std::max<double>(o.p2, l1) : result.auto_penalties.lambda2;
      // Scale the costs down with λ2 when it exceeds the 16-bit budget.
      const double scale = l2 > kMaxPenalty ? kMaxPenalty / l2 : 1.0;
      if (scale < 1) {
        cost.max_cost = std::max(1, static_cast<int>(cost.max_cost * scale));
        costs = MakeRectifiedCostSource(left, right, D, cost);
      }
      result.p1 = std::clamp(static_cast<int>(std::lround(l1 * scale)), 1, kMaxPenalty);
      result.p2 = std::clamp(static_cast<int>(std::lround(l2 * scale)), result.p1, kMaxPenalty);
    } else {
      result.p1 = o.p1;
      result.p2 = o.p2 > 0 ? o.p2 : std::min(kMaxPenalty, static_cast<int>(o.auto_penalty.ratio * o.p1 + 0.5));
    }
  }

  result.max_cost = cost.max_cost;
  Maps maps(W, H, o);
  const internal::Kernels& k = internal::ActiveKernels();
  const std::int64_t bands = (H + kRowBand - 1) / kRowBand;
  switch (o.method) {
    case StereoMethod::kSgm: {
      SgmOptions s;
      s.paths = o.paths, s.p1 = result.p1, s.p2 = result.p2, s.p2_gradient = o.p2_gradient;
      AggregateSgm(*costs, s, left, [&](int y, const std::uint16_t* sums, const std::uint16_t*) {
        thread_local WinnerScratch scratch;
        scratch.Resize(W, S);
        WinnersOfRow(maps, y, sums, W, D, S, o, k, scratch);
      }, nullptr, workspace);
      break;
    }
    case StereoMethod::kLocal:
      ParallelFor(0, bands, [&](std::int64_t b0, std::int64_t b1) {
        WinnerScratch scratch;
        scratch.Resize(W, S);
        for (std::int64_t b = b0; b < b1; ++b) {
          const int y0 = static_cast<int>(b) * kRowBand, y1 = std::min(H, y0 + kRowBand);
          auto reader = costs->Rows(y0, y1, true);
          for (int y = y0; y < y1; ++y) WinnersOfRow(maps, y, reader->Next(), W, D, S, o, k, scratch);
        }
      });
      break;
    case StereoMethod::kDp:
      ParallelFor(0, bands, [&](std::int64_t b0, std::int64_t b1) {
        DpScratch scratch;
        AlignedArray<std::uint16_t> cr(static_cast<std::size_t>(W) * S);
        for (std::int64_t b = b0; b < b1; ++b) {
          const int y0 = static_cast<int>(b) * kRowBand, y1 = std::min(H, y0 + kRowBand);
          auto reader = costs->Rows(y0, y1, true);
          for (int y = y0; y < y1; ++y) {
            const std::uint16_t* c = reader->Next();
            const std::size_t off = static_cast<std::size_t>(y) * W;
            RowDp(c, W, D, S, result.p1, result.p2, maps.left.data() + off, scratch);
            float* sub = maps.disparity.ptr<float>(y);
            float* conf = o.confidence ? maps.confidence.ptr<float>(y) : nullptr;
            float unused;
            for (int x = 0; x < W; ++x)
              DpPixel(c + static_cast<std::size_t>(x) * S, D, maps.left[off + x], o.subpixel, sub + x,
                      conf ? conf + x : &unused);
            if (o.lr_check) {
              RightCosts(c, W, D, S, cr.data());
              RowDp(cr.data(), W, D, S, result.p1, result.p2, maps.right.data() + off, scratch);
            }
          }
        }
      });
      break;
  }

  // Validity: uniqueness, then the cross-check (SGM and local did both row
  // by row; DP checks against its own right-image labels now).
  const std::size_t N = static_cast<std::size_t>(W) * H;
  std::vector<std::uint8_t>& valid = maps.unique;  // reused in place
  result.pixels = static_cast<long long>(N);
  for (int y = 0; y < H; ++y) result.rejected_uniqueness += maps.unique_rejects[y], result.rejected_lr += maps.lr_rejects[y];
  if (o.method == StereoMethod::kDp && o.lr_check)
    result.rejected_lr = LeftRightCheck(maps.left.data(), maps.right.data(), W, H, o.lr_max_diff,
                                        o.keep_out_of_frame, valid.data());
  float* disp = maps.disparity.ptr<float>(0);
  float* conf = o.confidence ? maps.confidence.ptr<float>(0) : nullptr;
  if (o.median) MedianFilter3x3(disp, valid.data(), W, H);
  if (o.fill) FillInvalid(disp, valid.data(), W, H);
  // Final values; counts per band, summed in band order.
  struct Counts {
    long long valid = 0, filled = 0, out_of_frame = 0;
  };
  const Counts counts = DeterministicReduce(
      0, H, kRowBand, Counts{},
      [&](std::int64_t y0, std::int64_t y1) {
        Counts c;
        for (std::int64_t y = y0; y < y1; ++y) {
          const std::size_t row = static_cast<std::size_t>(y) * W;
          std::uint8_t* v = valid.data() + row;
          float* d = disp + row;
          const std::int16_t* left = maps.left.data() + row;
          // Branch-free, so that the compiler vectorises it: disparity 0 is
          // "no value" in the output; 1 = matched, 2 = filled.
          int n_valid = 0, n_filled = 0, n_out = 0;
          for (int x = 0; x < W; ++x) {
            const std::uint8_t vx = d[x] > 0 ? v[x] : std::uint8_t{0};
            v[x] = vx;
            d[x] = vx ? d[x] : 0.f;
            n_valid += vx != 0;
            n_filled += vx > 1;
            n_out += (vx == 1) & (left[x] > x);  // no cross-check possible
          }
          c.valid += n_valid, c.filled += n_filled, c.out_of_frame += n_out;
          if (conf)
            for (int x = 0; x < W; ++x) {
              float* q = conf + row + x;
              *q = v[x] != 1 ? 0.f : left[x] > x ? *q * 0.5f : *q;
            }
        }
        return c;
      },
      [](Counts a, const Counts& b) {
        a.valid += b.valid, a.filled += b.filled, a.out_of_frame += b.out_of_frame;
        return a;
      });
  result.valid = counts.valid, result.filled = counts.filled, result.out_of_frame = counts.out_of_frame;
  result.disparity = maps.disparity;
  result.confidence = maps.confidence;
  return result;
}

}  // namespace v2m::dense
