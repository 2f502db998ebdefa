// Binocular matching end to end on pairs with known disparity: the synthetic
// pair (synthetic_pair.h) and analytically shifted images; sub-pixel
// refinement on exact parabolas; left–right check; determinism.
#include "v2m/dense/stereo.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/dense/kernels.h"
#include "v2m/dense/simd.h"
#include "v2m/dense/synthetic_pair.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace v2m::dense {
namespace {

// Fraction of the mask's pixels whose disparity is missing or off by more than t.
double BadRate(const cv::Mat& disparity, const cv::Mat& truth, const cv::Mat& mask, double t) {
  long n = 0, bad = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      if (!mask.at<std::uint8_t>(y, x)) continue;
      ++n;
      const float d = disparity.at<float>(y, x);
      if (!(d > 0) || std::abs(d - truth.at<float>(y, x)) > t) ++bad;
    }
  return n ? static_cast<double>(bad) / n : 1.0;
}

bool SameBits(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

TEST(SyntheticPair, IntegerDisparityPixelsAppearUnchangedInTheRightImage) {
  SyntheticPairOptions o;
  const SyntheticPair p = MakeSyntheticPair(o);
  long checked = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      if (!p.integer_fronto.at<std::uint8_t>(y, x)) continue;
      const float d = p.disparity.at<float>(y, x);
      ASSERT_EQ(d, std::round(d));
      ASSERT_EQ(p.left.at<std::uint8_t>(y, x), p.right.at<std::uint8_t>(y, x - static_cast<int>(d))) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, o.width * o.height / 3);
  // The disparities of the three surfaces occur, and the strip the box hides is not visible.
  double lo, hi;
  cv::minMaxLoc(p.disparity, &lo, &hi);
  EXPECT_EQ(lo, o.background_disparity);
  EXPECT_EQ(hi, o.box_disparity);
  EXPECT_GT(cv::countNonZero(p.occluded_strip), 0);
  EXPECT_EQ(cv::countNonZero(p.occluded_strip & p.visible), 0);
  EXPECT_GE(p.max_disparity, o.box_disparity + 1);
}

struct MethodCase {
  StereoMethod method;
  CostType cost;
  int paths;
  double bound;  // bad > 1 px over the visible pixels, missing counted as bad
};

class SyntheticMatch : public ::testing::TestWithParam<MethodCase> {};

TEST_P(SyntheticMatch, BadPixelRateIsBounded) {
  const MethodCase& c = GetParam();
  SyntheticPairOptions po;
  po.noise_sigma = 1.5;
  const SyntheticPair p = MakeSyntheticPair(po);
  StereoOptions o;
  o.max_disparity = p.max_disparity;
  o.method = c.method, o.cost.type = c.cost, o.paths = c.paths;
  const StereoResult r = MatchRectified(p.left, p.right, o);
  ASSERT_EQ(r.disparity.type(), CV_32F);
  ASSERT_EQ(r.disparity.size(), p.left.size());
  const double bad = BadRate(r.disparity, p.disparity, p.visible, 1.0);
  EXPECT_LT(bad, c.bound) << StereoMethodName(c.method) << " " << CostTypeName(c.cost) << " " << c.paths;
  // Fronto-parallel integer surfaces away from edges: essentially exact.
  EXPECT_LT(BadRate(r.disparity, p.disparity, p.integer_fronto, 0.5), c.bound / 2);
  EXPECT_EQ(r.pixels, static_cast<long long>(p.left.total()));
  EXPECT_LE(r.valid, r.pixels);
}

INSTANTIATE_TEST_SUITE_P(
    Methods, SyntheticMatch,
    ::testing::Values(MethodCase{StereoMethod::kSgm, CostType::kCensus, 8, 0.05},
                      MethodCase{StereoMethod::kSgm, CostType::kCensus, 16, 0.05},
                      MethodCase{StereoMethod::kSgm, CostType::kSad, 8, 0.08},
                      MethodCase{StereoMethod::kSgm, CostType::kNcc, 8, 0.08},
                      MethodCase{StereoMethod::kDp, CostType::kCensus, 8, 0.12},
                      MethodCase{StereoMethod::kLocal, CostType::kCensus, 8, 0.20}),
    [](const auto& info) {
      return std::string(StereoMethodName(info.param.method)) + "_" + CostTypeName(info.param.cost) + "_" +
             std::to_string(info.param.paths);
    });

