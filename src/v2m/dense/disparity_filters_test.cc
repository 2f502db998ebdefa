#include "v2m/dense/disparity_filters.h"

#include "v2m/dense/simd.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace v2m::dense {
namespace {

TEST(LeftRightCheck, KeepsConsistentPixelsAndRejectsTheOthers) {
  // One row, W = 8. Left disparities and the right image's own disparities.
  const int W = 8;
  //                              x: 0  1  2  3  4  5  6  7
  const std::vector<std::int16_t> left = {0, 3, 1, 2, 2, 4, 2, 5};
  //                             xr: 0  1  2  3  4  5  6  7
  const std::vector<std::int16_t> right = {0, 1, 2, 9, 2, 0, 0, 0};
  // x=0: xr 0, right 0 → ok. x=1: xr −2 → out of frame. x=2: xr 1, right 1 → ok.
  // x=3: xr 1, right 1, |2−1| = 1 → ok at max_diff 1, rejected at 0.
  // x=4: xr 2, right 2 → ok. x=5: xr 1, |4−1| = 3 → rejected.
  // x=6: xr 4, right 2 → ok. x=7: xr 2, |5−2| → rejected.
  std::vector<std::uint8_t> valid(W, 1);
  EXPECT_EQ(LeftRightCheck(left.data(), right.data(), W, 1, 1, true, valid.data()), 2);
  EXPECT_EQ(valid, (std::vector<std::uint8_t>{1, 1, 1, 1, 1, 0, 1, 0}));
  valid.assign(W, 1);
  EXPECT_EQ(LeftRightCheck(left.data(), right.data(), W, 1, 0, false, valid.data()), 4);
  EXPECT_EQ(valid, (std::vector<std::uint8_t>{1, 0, 1, 0, 1, 0, 1, 0}));
  // Pixels already invalid are neither checked nor counted.
  valid.assign(W, 0);
  EXPECT_EQ(LeftRightCheck(left.data(), right.data(), W, 1, 0, false, valid.data()), 0);
}

TEST(LeftRightCheck, RowsAreIndependent) {
  const int W = 4, H = 3;
  std::vector<std::int16_t> left(W * H, 1), right(W * H, 1);
  right[1 * W + 1] = 3;  // breaks the pixel (2, 1) only
  std::vector<std::uint8_t> valid(W * H, 1);
  EXPECT_EQ(LeftRightCheck(left.data(), right.data(), W, H, 0, true, valid.data()), 1);
  for (int i = 0; i < W * H; ++i) EXPECT_EQ(valid[i], i == 1 * W + 2 ? 0 : 1) << i;
}

TEST(MedianFilter3x3, RemovesAnOutlierAndIgnoresInvalidPixels) {
  const int W = 5, H = 5;
  std::vector<float> d(W * H, 7.f);
  std::vector<std::uint8_t> valid(W * H, 1);
  d[2 * W + 2] = 40.f;
  d[0] = 100.f, valid[0] = 0;  // invalid: stays as it is, never read
  MedianFilter3x3(d.data(), valid.data(), W, H);
  EXPECT_EQ(d[2 * W + 2], 7.f);
  EXPECT_EQ(d[0], 100.f);
  for (int i = 1; i < W * H; ++i) EXPECT_EQ(d[i], 7.f) << i;
}

TEST(MedianFilter3x3, LowerMedianOfTheValidNeighbours) {
  // 3×1 image: the centre sees {1, 2, 9} → 2; the left border pixel sees
  // {1, 2} → lower median 1; the right one {2, 9} → 2.
  std::vector<float> d = {1.f, 2.f, 9.f};
  std::vector<std::uint8_t> valid = {1, 1, 1};
  MedianFilter3x3(d.data(), valid.data(), 3, 1);
  EXPECT_EQ(d, (std::vector<float>{1.f, 2.f, 2.f}));
}

TEST(FillInvalid, TakesTheFartherNeighbourAlongTheRow) {
  const int W = 7;
  std::vector<float> d = {0, 5, 0, 0, 9, 0, 0};
  std::vector<std::uint8_t> valid = {0, 1, 0, 0, 1, 0, 0};
  FillInvalid(d.data(), valid.data(), W, 1);
  EXPECT_EQ(d, (std::vector<float>{5, 5, 5, 5, 9, 9, 9}));
  EXPECT_EQ(valid, (std::vector<std::uint8_t>{2, 1, 2, 2, 1, 2, 2}));
  std::vector<float> empty(W, 0);
  std::vector<std::uint8_t> none(W, 0);
  FillInvalid(empty.data(), none.data(), W, 1);
  EXPECT_EQ(none, std::vector<std::uint8_t>(W, 0));
}

// A random disparity map where most pixels are valid (so that the AVX2
// kernel's full 8-pixel blocks occur) and some runs are not.
void RandomMap(int W, int H, std::uint32_t seed, std::vector<float>* d, std::vector<std::uint8_t>* valid) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(0.f, 60.f);
  d->resize(static_cast<std::size_t>(W) * H);
  valid->resize(d->size());
  for (std::size_t i = 0; i < d->size(); ++i) {
    (*d)[i] = std::round(value(rng) * 4) / 4;  // quarter steps: ties occur
    (*valid)[i] = rng() % 10 != 0;
  }
  for (int k = 0; k < 3; ++k) {  // a few invalid runs
    const int y = static_cast<int>(rng() % H), x0 = static_cast<int>(rng() % W);
    for (int x = x0; x < std::min(W, x0 + 7); ++x) (*valid)[static_cast<std::size_t>(y) * W + x] = 0;
  }
}

