// Semi-global matching (Hirschmüller; dissertation Sec. 4.5.3, spec §8.3.7),
// independent of how the data costs were made.
//
// For every path direction r and pixel x with predecessor y = x − r:
//
//   L_r(x, j) = c(x, j) + min( L_r(y, j), L_r(y, j ± 1) + λ1, min_i L_r(y, i) + λ2 )
//               − min_i L_r(y, i)                                        (4.24, 4.25)
//
// and the aggregated cost is C(x, j) = Σ_r L_r(x, j). All arithmetic is
// 16-bit: with costs ≤ 2047 and λ1 ≤ λ2 ≤ 2047 every L_r ≤ 4094 and the sum
// of 16 paths ≤ 65504.
//
// Paths: 8 (the horizontal, vertical and diagonal directions) or 16 (plus the
// knight moves (±1, ±2), (±2, ±1)), as in the thesis (spec §15 item 27).
//
// How it runs — two sweeps, one uint16 volume:
//   * the forward sweep visits the rows top-down and each row left to right
//     and computes the paths that come from above or from the left (4 of 8,
//     8 of 16); the backward sweep visits the rows bottom-up, right to left,
//     and computes the others. Each keeps only the previous one or two rows
//     of L per path and reads the data costs row by row from the CostSource
//     (a binocular source recomputes them with running box filters, so no
//     cost volume is ever stored);
//   * the two sweeps run concurrently (one per core) and meet in the middle:
//     whichever sweep reaches a row first stores its partial sum in the
//     aggregated volume, the other adds its own partial sum and hands the
//     finished row to the sink. The sum is the same whichever came first, so
//     the result does not depend on the thread count or timing.
// Peak memory: 2·W·H·stride bytes for the volume plus O(W·stride) per sweep
// (SgmBytes()).
#pragma once

#include "v2m/dense/cost_volume.h"

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>

namespace v2m::dense {

struct SgmOptions {
  int paths = 8;  // 8 or 16
  // Penalties in cost units, 1 ≤ λ1 ≤ λ2 ≤ 2047.
  int p1 = 0;
  int p2 = 0;
  // Adaptive λ2 by the guide image's intensity step ΔI between a pixel and
  // its predecessor on the path: λ2' = max(λ1, ⌊λ2 · g / max(g, |ΔI|)⌋)
  // (Hirschmüller's λ2 / |ΔI|, but unchanged for steps up to g grey levels).
  // 0 = off; needs a guide image.
  int p2_gradient = 0;

  // Throws InvalidArgument naming the field.
  void Check() const;
};

// Memory AggregateSgm may keep between calls: the aggregated volume and the
// sweeps' row buffers. Reusing one workspace for images of the same size
// saves the allocation and the kernel's zeroing of fresh pages (≈ 0.1 ms per
// MiB). Not thread-safe: one workspace per concurrent call.
class SgmWorkspace {
 public:
  SgmWorkspace();
  ~SgmWorkspace();
  SgmWorkspace(const SgmWorkspace&) = delete;
  SgmWorkspace& operator=(const SgmWorkspace&) = delete;
  std::size_t bytes() const;  // currently held
  void Release();             // frees everything

  struct Buffers;  // opaque

 private:
  friend class SgmAccess;
  Buffers* buffers_;
};

// Receives each finished row of aggregated costs: W × stride uint16, image x
// order, padding lanes 0xFFFF, and the same row's data costs as the cost
// source returned them (so that a source which recomputes its rows need not
// be read a third time for a sub-pixel step on the data costs). Called
// exactly once per row, from either sweep's thread, rows in no particular
// order; the pointers are valid during the call only.
using SgmRowSink = std::function<void(int y, const std::uint16_t* sums, const std::uint16_t* data)>;

// Runs SGM over `costs`. guide: CV_8UC1 of the cost size, needed only when
// p2_gradient > 0. If `aggregated` is not null it receives the whole
// aggregated volume.
// workspace: optional, see SgmWorkspace (ignored when `aggregated` is given,
// which takes the volume).
void AggregateSgm(const CostSource& costs, const SgmOptions& options, const cv::Mat& guide, const SgmRowSink& sink,
                  CostVolume* aggregated = nullptr, SgmWorkspace* workspace = nullptr);

// The aggregated volume alone.
CostVolume AggregateSgm(const CostSource& costs, const SgmOptions& options, const cv::Mat& guide = {});

// Bytes AggregateSgm allocates (volume + both sweeps' buffers), excluding the
// cost source's readers.
std::size_t SgmBytes(int width, int height, int labels, const SgmOptions& options);

}  // namespace v2m::dense