TEST(LeftRightCheck, RejectsTheOcclusionAndKeepsTheVisibleSurfaces) {
  const SyntheticPair p = MakeSyntheticPair();
  StereoOptions o;
  o.max_disparity = p.max_disparity;
  o.median = false;
  const StereoResult checked = MatchRectified(p.left, p.right, o);
  const cv::Mat strip_invalid = p.occluded_strip & (checked.disparity == 0);
  EXPECT_GT(cv::countNonZero(strip_invalid), 0.6 * cv::countNonZero(p.occluded_strip));
  const cv::Mat fronto_valid = p.integer_fronto & (checked.disparity > 0);
  EXPECT_GT(cv::countNonZero(fronto_valid), 0.98 * cv::countNonZero(p.integer_fronto));
  EXPECT_GT(checked.rejected_lr, 0);
  o.lr_check = false;
  const StereoResult unchecked = MatchRectified(p.left, p.right, o);
  EXPECT_EQ(unchecked.rejected_lr, 0);
  // Nothing is rejected but label 0, which the output cannot tell from "no value".
  EXPECT_EQ(unchecked.valid + cv::countNonZero(unchecked.disparity == 0), unchecked.pixels);
}

// I(x, y): a smooth analytic texture, sampled exactly at any x.
double Texture(double x, double y) {
  return 128 + 45 * std::sin(0.41 * x + 0.13 * y) + 35 * std::sin(0.173 * x - 0.31 * y + 1.0) +
         20 * std::sin(0.9 * x + 0.7 * y + 2.0);
}

TEST(SubPixel, RecoversFractionalShiftsOfAnAnalyticTexture) {
  const int W = 160, H = 60;
  for (double shift : {4.25, 4.5, 4.75, 9.3}) {
    cv::Mat left(H, W, CV_8U), right(H, W, CV_8U);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        left.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(Texture(x, y));
        right.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(Texture(x + shift, y));
      }
    for (CostType cost : {CostType::kSad, CostType::kNcc}) {
      StereoOptions o;
      o.max_disparity = 16, o.method = StereoMethod::kLocal, o.cost.type = cost, o.median = false;
      o.lr_check = false;
      const StereoResult sub = MatchRectified(left, right, o);
      o.subpixel = false;
      const StereoResult integer = MatchRectified(left, right, o);
      double err_sub = 0, err_int = 0;
      long n = 0;
      for (int y = 4; y < H - 4; ++y)
        for (int x = 20; x < W - 4; ++x) {
          err_sub += std::abs(sub.disparity.at<float>(y, x) - shift);
          err_int += std::abs(integer.disparity.at<float>(y, x) - shift);
          ++n;
        }
      err_sub /= n, err_int /= n;
      SCOPED_TRACE(::testing::Message() << "shift " << shift << " cost " << CostTypeName(cost));
      // Integer labels are off by the fraction (at best); the parabola removes most of it.
      EXPECT_GE(err_int, std::min(shift - std::floor(shift), std::ceil(shift) - shift) - 0.02);
      EXPECT_LT(err_sub, 0.15);
      EXPECT_LT(err_sub, 0.6 * err_int);
    }
  }
}

class WinnerKernel : public ::testing::TestWithParam<SimdLevel> {};

