#include "v2m/dense/sgm.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/dense/simd.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <vector>

namespace v2m::dense {
namespace {

CostVolume RandomVolume(int W, int H, int D, std::uint32_t seed, int max_cost = kMaxCost) {
  CostVolume v(W, H, D);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, max_cost);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      std::uint16_t* c = v.pixel(x, y);
      for (int j = 0; j < v.stride(); ++j) c[j] = j < D ? static_cast<std::uint16_t>(u(rng)) : kMaxCost;
    }
  return v;
}

// Textbook SGM: one full L volume per direction, visited in an order in which
// every predecessor comes first.
std::vector<std::uint32_t> ReferenceSgm(const CostVolume& c, int paths, int p1, int p2, const cv::Mat& guide = {},
                                        int gradient = 0) {
  const int W = c.width(), H = c.height(), D = c.labels();
  std::vector<std::pair<int, int>> dirs = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}};
  if (paths == 16) dirs.insert(dirs.end(), {{2, 1}, {-2, 1}, {1, 2}, {-1, 2}});
  const std::size_t n = dirs.size();
  for (std::size_t i = 0; i < n; ++i) dirs.push_back({-dirs[i].first, -dirs[i].second});
  std::vector<std::uint32_t> sum(static_cast<std::size_t>(W) * H * D, 0);
  std::vector<int> L(static_cast<std::size_t>(W) * H * D);
  auto at = [&](int x, int y) { return L.data() + (static_cast<std::size_t>(y) * W + x) * D; };
  for (auto [dx, dy] : dirs) {
    for (int yi = 0; yi < H; ++yi) {
      const int y = dy > 0 || (dy == 0 && true) ? (dy >= 0 ? yi : H - 1 - yi) : H - 1 - yi;
      for (int xi = 0; xi < W; ++xi) {
        const int x = dx >= 0 ? xi : W - 1 - xi;
        const int px = x - dx, py = y - dy;
        int* l = at(x, y);
        const std::uint16_t* cc = c.pixel(x, y);
        if (px < 0 || py < 0 || px >= W || py >= H) {
          for (int j = 0; j < D; ++j) l[j] = cc[j];
        } else {
          const int* q = at(px, py);
          const int m = *std::min_element(q, q + D);
          int pen2 = p2;
          if (gradient > 0) {
            const int step = std::abs(guide.at<std::uint8_t>(y, x) - guide.at<std::uint8_t>(py, px));
            pen2 = std::max(p1, p2 * gradient / std::max(gradient, step));
          }
          for (int j = 0; j < D; ++j) {
            int best = q[j];
            if (j > 0) best = std::min(best, q[j - 1] + p1);
            if (j + 1 < D) best = std::min(best, q[j + 1] + p1);
            best = std::min(best, m + pen2);
            l[j] = cc[j] + best - m;
          }
        }
        std::uint32_t* s = sum.data() + (static_cast<std::size_t>(y) * W + x) * D;
        for (int j = 0; j < D; ++j) s[j] += static_cast<std::uint32_t>(l[j]);
      }
    }
  }
  return sum;
}

void ExpectSame(const CostVolume& got, const std::vector<std::uint32_t>& want) {
  const int W = got.width(), H = got.height(), D = got.labels();
  int mismatches = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int j = 0; j < D; ++j) {
        const std::uint32_t w = want[(static_cast<std::size_t>(y) * W + x) * D + j];
        if (got.at(x, y, j) != w && ++mismatches < 5)
          ADD_FAILURE() << "x " << x << " y " << y << " j " << j << ": " << got.at(x, y, j) << " != " << w;
      }
  EXPECT_EQ(mismatches, 0);
}

struct Case {
  int W, H, D, paths, p1, p2;
};

class SgmReference : public ::testing::TestWithParam<SimdLevel> {};

