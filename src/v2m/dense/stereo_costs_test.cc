// The binocular costs against brute-force implementations of their
// definitions (stereo_costs.h), on random images, for every reader direction
// and row range, with the portable and the AVX2 kernels.
#include "v2m/dense/stereo_costs.h"

#include "v2m/core/error.h"
#include "v2m/dense/simd.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace v2m::dense {
namespace {

cv::Mat RandomImage(int W, int H, std::uint32_t seed, bool smooth = true) {
  cv::Mat img(H, W, CV_8U);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(u(rng));
  if (smooth)  // some flat areas, so that equal intensities and zero variance occur
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W / 4; ++x) img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(100 + (y / 4) % 2);
  return img;
}

int Px(const cv::Mat& img, int x, int y) {
  return img.at<std::uint8_t>(std::clamp(y, 0, img.rows - 1), std::clamp(x, 0, img.cols - 1));
}

std::uint64_t Census(const cv::Mat& img, int x, int y, int cw, int ch) {
  std::uint64_t d = 0;
  int bit = 0;
  const int c = Px(img, x, y);
  for (int v = -ch / 2; v <= ch / 2; ++v)
    for (int u = -cw / 2; u <= cw / 2; ++u) {
      if (u == 0 && v == 0) continue;
      if (Px(img, x + u, y + v) < c) d |= std::uint64_t{1} << bit;
      ++bit;
    }
  return d;
}

// The scaled cost before the out-of-frame rule.
int RawScaled(long raw, long raw_max) {
  const std::uint64_t mul = (static_cast<std::uint64_t>(kMaxCost) << 16) / static_cast<std::uint64_t>(raw_max);
  return static_cast<int>((static_cast<std::uint64_t>(raw) * mul) >> 16);
}

CostVolume Reference(const cv::Mat& L, const cv::Mat& R, int D, const StereoCostOptions& unresolved) {
  const StereoCostOptions o = unresolved.Resolved();
  const int W = L.cols, H = L.rows, w = o.EffectiveWindow(), r = w / 2;
  CostVolume v(W, H, D);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      std::uint16_t* c = v.pixel(x, y);
      for (int j = 0; j < D; ++j) {
        int cost = 0;
        if (o.type == CostType::kNcc) {
          // products of the pairs (x', clamp(x' − j)); sums of the right window around clamp(x − j)
          const long n = static_cast<long>(w) * w;
          long sl = 0, sll = 0, sr = 0, srr = 0, slr = 0;
          const int xr = std::max(x - j, 0);
          for (int dv = -r; dv <= r; ++dv)
            for (int du = -r; du <= r; ++du) {
              const int xl = std::clamp(x + du, 0, W - 1);
              const long a = Px(L, xl, y + dv), b = Px(R, xr + du, y + dv);
              sl += a, sll += a * a, sr += b, srr += b * b;
              slr += a * Px(R, std::max(xl - j, 0), y + dv);
            }
          const long vl = n * sll - sl * sl, vr = n * srr - sr * sr;
          cost = kMaxCost;
          if (vl > 0 && vr > 0) {
            float ncc = static_cast<float>(n * slr - sl * sr) /
                        std::sqrt(static_cast<float>(vl) * static_cast<float>(vr));
            ncc = std::clamp(ncc, -1.f, 1.f);
            cost = std::clamp(static_cast<int>((1.f - ncc) * (0.5f * kMaxCost) + 0.5f), 0, kMaxCost);
          }
        } else {
          long raw = 0;
          for (int dv = -r; dv <= r; ++dv)
            for (int du = -r; du <= r; ++du) {
              const int xl = std::clamp(x + du, 0, W - 1), yy = std::clamp(y + dv, 0, H - 1);
              const int xr = std::max(xl - j, 0);
              if (o.type == CostType::kSad)
                raw += std::min(std::abs(Px(L, xl, yy) - Px(R, xr, yy)), o.truncation);
              else
                raw += __builtin_popcountll(Census(L, xl, yy, o.census_width, o.census_height) ^
                                            Census(R, xr, yy, o.census_width, o.census_height));
            }
          cost = RawScaled(raw, o.RawMax());
        }
        c[j] = static_cast<std::uint16_t>(cost);
      }
      // out of frame: labels j > x take the midpoint of the best and the mean in-frame cost
      if (x < D - 1) {
        const int best = *std::min_element(c, c + x + 1);
        int total = 0;
        for (int j = 0; j <= x; ++j) total += c[j];
        for (int j = x + 1; j < D; ++j) c[j] = static_cast<std::uint16_t>((best + total / (x + 1)) / 2);
      }
      for (int j = D; j < v.stride(); ++j) c[j] = kMaxCost;
    }
  return v;
}

void ExpectRowsEqual(const CostVolume& want, const CostSource& s, int y0, int y1, bool top_down) {
  auto reader = s.Rows(y0, y1, top_down);
  const std::size_t n = static_cast<std::size_t>(want.width()) * want.stride();
  for (int i = 0; i < y1 - y0; ++i) {
    const int y = top_down ? y0 + i : y1 - 1 - i;
    const std::uint16_t* got = reader->Next();
    if (std::memcmp(got, want.row(y), n * sizeof(std::uint16_t)) != 0) {
      for (int x = 0; x < want.width(); ++x)
        for (int j = 0; j < want.stride(); ++j)
          if (got[x * want.stride() + j] != want.at(x, y, j)) {
            FAIL() << "row " << y << " (rows " << y0 << "…" << y1 << (top_down ? " down" : " up") << ") x " << x
                   << " j " << j << ": " << got[x * want.stride() + j] << " != " << want.at(x, y, j);
          }
    }
  }
}

