#include "v2m/dense/border_fill.h"

#include "v2m/core/error.h"

#include <algorithm>

namespace v2m::dense {

void FillWindowBorder(std::vector<float>& depth, std::vector<float>& confidence, int W, int H, int r) {
  const std::size_t n = static_cast<std::size_t>(W) * H;
  if (W <= 0 || H <= 0 || depth.size() != n || confidence.size() != n)
    throw InvalidArgument("border fill: depth and confidence must both have W × H values");
  if (r < 0) throw InvalidArgument("border fill: radius must be ≥ 0");
  if (r == 0 || 2 * r >= W || 2 * r >= H) return;  // no interior to copy from
  auto fill = [&](int x, int y) {
    const std::size_t i = static_cast<std::size_t>(y) * W + x;
    if (depth[i] > 0) return;
    const std::size_t s = static_cast<std::size_t>(std::clamp(y, r, H - 1 - r)) * W + std::clamp(x, r, W - 1 - r);
    if (depth[s] > 0) depth[i] = depth[s], confidence[i] = confidence[s];
  };
  for (int y = 0; y < H; ++y) {
    const bool edge_row = y < r || y >= H - r;
    for (int x = 0; x < W; ++x) {
      if (!edge_row && x == r) x = W - r;  // skip the interior of the row
      if (x < W) fill(x, y);
    }
  }
}

}  // namespace v2m::dense
