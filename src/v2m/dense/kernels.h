// Internal: the hot kernels of the dense module behind one table of function
// pointers, one table per instruction set (kernels_scalar.cc,
// kernels_avx2.cc). Every kernel of both tables computes exactly the same
// numbers; the tables differ only in speed. Not a public API.
//
// Layout conventions: a "row" of per-label values is W pixels × `stride`
// lanes (stride = PaddedLabels(D)); "reversed" right-image rows are indexed by
// i = W − 1 − x_right, so that the right pixels x − d of the labels d = 0, 1, …
// of a left pixel x are contiguous: rev[W − 1 − x + d]. Reversed rows are
// extended past W by clamping (x_right < 0 reads x_right = 0) and are at least
// W + stride + 32 long.
#pragma once

#include "v2m/dense/simd.h"

#include <cstddef>
#include <cstdint>

namespace v2m::dense::internal {

// One SGM path of a sweep, in the sweep's local coordinates (i along the row
// in sweep order, rows in sweep order): the predecessor of (i, row) is
// (i − rx, row − ry). Slot arrays hold `slot_stride` uint16 per pixel: stride
// label lanes, then 16 guard lanes; guard lane 0 and 15 are 0xFFFF, guard
// lane 1 holds min_j L of the pixel. An array starts after one leading guard
// vector, so element −1 of slot 0 is 0xFFFF too.
struct SgmPath {
  int rx = 0, ry = 0;
  const std::uint16_t* prev = nullptr;  // slots of row `row − ry` (nullptr: no predecessor row)
  std::uint16_t* cur = nullptr;         // slots of the current row (may equal prev when ry = 0)
  const std::uint16_t* p2 = nullptr;    // per-pixel λ2 by local i, or nullptr: the constant p2
  bool ring = false;                    // ry = 0: two slots, pixel i in slot i mod 2
};

struct SgmRowArgs {
  const std::uint16_t* cost = nullptr;  // W × stride, image x order
  std::uint16_t* sum = nullptr;         // this row of the aggregated volume, image x order
  std::uint16_t* out = nullptr;         // second pass: the final sums (W × stride), padding lanes 0xFFFF
  bool first = true;                    // first pass: sum = Σ paths; second: out = sum + Σ paths
  bool write_back = false;              // second pass: also sum = out
  bool reversed = false;                // local i ↔ image x = W − 1 − i
  int width = 0, labels = 0, stride = 0, slot_stride = 0;
  int npaths = 0;
  SgmPath paths[8];
  std::uint16_t p1 = 0, p2 = 0;
  const std::uint16_t* zero_slot = nullptr;  // a slot of zeros (with zero guards) for path starts
};

struct WinnerRowArgs {
  const std::uint16_t* row = nullptr;  // W × stride values (costs or aggregated sums)
  int width = 0, labels = 0, stride = 0;
  int uniqueness = 0;  // percent
  bool subpixel = true;
  std::int16_t* left = nullptr;       // W: argmin label (smallest on ties)
  float* left_sub = nullptr;          // W: parabola-refined label
  float* confidence = nullptr;        // W or nullptr: 1 − best / second best (|j − j*| > 1), 0 … 1
  std::uint8_t* unique = nullptr;     // W or nullptr: 1 when second·(100 − u) ≥ best·100
                                      // (the second best is only searched when one of the two is asked for)
  std::int16_t* right = nullptr;      // W or nullptr: per right pixel xr, argmin_j row(xr + j, j) (smallest j on ties)
  std::uint16_t* scratch = nullptr;   // 2·(W + stride + 32) uint16
};

// One output row of the 3×3 median over valid pixels (disparity_filters.h).
// src: the input rows y − 1, y, y + 1 that lie inside the image, in this
// order (`rows` of them: 3, or fewer at the image border); valid: the same
// rows' validity. Pixels with valid_centre[x] = 0 are not
// written.
struct MedianRowArgs {
  const float* src[3] = {nullptr, nullptr, nullptr};
  const std::uint8_t* valid[3] = {nullptr, nullptr, nullptr};
  int rows = 3;
  int width = 0;
  const std::uint8_t* valid_centre = nullptr;
  float* out = nullptr;
};

struct Kernels {
  SimdLevel level;
  // m[x·stride + j] = min(|left[x] − right_rev[W−1−x+j]|, trunc), all stride lanes.
  void (*sad_row)(const std::uint8_t* left, const std::uint8_t* right_rev, int width, int stride, int trunc,
                  std::uint8_t* m);
  // m[x·stride + j] = popcount(left[x] ^ right_rev[W−1−x+j]) for all stride lanes.
  // left_planes, right_planes: the same descriptors as `planes` nibble planes
  // (left plane p, pixel x at left_planes[p·width + x] = (left[x] >> 4p) & 15;
  // right_planes[p·plane_len + i] = (right_rev[i] >> 4p) & 15). The portable
  // kernel reads the descriptors, the AVX2 kernel the planes (the other
  // pointers may be null).
  void (*census_row)(const std::uint64_t* left, const std::uint8_t* left_planes, const std::uint64_t* right_rev,
                     const std::uint8_t* right_planes, int planes, int plane_len, int width, int stride,
                     std::uint8_t* m);
  // acc[i] += add[i] (− sub[i] when sub is not null), i < n.
  void (*accumulate)(std::uint16_t* acc, const std::uint8_t* add, const std::uint8_t* sub, std::size_t n);
  // raw(x) = Σ_{u=−r..r} colsum(clamp(x+u)) per lane; out = raw·a + ((raw·b) >> 16).
  // scratch: stride uint16.
  void (*box_scale_row)(const std::uint16_t* colsum, int width, int stride, int radius, std::uint16_t a,
                        std::uint16_t b, std::uint16_t* scratch, std::uint16_t* out);
  // accumulate(colsum, add, sub, W·stride) then box_scale_row, in one pass.
  void (*update_box_scale_row)(std::uint16_t* colsum, const std::uint8_t* add, const std::uint8_t* sub, int width,
                               int stride, int radius, std::uint16_t a, std::uint16_t b, std::uint16_t* scratch,
                               std::uint16_t* out);
  // The census transform of row y as nibble planes (CensusRowPlanes in stereo_costs.h).
  // rows: the 8-bit image rows clamp(y − h/2) … clamp(y + h/2); ext: scratch of
  // CensusExtBytes(W, cw, ch).
  void (*census_planes)(const std::uint8_t* const* rows, int width, int cw, int ch, std::uint8_t* planes,
                        std::uint8_t* ext);
  // out[i] = m[i]·a + ((m[i]·b) >> 16), i < n.
  void (*scale_row)(const std::uint8_t* m, std::size_t n, std::uint16_t a, std::uint16_t b, std::uint16_t* out);
  // Out-of-frame labels (j > x) of the pixels x < D − 1 get
  // ⌊(min_{j ≤ x} c(x, j) + ⌊mean_{j ≤ x} c(x, j)⌋) / 2⌋; padding lanes get kMaxCost.
  void (*finish_cost_row)(std::uint16_t* row, int width, int labels, int stride);
  void (*sgm_row)(const SgmRowArgs& args);
  void (*winner_row)(const WinnerRowArgs& args);
  void (*median_row)(const MedianRowArgs& args);
  // Per pixel x0 ≤ x < W of a cost row: the first label of the smallest cost
  // among 0 … labels−1 and the sum of those costs (automatic penalties).
  void (*cost_stats_row)(const std::uint16_t* row, int x0, int width, int labels, int stride, std::int16_t* best_j,
                         std::uint32_t* total);
};

inline std::size_t CensusExtBytes(int width, int cw, int ch) {
  return static_cast<std::size_t>(ch) * (static_cast<std::size_t>(width) + cw + 32);
}

const Kernels& ScalarKernels();
// Only valid when the CPU supports AVX2.
const Kernels& Avx2Kernels();
// The table for ActiveSimdLevel().
const Kernels& ActiveKernels();

}  // namespace v2m::dense::internal
