#include "v2m/dense/median_fusion.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

namespace v2m::dense {
namespace {

// One pixel's observations as K pairwise maps of one pixel each.
FusedDepth FuseOne(const std::vector<float>& obs, float prior = 0, MedianFusionOptions o = {}) {
  std::vector<std::vector<float>> d, c;
  for (float v : obs) d.push_back({v}), c.push_back({v > 0 ? 1.f : 0.f});
  return FuseMedian(d, c, prior > 0 ? std::vector<float>{prior} : std::vector<float>{}, o);
}

TEST(MedianFusion, ClusterMedianIgnoresOutliers) {
  // Four observations near 10 and two gross outliers: the weighted mean of
  // all six (≈ 13.4) is far off, the clustered median is the median of the
  // four inliers, (10.0 + 10.1) / 2.
  const FusedDepth f = FuseOne({9.9f, 10.0f, 10.1f, 10.2f, 20.0f, 3.0f});
  EXPECT_NEAR(f.depth[0], 10.05f, 1e-5);
  EXPECT_EQ(f.inliers[0], 4);
  EXPECT_NEAR(f.confidence[0], 4.0 / 6.0, 1e-6);  // mean inlier confidence 1 × 4 of 6 pairs
}

TEST(MedianFusion, OddInlierCountTakesTheMiddleValue) {
  const FusedDepth f = FuseOne({5.0f, 5.1f, 4.95f, 0.f, 9.f});
  EXPECT_FLOAT_EQ(f.depth[0], 5.0f);
  EXPECT_EQ(f.inliers[0], 3);
}

TEST(MedianFusion, TooFewAgreeingPairsLeaveThePixelUndefined) {
  // K = 6 → at least max(2, ⌈6/3⌉) = 2 agreeing pairs.
  EXPECT_EQ(MedianFusionOptions{}.MinInliers(6), 2);
  EXPECT_EQ(MedianFusionOptions{}.MinInliers(9), 3);
  EXPECT_EQ(MedianFusionOptions{}.MinInliers(1), 1);
  // All pairwise depths disagree by more than 5 %: no cluster.
  EXPECT_EQ(FuseOne({1.f, 2.f, 4.f, 8.f, 16.f, 32.f}).depth[0], 0.f);
  // Two agree: accepted; with min_inliers = 3 not.
  EXPECT_NEAR(FuseOne({1.f, 2.f, 4.f, 8.f, 8.2f, 32.f}).depth[0], 8.1f, 1e-5);
  MedianFusionOptions three;
  three.min_inliers = 3;
  EXPECT_EQ(FuseOne({1.f, 2.f, 4.f, 8.f, 8.2f, 32.f}, 0, three).depth[0], 0.f);
  EXPECT_EQ(FuseOne({0.f, 0.f, 0.f}).depth[0], 0.f);
}

TEST(MedianFusion, PriorPullsTheClusterButCannotConfirmAlone) {
  // Two pairs of two clusters (4 and 8); d_T = 8.1 with weight 2 picks 8.
  const FusedDepth f = FuseOne({4.f, 4.1f, 8.f, 8.2f}, 8.1f);
  EXPECT_NEAR(f.depth[0], 8.1f, 1e-5);  // median of 8, 8.1, 8.2
  EXPECT_EQ(f.inliers[0], 2);
  // d_T and one pair agreeing are not enough for min_inliers = 2.
  EXPECT_EQ(FuseOne({4.f, 8.f, 16.f}, 8.1f).depth[0], 0.f);
}

TEST(MedianFusion, FewPairsTakeTheMostConfidentDepth) {
  // Two pairwise maps that disagree: the median leaves the pixel undefined,
  // the most-confident rule takes the depth of the confidence 0.8 pair.
  const std::vector<std::vector<float>> d = {{10.f, 6.f, 0.f}, {14.f, 6.1f, 7.f}};
  const std::vector<std::vector<float>> c = {{0.3f, 0.5f, 0.f}, {0.8f, 0.4f, 0.9f}};
  MedianFusionOptions o;
  EXPECT_EQ(o.most_confident_up_to, 2);  // the spec's K ≤ 2
  o.most_confident_up_to = 0;
  const FusedDepth median = FuseMedian(d, c, {}, o);
  EXPECT_EQ(median.depth[0], 0.f);
  EXPECT_NEAR(median.depth[1], 6.05f, 1e-5);
  o.most_confident_up_to = 2;
  const FusedDepth f = FuseMedian(d, c, {}, o);
  EXPECT_EQ(f.depth[0], 14.f);
  EXPECT_NEAR(f.confidence[0], 0.8 * 1 / 2, 1e-6);  // only itself within ε
  EXPECT_EQ(f.depth[1], 6.f);                        // 0.5 > 0.4; both within ε
  EXPECT_NEAR(f.confidence[1], 0.5 * 2 / 2, 1e-6);
  EXPECT_EQ(f.depth[2], 7.f);                        // the only valid one
  // More pairs than the limit: the median again.
  const std::vector<std::vector<float>> d3 = {{10.f}, {14.f}, {10.1f}};
  const std::vector<std::vector<float>> c3 = {{0.1f}, {0.9f}, {0.1f}};
  EXPECT_NEAR(FuseMedian(d3, c3, {}, o).depth[0], 10.05f, 1e-5);
}

TEST(MedianFusion, BadInput) {
  MedianFusionOptions o;
  o.epsilon = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  EXPECT_THROW(FuseMedian({}, {}, {}, {}), InvalidArgument);
  EXPECT_THROW(FuseMedian({{1.f, 2.f}, {1.f}}, {{1.f, 1.f}, {1.f}}, {}, {}), InvalidArgument);
  EXPECT_THROW(FuseMedian({{1.f}}, {{1.f}}, {1.f, 2.f}, {}), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