class MedianKernel : public ::testing::TestWithParam<SimdLevel> {};

// Against the definition: the (lower) median of the valid values of the 3×3
// neighbourhood inside the image, for every valid pixel.
TEST_P(MedianKernel, EqualsTheSortedNeighbourhood) {
  if (GetParam() == SimdLevel::kAvx2 && DetectedSimdLevel() != SimdLevel::kAvx2) GTEST_SKIP() << "no AVX2";
  ScopedSimdLevel level(GetParam());
  for (const auto& [W, H] : {std::pair{37, 23}, std::pair{10, 3}, std::pair{9, 1}, std::pair{64, 2}}) {
    std::vector<float> d;
    std::vector<std::uint8_t> valid;
    RandomMap(W, H, static_cast<std::uint32_t>(W * 100 + H), &d, &valid);
    std::vector<float> want = d;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        if (!valid[y * W + x]) continue;
        std::vector<float> v;
        for (int yy = std::max(0, y - 1); yy <= std::min(H - 1, y + 1); ++yy)
          for (int xx = std::max(0, x - 1); xx <= std::min(W - 1, x + 1); ++xx)
            if (valid[yy * W + xx]) v.push_back(d[yy * W + xx]);
        std::sort(v.begin(), v.end());
        want[y * W + x] = v[(v.size() - 1) / 2];
      }
    MedianFilter3x3(d.data(), valid.data(), W, H);
    EXPECT_EQ(d, want) << W << "x" << H;
  }
}

INSTANTIATE_TEST_SUITE_P(Simd, MedianKernel, ::testing::Values(SimdLevel::kScalar, SimdLevel::kAvx2),
                         [](const auto& info) { return std::string(SimdLevelName(info.param)); });

TEST(FillInvalid, FillsOnlyInvalidPixelsWithTheFartherRowNeighbour) {
  const int W = 31, H = 9;
  std::vector<float> d;
  std::vector<std::uint8_t> valid;
  RandomMap(W, H, 5, &d, &valid);
  for (int x = 0; x < W; ++x) valid[4 * W + x] = 0;  // a row without any valid pixel
  const std::vector<float> before = d;
  const std::vector<std::uint8_t> was = valid;
  FillInvalid(d.data(), valid.data(), W, H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int i = y * W + x;
      if (was[i]) {  // valid pixels are untouched
        EXPECT_EQ(valid[i], 1);
        EXPECT_EQ(d[i], before[i]);
        continue;
      }
      float left = -1, right = -1;
      for (int u = x - 1; u >= 0 && left < 0; --u)
        if (was[y * W + u]) left = before[y * W + u];
      for (int u = x + 1; u < W && right < 0; ++u)
        if (was[y * W + u]) right = before[y * W + u];
      if (left < 0 && right < 0) {
        EXPECT_EQ(valid[i], 0) << x << "," << y;
        continue;
      }
      EXPECT_EQ(valid[i], 2);
      EXPECT_EQ(d[i], left < 0 ? right : right < 0 ? left : std::min(left, right)) << x << "," << y;
    }
}

TEST(LeftRightCheck, RowByRowEqualsTheWholeImage) {
  const int W = 40, H = 6;
  std::mt19937 rng(3);
  std::vector<std::int16_t> left(W * H), right(W * H);
  for (auto& v : left) v = static_cast<std::int16_t>(rng() % 8);
  for (auto& v : right) v = static_cast<std::int16_t>(rng() % 8);
  std::vector<std::uint8_t> whole(W * H, 1), rows(W * H, 1);
  const long long n = LeftRightCheck(left.data(), right.data(), W, H, 1, false, whole.data());
  long long m = 0;
  for (int y = 0; y < H; ++y)
    m += LeftRightCheckRow(left.data() + y * W, right.data() + y * W, W, 1, false, rows.data() + y * W);
  EXPECT_EQ(n, m);
  EXPECT_EQ(whole, rows);
  EXPECT_GT(n, 0);
}

}  // namespace
}  // namespace v2m::dense
