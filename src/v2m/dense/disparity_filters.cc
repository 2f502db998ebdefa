#include "v2m/dense/disparity_filters.h"

#include "v2m/core/parallel.h"
#include "v2m/dense/cost_volume.h"
#include "v2m/dense/kernels.h"

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace v2m::dense {

int LeftRightCheckRow(const std::int16_t* left, const std::int16_t* right, int W, int max_diff,
                      bool keep_out_of_frame, std::uint8_t* valid) {
  int n = 0;
  for (int x = 0; x < W; ++x) {
    if (!valid[x]) continue;
    const int d = left[x], xr = x - d;
    const bool ok = xr < 0 ? keep_out_of_frame : std::abs(d - right[xr]) <= max_diff;
    if (!ok) valid[x] = 0, ++n;
  }
  return n;
}

long long LeftRightCheck(const std::int16_t* left, const std::int16_t* right, int W, int H, int max_diff,
                         bool keep_out_of_frame, std::uint8_t* valid) {
  return DeterministicReduce(
      0, H, kRowBand, 0LL,
      [&](std::int64_t y0, std::int64_t y1) {
        long long n = 0;
        for (std::int64_t y = y0; y < y1; ++y) {
          const std::size_t o = static_cast<std::size_t>(y) * W;
          n += LeftRightCheckRow(left + o, right + o, W, max_diff, keep_out_of_frame, valid + o);
        }
        return n;
      },
      [](long long a, long long b) { return a + b; });
}

void MedianFilter3x3(float* disparity, const std::uint8_t* valid, int W, int H) {
  // Bands of rows write their rows of the output; every band reads the
  // original values, so the input is copied once (W × H floats).
  std::vector<float> src(disparity, disparity + static_cast<std::size_t>(W) * H);
  const std::int64_t bands = (H + kRowBand - 1) / kRowBand;
  const internal::Kernels& k = internal::ActiveKernels();
  ParallelFor(0, bands, [&](std::int64_t b0, std::int64_t b1) {
    for (std::int64_t b = b0; b < b1; ++b) {
      const int y0 = static_cast<int>(b) * kRowBand, y1 = std::min(H, y0 + kRowBand);
      for (int y = y0; y < y1; ++y) {
        // The distinct rows y − 1, y, y + 1 inside the image, in that order.
        internal::MedianRowArgs a;
        int n = 0;
        for (const int r : {y - 1, y, y + 1}) {
          if (r < 0 || r >= H) continue;
          a.src[n] = src.data() + static_cast<std::size_t>(r) * W;
          a.valid[n] = valid + static_cast<std::size_t>(r) * W;
          ++n;
        }
        a.rows = n;
        a.width = W;
        a.valid_centre = valid + static_cast<std::size_t>(y) * W;
        a.out = disparity + static_cast<std::size_t>(y) * W;
        k.median_row(a);
      }
    }
  });
}

void FillInvalid(float* disparity, std::uint8_t* valid, int W, int H) {
  ParallelFor(0, H, [&](std::int64_t y0, std::int64_t y1) {
    std::vector<float> left(static_cast<std::size_t>(W));
    for (std::int64_t y = y0; y < y1; ++y) {
      float* d = disparity + static_cast<std::size_t>(y) * W;
      std::uint8_t* v = valid + static_cast<std::size_t>(y) * W;
      float last = -1;
      for (int x = 0; x < W; ++x) {
        if (v[x]) last = d[x];
        left[x] = last;
      }
      float next = -1;
      for (int x = W - 1; x >= 0; --x) {
        if (v[x]) {
          next = d[x];
          continue;
        }
        const float a = left[x], b = next;
        if (a < 0 && b < 0) continue;
        d[x] = a < 0 ? b : b < 0 ? a : std::min(a, b);
        v[x] = 2;
      }
    }
  }, kRowBand);
}

}  // namespace v2m::dense
