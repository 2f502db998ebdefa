#include "v2m/dense/exposure_gain.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <random>

namespace v2m::dense {
namespace {

cv::Mat Texture(int w, int h, unsigned seed) {
  cv::Mat noise(h, w, CV_8UC1);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> level(40, 200);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) noise.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(level(rng));
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 1.5);
  return smooth;
}

std::vector<Vec2d> Grid(int w, int h, int step) {
  std::vector<Vec2d> px;
  for (int y = step; y < h - step; y += step)
    for (int x = step; x < w - step; x += step) px.emplace_back(x, y);
  return px;
}

// The view is the reference shifted by (dx, dy) and darkened by 0.8: the
// gain that undoes it is 1.25, measured at the shifted projections.
TEST(ExposureGain, UndoesAGainBetweenShiftedImages) {
  const int w = 160, h = 120, dx = 7, dy = -3;
  const cv::Mat ref = Texture(w, h, 3);
  cv::Mat shifted;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(ref, shifted, M, ref.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT);
  const cv::Mat view = ApplyGain(shifted, 0.8);
  const std::vector<Vec2d> ref_px = Grid(w, h, 10);
  std::vector<Vec2d> view_px;
  for (const Vec2d& x : ref_px) view_px.push_back(x + Vec2d(dx, dy));
  const double g = ExposureGain(ref, view, ref_px, view_px);
  EXPECT_NEAR(g, 1.25, 0.01);
  // Applied, the gain brings the view back to the reference's levels.
  const cv::Mat back = ApplyGain(view, g);
  EXPECT_NEAR(cv::mean(back(cv::Rect(20, 20, 100, 80)))[0], cv::mean(shifted(cv::Rect(20, 20, 100, 80)))[0], 0.5);
}

// A third of the points see something else in the view (occlusions): the
// median ignores them.
TEST(ExposureGain, OutlierPointsDoNotMoveTheMedian) {
  const int w = 160, h = 120;
  const cv::Mat ref = Texture(w, h, 5);
  const cv::Mat view = ApplyGain(ref, 1.1);
  std::vector<Vec2d> ref_px = Grid(w, h, 8), view_px = ref_px;
  for (std::size_t i = 0; i < view_px.size(); i += 3) view_px[i] = Vec2d(w - 1 - view_px[i].x(), view_px[i].y());
  EXPECT_NEAR(ExposureGain(ref, view, ref_px, view_px), 1 / 1.1, 0.01);
}

TEST(ExposureGain, TooFewUsablePointsGiveGainOne) {
  const cv::Mat ref = Texture(64, 48, 1), view = ApplyGain(ref, 0.7);
  const std::vector<Vec2d> px = {{10, 10}, {20, 20}, {30, 30}};
  EXPECT_EQ(ExposureGain(ref, view, px, px), 1);
  // Points whose window leaves the image are not usable.
  std::vector<Vec2d> edge(50, Vec2d(1, 1));
  EXPECT_EQ(ExposureGain(ref, view, edge, edge), 1);
}

TEST(ExposureGain, BadInputIsRefused) {
  const cv::Mat ref = Texture(64, 48, 1);
  EXPECT_THROW(ExposureGain(ref, cv::Mat(), {}, {}), InvalidArgument);
  EXPECT_THROW(ExposureGain(ref, ref, {{1, 1}}, {}), InvalidArgument);
  cv::Mat colour;
  cv::cvtColor(ref, colour, cv::COLOR_GRAY2BGR);
  EXPECT_THROW(ExposureGain(colour, ref, {}, {}), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
