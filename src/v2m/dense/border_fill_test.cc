#include "v2m/dense/border_fill.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace v2m::dense {
namespace {

TEST(BorderFill, CopiesTheNearestInteriorPixel) {
  const int W = 7, H = 6, r = 2;
  std::vector<float> depth(W * H, 0.f), conf(W * H, 0.f);
  for (int y = r; y < H - r; ++y)
    for (int x = r; x < W - r; ++x) depth[y * W + x] = 10.f + x + 100.f * y, conf[y * W + x] = 0.5f;
  depth[r * W + r] = 0;  // an interior hole: the corner block stays empty
  depth[(H - 1) * W + 3] = 7.f;  // an existing border depth is kept
  FillWindowBorder(depth, conf, W, H, r);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int sx = std::clamp(x, r, W - 1 - r), sy = std::clamp(y, r, H - 1 - r);
      const float d = depth[y * W + x];
      if (x == 3 && y == H - 1) {
        EXPECT_EQ(d, 7.f);
      } else if (sx == r && sy == r) {
        EXPECT_EQ(d, 0.f) << x << "," << y;
      } else {
        EXPECT_EQ(d, 10.f + sx + 100.f * sy) << x << "," << y;
      }
      if (d > 0 && !(x == 3 && y == H - 1)) {
        EXPECT_EQ(conf[y * W + x], 0.5f);
      }
    }
}

TEST(BorderFill, RadiusZeroAndBadInput) {
  std::vector<float> depth(12, 0.f), conf(12, 0.f);
  depth[5] = 3;
  FillWindowBorder(depth, conf, 4, 3, 0);
  EXPECT_EQ(std::count(depth.begin(), depth.end(), 0.f), 11);
  EXPECT_THROW(FillWindowBorder(depth, conf, 5, 3, 1), InvalidArgument);
  EXPECT_THROW(FillWindowBorder(depth, conf, 4, 3, -1), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