struct CostCase {
  CostType type;
  int window, cw, ch, trunc;
};

class RectifiedCosts : public ::testing::TestWithParam<SimdLevel> {};

TEST_P(RectifiedCosts, EqualBruteForceDefinitions) {
  if (GetParam() == SimdLevel::kAvx2 && DetectedSimdLevel() != SimdLevel::kAvx2) GTEST_SKIP() << "no AVX2";
  ScopedSimdLevel level(GetParam());
  const CostCase cases[] = {
      {CostType::kCensus, 1, 9, 7, 0}, {CostType::kCensus, 3, 9, 7, 0}, {CostType::kCensus, 5, 5, 5, 0},
      {CostType::kCensus, 1, 7, 7, 0}, {CostType::kCensus, 3, 3, 3, 0}, {CostType::kSad, 1, 0, 0, 40},
      {CostType::kSad, 5, 0, 0, 15},   {CostType::kSad, 3, 0, 0, 255},  {CostType::kNcc, 3, 0, 0, 0},
      {CostType::kNcc, 5, 0, 0, 0},
  };
  std::uint32_t seed = 10;
  for (const CostCase& k : cases)
    for (const auto& [W, H, D] : {std::tuple{37, 23, 13}, std::tuple{41, 12, 32}, std::tuple{20, 9, 19},
                                  // label strides of 2½ vectors and of more than one 256-label chunk
                                  std::tuple{90, 9, 70}, std::tuple{301, 9, 300}}) {
      // The wide strides test the Hamming kernel: census without box sums.
      if (D > 32 && (k.type != CostType::kCensus || k.window != 1)) continue;
      StereoCostOptions o;
      o.type = k.type, o.window = k.window, o.truncation = k.trunc > 0 ? k.trunc : 40;
      if (k.cw > 0) o.census_width = k.cw, o.census_height = k.ch;
      SCOPED_TRACE(::testing::Message() << CostTypeName(k.type) << " window " << k.window << " census " << k.cw << "x"
                                        << k.ch << " image " << W << "x" << H << " D " << D);
      const cv::Mat L = RandomImage(W, H, seed++), R = RandomImage(W, H, seed++);
      const CostVolume want = Reference(L, R, D, o);
      const auto source = MakeRectifiedCostSource(L, R, D, o);
      ExpectRowsEqual(want, *source, 0, H, true);
      ExpectRowsEqual(want, *source, 0, H, false);
      ExpectRowsEqual(want, *source, 3, H - 2, true);
      ExpectRowsEqual(want, *source, 2, 7, false);
      const CostVolume m = Materialize(*source);
      for (int y = 0; y < H; ++y)
        ASSERT_EQ(0, std::memcmp(m.row(y), want.row(y), static_cast<std::size_t>(W) * want.stride() * 2)) << y;
    }
}

INSTANTIATE_TEST_SUITE_P(Simd, RectifiedCosts, ::testing::Values(SimdLevel::kScalar, SimdLevel::kAvx2),
                         [](const auto& info) { return std::string(SimdLevelName(info.param)); });

TEST(RectifiedCosts, IdenticalImagesCostZeroAtDisparityZero) {
  const cv::Mat L = RandomImage(40, 20, 3);
  for (CostType t : {CostType::kCensus, CostType::kSad}) {
    StereoCostOptions o;
    o.type = t;
    const CostVolume v = Materialize(*MakeRectifiedCostSource(L, L, 8, o));
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 40; ++x) ASSERT_EQ(v.at(x, y, 0), 0) << CostTypeName(t);
  }
}

TEST(RectifiedCosts, CensusPlanesHoldTheDescriptorNibbles) {
  const cv::Mat img = RandomImage(30, 11, 5);
  std::vector<std::uint8_t> planes(16 * 30);
  for (int y = 0; y < 11; ++y) {
    CensusRowPlanes(img, y, 9, 7, planes.data());
    for (int x = 0; x < 30; ++x) {
      std::uint64_t d = 0;
      for (int p = 0; p < 16; ++p) d |= static_cast<std::uint64_t>(planes[p * 30 + x]) << (4 * p);
      ASSERT_EQ(d, Census(img, x, y, 9, 7)) << x << "," << y;
    }
  }
}

TEST(RectifiedCosts, RejectsBadInput) {
  const cv::Mat a = RandomImage(30, 20, 1), b = RandomImage(31, 20, 2);
  StereoCostOptions o;
  EXPECT_THROW(MakeRectifiedCostSource(a, b, 8, o), InvalidArgument);
  EXPECT_THROW(MakeRectifiedCostSource(a, a, 0, o), InvalidArgument);
  EXPECT_THROW(MakeRectifiedCostSource(a, a, 31, o), InvalidArgument);
  cv::Mat colour;
  cv::merge(std::vector<cv::Mat>{a, a, a}, colour);
  EXPECT_THROW(MakeRectifiedCostSource(colour, colour, 8, o), InvalidArgument);
  o.window = 4;
  EXPECT_THROW(MakeRectifiedCostSource(a, a, 8, o), InvalidArgument);
  o.window = 3, o.census_width = 11, o.census_height = 7;  // 76 bits
  EXPECT_THROW(MakeRectifiedCostSource(a, a, 8, o), InvalidArgument);
  o = {};
  o.type = CostType::kSad, o.truncation = 0;
  EXPECT_THROW(MakeRectifiedCostSource(a, a, 8, o), InvalidArgument);
  o.truncation = 255, o.window = 17;  // window sums would overflow 16 bits
  EXPECT_THROW(MakeRectifiedCostSource(a, a, 8, o), InvalidArgument);
  EXPECT_THROW(ParseCostType("ssd"), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
