#include "v2m/pipeline/keyframes.h"

#include "v2m/core/error.h"
#include "v2m/pipeline/test_views.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace v2m::pipeline {
namespace {

using testing::Texture;
using testing::View;

std::vector<int> Kept(const std::vector<KeyframeDecision>& decisions) {
  std::vector<int> kept;
  for (const auto& d : decisions) {
    if (d.kept) kept.push_back(d.index);
  }
  return kept;
}

TEST(Keyframes, MedianFlowMeasuresAKnownShift) {
  const cv::Mat t = Texture();
  KeyframeOptions o;
  int tracked = 0;
  EXPECT_NEAR(MedianFlowDisplacement(View(t, 0), View(t, 3, 4), o, &tracked), 5.0, 0.1);
  EXPECT_GE(tracked, 100);
  EXPECT_NEAR(MedianFlowDisplacement(View(t, 0), View(t, 10.5), o), 10.5, 0.1);
  EXPECT_NEAR(MedianFlowDisplacement(View(t, 0), View(t, 0), o), 0.0, 0.01);
}

TEST(Keyframes, ParallaxIsInOriginalPixelsWhenFramesAreDownscaled) {
  const cv::Mat t = Texture();
  KeyframeOptions o;
  o.max_analysis_width = 160;  // half of the 320-pixel frames
  EXPECT_NEAR(MedianFlowDisplacement(View(t, 0), View(t, 12), o), 12.0, 0.3);
}

TEST(Keyframes, BlurLowersSharpness) {
  const cv::Mat t = Texture();
  const KeyframeOptions o;
  const double sharp = Sharpness(View(t, 0), o);
  EXPECT_LT(Sharpness(View(t, 0, 0, 1.0), o), 0.6 * sharp);
  EXPECT_LT(Sharpness(View(t, 0, 0, 3.0), o), 0.1 * sharp);
}

TEST(Keyframes, DropsBlurredFramesAndNearDuplicatesKeepsSharpMovingOnes) {
  const cv::Mat t = Texture();
  KeyframeOptions o;
  o.min_parallax_px = 5;
  // shift (px), blur sigma:         0       1          2        3          4
  const std::vector<cv::Mat> frames = {View(t, 0), View(t, 0.4), View(t, 12), View(t, 12, 0, 3),
                                       View(t, 24), View(t, 24.6), View(t, 36), View(t, 37, 0, 3),
                                       View(t, 48)};
  //                                     5             6            7                 8
  const auto decisions = SelectKeyframes(frames, o);
  EXPECT_EQ(Kept(decisions), (std::vector<int>{0, 2, 4, 6, 8}));
  EXPECT_EQ(decisions[0].reason, "first");
  EXPECT_EQ(decisions[1].reason, "too little parallax");
  EXPECT_NEAR(decisions[1].parallax_px, 0.4, 0.1);
  EXPECT_EQ(decisions[3].reason, "blurred");
  EXPECT_EQ(decisions[7].reason, "blurred");
  for (int i : {2, 4, 6, 8}) {
    EXPECT_EQ(decisions[i].reason, "parallax");
    EXPECT_NEAR(decisions[i].parallax_px, 12.0, 0.2) << "frame " << i;
  }
  EXPECT_NEAR(decisions[5].parallax_px, 0.6, 0.1);
}

TEST(Keyframes, ParallaxAccumulatesSinceTheLastKeptKeyframe) {
  const cv::Mat t = Texture();
  KeyframeOptions o;
  o.min_parallax_px = 5;
  std::vector<cv::Mat> frames;
  for (int i = 0; i <= 6; ++i) frames.push_back(View(t, 2.0 * i));  // 2 px per frame
  // 2 and 4 px from frame 0 are too little; 6 px (frame 3) is enough; then
  // frames 4, 5 are 2, 4 px from frame 3 and frame 6 is 6 px from it.
  EXPECT_EQ(Kept(SelectKeyframes(frames, o)), (std::vector<int>{0, 3, 6}));
}

TEST(Keyframes, AFrameThatCannotBeTrackedIsKept) {
  const cv::Mat t = Texture();
  KeyframeOptions o;
  o.min_parallax_px = 5;
  // A different scene entirely (a cut in the video): tracks fail the round trip.
  const cv::Mat other = View(Texture(99), 0);
  const auto decisions = SelectKeyframes({View(t, 0), other}, o);
  EXPECT_EQ(decisions[1].reason, "lost track") << decisions[1].tracked;
  EXPECT_TRUE(decisions[1].kept);
}

TEST(Keyframes, AJumpAboveTheParallaxFractionIsKeptAndFlagged) {
  const cv::Mat t = Texture();
  KeyframeOptions o;
  o.min_parallax_px = 5;
  o.max_parallax_fraction = 0.05;  // 16 px of the 320-pixel frames
  const auto decisions = SelectKeyframes({View(t, 0), View(t, 12), View(t, 32)}, o);
  EXPECT_EQ(decisions[1].reason, "parallax");        // 12 px
  EXPECT_EQ(decisions[2].reason, "large parallax");  // 20 px since frame 1
  EXPECT_TRUE(decisions[2].kept);
  EXPECT_NEAR(decisions[2].parallax_px, 20.0, 0.3);
}

TEST(Keyframes, MedianAndOptionChecks) {
  EXPECT_EQ(Median({}), 0);
  EXPECT_EQ(Median({3, 1, 2}), 2);
  EXPECT_EQ(Median({4, 1, 3, 2}), 2.5);
  KeyframeOptions o;
  o.blur_ratio = 1.5;
  EXPECT_THROW(o.Check(), InvalidArgument);
  EXPECT_THROW(SelectKeyframes({cv::Mat()}, KeyframeOptions{}), InvalidArgument);
}

}  // namespace
}  // namespace v2m::pipeline
