#include "v2m/eval/scene_mask.h"

#include "v2m/core/error.h"
#include "v2m/io/image_io.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

namespace v2m::eval {
namespace {

TEST(SceneMask, ReadsTheMaskOfTheImageStem) {
  testing::ScratchDir dir;
  cv::Mat mask(4, 6, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(1, 2, 3, 1)).setTo(200);
  io::WriteImage(dir.path() / "frame_07.png", mask);
  const cv::Mat read = ReadSceneMask(dir.path(), "frame_07.jpg", 6, 4);  // the stem names the mask
  ASSERT_EQ(read.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(read != mask), 0);
}

TEST(SceneMask, DepthIsOneOnTheSceneAndZeroElsewhere) {
  cv::Mat mask(3, 5, CV_8UC1, cv::Scalar(0));
  mask.at<std::uint8_t>(1, 2) = 1;
  mask.at<std::uint8_t>(2, 4) = 255;
  const DepthMap d = SceneDepthOf(mask);
  ASSERT_EQ(d.width(), 5);
  ASSERT_EQ(d.height(), 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) EXPECT_EQ(d.at(x, y), (x == 2 && y == 1) || (x == 4 && y == 2) ? 1.f : 0.f) << x << "," << y;
}

TEST(SceneMask, MissingOrMisSizedMasksAreRefused) {
  testing::ScratchDir dir;
  EXPECT_THROW(ReadSceneMask(dir.path(), "a.png", 6, 4), IoError);
  io::WriteImage(dir.path() / "a.png", cv::Mat(4, 6, CV_8UC1, cv::Scalar(255)));
  try {
    ReadSceneMask(dir.path(), "a.png", 8, 4);
    FAIL() << "a 6×4 mask for an 8×4 image was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("a.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("8×4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SceneDepthOf(cv::Mat()), InvalidArgument);
}

}  // namespace
}  // namespace v2m::eval