TEST_P(SgmReference, MatchesTextbookSgm) {
  if (GetParam() == SimdLevel::kAvx2 && DetectedSimdLevel() != SimdLevel::kAvx2) GTEST_SKIP() << "no AVX2";
  ScopedSimdLevel level(GetParam());
  const Case cases[] = {{23, 17, 13, 8, 30, 200}, {23, 17, 16, 8, 5, 2047}, {9, 31, 40, 16, 100, 300},
                        {31, 9, 3, 16, 1, 1},     {1, 5, 1, 8, 2, 2},       {40, 20, 33, 16, 2047, 2047},
                        // label counts without padding lanes (the AVX2 kernel's unpadded loop), several blocks
                        {26, 14, 48, 8, 20, 300}, {19, 12, 32, 16, 60, 500}};
  std::uint32_t seed = 1;
  for (const Case& k : cases) {
    SCOPED_TRACE(::testing::Message() << k.W << "x" << k.H << "x" << k.D << " paths " << k.paths);
    const CostVolume c = RandomVolume(k.W, k.H, k.D, seed++);
    SgmOptions o;
    o.paths = k.paths, o.p1 = k.p1, o.p2 = k.p2;
    ExpectSame(AggregateSgm(VolumeCostSource(c), o), ReferenceSgm(c, k.paths, k.p1, k.p2));
  }
}

TEST_P(SgmReference, AdaptivePenaltyMatchesTextbookSgm) {
  if (GetParam() == SimdLevel::kAvx2 && DetectedSimdLevel() != SimdLevel::kAvx2) GTEST_SKIP() << "no AVX2";
  ScopedSimdLevel level(GetParam());
  const int W = 27, H = 19;
  for (int D : {21, 32}) {  // with and without padding lanes
    const CostVolume c = RandomVolume(W, H, D, 7);
    cv::Mat guide(H, W, CV_8U);
    cv::randu(guide, 0, 256);
    for (int paths : {8, 16}) {
      SgmOptions o;
      o.paths = paths, o.p1 = 40, o.p2 = 900, o.p2_gradient = 12;
      ExpectSame(AggregateSgm(VolumeCostSource(c), o, guide), ReferenceSgm(c, paths, 40, 900, guide, 12));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Simd, SgmReference, ::testing::Values(SimdLevel::kScalar, SimdLevel::kAvx2),
                         [](const auto& info) { return std::string(SimdLevelName(info.param)); });

TEST(Sgm, SinkSeesEveryRowOnceWithTheFinalSums) {
  const CostVolume c = RandomVolume(30, 25, 20, 3);
  SgmOptions o;
  o.p1 = 20, o.p2 = 100;
  CostVolume full;
  std::vector<int> seen(25, 0);
  std::vector<std::uint16_t> rows(static_cast<std::size_t>(30) * 25 * c.stride());
  AggregateSgm(
      VolumeCostSource(c), o, {},
      [&](int y, const std::uint16_t* s, const std::uint16_t*) {
        ++seen[y];
        std::copy(s, s + 30 * c.stride(), rows.begin() + static_cast<std::ptrdiff_t>(y) * 30 * c.stride());
      },
      &full);
  for (int y = 0; y < 25; ++y) EXPECT_EQ(seen[y], 1) << y;
  for (int y = 0; y < 25; ++y)
    for (int x = 0; x < 30; ++x)
      for (int j = 0; j < c.stride(); ++j) {
        const std::uint16_t v = rows[(static_cast<std::size_t>(y) * 30 + x) * c.stride() + j];
        if (j < 20) ASSERT_EQ(v, full.at(x, y, j));
        else ASSERT_EQ(v, 0xFFFF);  // padding lanes
      }
}

TEST(Sgm, ResultDoesNotDependOnTheThreadCount) {
  const CostVolume c = RandomVolume(64, 48, 37, 11);
  SgmOptions o;
  o.paths = 16, o.p1 = 50, o.p2 = 400;
  SetThreadCount(1);
  const CostVolume one = AggregateSgm(VolumeCostSource(c), o);
  SetThreadCount(2);
  const CostVolume two = AggregateSgm(VolumeCostSource(c), o);
  SetThreadCount(0);
  for (int y = 0; y < 48; ++y)
    ASSERT_EQ(0, std::memcmp(one.row(y), two.row(y), 64 * c.stride() * sizeof(std::uint16_t))) << y;
}

TEST(Sgm, RejectsBadOptions) {
  const CostVolume c = RandomVolume(8, 8, 4, 1);
  SgmOptions o;
  o.p1 = 10, o.p2 = 5;
  EXPECT_THROW(AggregateSgm(VolumeCostSource(c), o), InvalidArgument);
  o.p2 = 3000;
  EXPECT_THROW(AggregateSgm(VolumeCostSource(c), o), InvalidArgument);
  o.p2 = 20, o.paths = 4;
  EXPECT_THROW(AggregateSgm(VolumeCostSource(c), o), InvalidArgument);
  o.paths = 8, o.p2_gradient = 10;  // no guide
  EXPECT_THROW(AggregateSgm(VolumeCostSource(c), o), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