// c(j) = A·(j − j0 − f)² + B is an integer for A·f² and 2·A·f integers; the
// parabola through three such samples is the function itself, so the
// refined label is exactly j0 + f.
TEST_P(WinnerKernel, ParabolaIsExactOnQuadraticCosts) {
  if (GetParam() == SimdLevel::kAvx2 && DetectedSimdLevel() != SimdLevel::kAvx2) GTEST_SKIP() << "no AVX2";
  ScopedSimdLevel level(GetParam());
  const internal::Kernels& k = internal::ActiveKernels();
  struct Case {
    int j0, A, B;
    double f;  // A·f² and 2Af integers
  };
  const Case cases[] = {{7, 16, 3, 0.25}, {20, 16, 0, -0.25}, {3, 4, 10, 0.5}, {33, 100, 5, 0.1}, {12, 36, 0, -1.0 / 6}};
  const int W = 5, D = 40, S = PaddedLabels(D);
  for (const Case& c : cases) {
    std::vector<std::uint16_t> row(static_cast<std::size_t>(W) * S), scratch(2 * (W + S + 32));
    for (int x = 0; x < W; ++x)
      for (int j = 0; j < S; ++j) {
        const double t = j - c.j0 - c.f;
        row[x * S + j] = j < D ? static_cast<std::uint16_t>(std::lround(c.A * t * t + c.B)) : kMaxCost;
      }
    std::vector<std::int16_t> left(W);
    std::vector<float> sub(W), conf(W);
    std::vector<std::uint8_t> unique(W);
    internal::WinnerRowArgs a;
    a.row = row.data(), a.width = W, a.labels = D, a.stride = S, a.subpixel = true;
    a.left = left.data(), a.left_sub = sub.data(), a.confidence = conf.data(), a.unique = unique.data();
    a.scratch = scratch.data();
    k.winner_row(a);
    for (int x = 0; x < W; ++x) {
      EXPECT_EQ(left[x], c.j0 + (c.f > 0.5 ? 1 : c.f < -0.5 ? -1 : 0));
      EXPECT_NEAR(sub[x], c.j0 + c.f, 1e-5) << "j0 " << c.j0 << " f " << c.f;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Simd, WinnerKernel, ::testing::Values(SimdLevel::kScalar, SimdLevel::kAvx2),
                         [](const auto& info) { return std::string(SimdLevelName(info.param)); });

TEST(MatchRectified, SameResultForAnyThreadCountAndInstructionSet) {
  SyntheticPairOptions po;
  po.width = 200, po.height = 120, po.noise_sigma = 2;
  const SyntheticPair p = MakeSyntheticPair(po);
  for (StereoMethod method : {StereoMethod::kSgm, StereoMethod::kDp, StereoMethod::kLocal})
    for (int paths : {8, 16}) {
      if (method != StereoMethod::kSgm && paths == 16) continue;
      StereoOptions o;
      o.max_disparity = p.max_disparity, o.method = method, o.paths = paths, o.uniqueness = 5;
      o.p2_gradient = paths == 16 ? 24 : 0, o.fill = paths == 16;
      SetThreadCount(1);
      const StereoResult one = MatchRectified(p.left, p.right, o);
      SetThreadCount(2);
      const StereoResult two = MatchRectified(p.left, p.right, o);
      StereoResult scalar;
      {
        ScopedSimdLevel level(SimdLevel::kScalar);
        scalar = MatchRectified(p.left, p.right, o);
      }
      SetThreadCount(0);
      SCOPED_TRACE(::testing::Message() << StereoMethodName(method) << " " << paths);
      EXPECT_TRUE(SameBits(one.disparity, two.disparity));
      EXPECT_TRUE(SameBits(one.confidence, two.confidence));
      EXPECT_TRUE(SameBits(one.disparity, scalar.disparity));
      EXPECT_TRUE(SameBits(one.confidence, scalar.confidence));
      EXPECT_EQ(one.p1, two.p1);
      EXPECT_EQ(one.p2, scalar.p2);
    }
}

// The confidence map is optional; leaving it out changes nothing else.
TEST(MatchRectified, WithoutConfidenceTheDisparitiesAreTheSame) {
  SyntheticPairOptions po;
  po.width = 160, po.height = 90, po.noise_sigma = 2;
  const SyntheticPair p = MakeSyntheticPair(po);
  for (StereoMethod method : {StereoMethod::kSgm, StereoMethod::kDp, StereoMethod::kLocal})
    for (int uniqueness : {0, 10}) {
      StereoOptions o;
      o.max_disparity = p.max_disparity, o.method = method, o.uniqueness = uniqueness, o.fill = uniqueness > 0;
      const StereoResult with = MatchRectified(p.left, p.right, o);
      o.confidence = false;
      const StereoResult without = MatchRectified(p.left, p.right, o);
      SCOPED_TRACE(::testing::Message() << StereoMethodName(method) << " uniqueness " << uniqueness);
      EXPECT_TRUE(SameBits(with.disparity, without.disparity));
      EXPECT_TRUE(without.confidence.empty());
      EXPECT_FALSE(with.confidence.empty());
      EXPECT_EQ(with.rejected_lr, without.rejected_lr);
      EXPECT_EQ(with.rejected_uniqueness, without.rejected_uniqueness);
      EXPECT_EQ(with.valid, without.valid);
      if (method != StereoMethod::kDp && uniqueness > 0) {
        EXPECT_GT(with.rejected_uniqueness, 0);
      }
    }
}

TEST(MatchRectified, ColourInputEqualsItsGreyConversion) {
  const SyntheticPair p = MakeSyntheticPair();
  cv::Mat lc, rc;
  cv::merge(std::vector<cv::Mat>{p.left, p.left, p.left}, lc);
  cv::merge(std::vector<cv::Mat>{p.right, p.right, p.right}, rc);
  StereoOptions o;
  o.max_disparity = p.max_disparity;
  EXPECT_TRUE(SameBits(MatchRectified(lc, rc, o).disparity, MatchRectified(p.left, p.right, o).disparity));
}

TEST(MatchRectified, RejectsBadInput) {
  const SyntheticPair p = MakeSyntheticPair();
  StereoOptions o;
  o.max_disparity = 32;
  EXPECT_THROW(MatchRectified(p.left, p.right.colRange(0, 300), o), InvalidArgument);
  EXPECT_THROW(MatchRectified(cv::Mat(), p.right, o), InvalidArgument);
  cv::Mat f;
  p.left.convertTo(f, CV_32F);
  EXPECT_THROW(MatchRectified(f, f, o), InvalidArgument);
  o.max_disparity = p.left.cols;
  EXPECT_THROW(MatchRectified(p.left, p.right, o), InvalidArgument);
  o.max_disparity = 0;
  EXPECT_THROW(MatchRectified(p.left, p.right, o), InvalidArgument);
  o.max_disparity = 32, o.paths = 4;
  EXPECT_THROW(MatchRectified(p.left, p.right, o), InvalidArgument);
  o.paths = 8, o.p1 = 50, o.p2 = 10;
  EXPECT_THROW(MatchRectified(p.left, p.right, o), InvalidArgument);
  o.p2 = 3000;
  EXPECT_THROW(MatchRectified(p.left, p.right, o), InvalidArgument);
  EXPECT_THROW(ParseStereoMethod("bp"), InvalidArgument);
}

TEST(Stereo, CensusWindowFollowsTheMethodUnlessGiven) {
  StereoOptions o;
  const auto window = [](const StereoCostOptions& c) { return std::pair(c.census_width, c.census_height); };
  EXPECT_EQ(window(StereoCensusWindow(o)), std::pair(7, 5));  // SGM by default
  o.method = StereoMethod::kDp;
  EXPECT_EQ(window(StereoCensusWindow(o)), std::pair(9, 7));
  o.method = StereoMethod::kLocal;
  EXPECT_EQ(window(StereoCensusWindow(o)), std::pair(9, 7));
  o.method = StereoMethod::kSgm;
  o.cost.census_width = 5, o.cost.census_height = 5;
  EXPECT_EQ(window(StereoCensusWindow(o)), std::pair(5, 5));
  // A cost source made directly (no method) takes 9×7.
  EXPECT_EQ(window(StereoCostOptions().Resolved()), std::pair(9, 7));
}

}  // namespace
}  // namespace v2m::dense
