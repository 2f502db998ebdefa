#include "v2m/sfm/corner_grid.h"

#include "v2m/core/error.h"
#include "v2m/sfm/test_images.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace v2m::sfm {
namespace {

using testing::NoiseTexture;

TEST(DetectGridCorners, FillsEveryCellToItsShareOfATexturedImage) {
  CornerGridOptions o;
  // 40 px cells: room for the share of 7 corners 8 px apart.
  const cv::Mat image = NoiseTexture(640, 480, 5);
  const std::vector<cv::Point2f> corners = DetectGridCorners(image, {}, o);
  std::vector<int> per_cell(o.grid_columns * o.grid_rows, 0);
  for (const cv::Point2f& p : corners) ++per_cell[GridCellOf(p, 640, 480, o)];
  // Every cell gets corners, none more than its share; the cells on the
  // image border lose a strip of border_px, the others are filled.
  for (int row = 0; row < o.grid_rows; ++row)
    for (int col = 0; col < o.grid_columns; ++col) {
      const int n = per_cell[row * o.grid_columns + col];
      EXPECT_GE(n, 1) << row << " " << col;
      EXPECT_LE(n, o.ShareOfCell()) << row << " " << col;
      if (row > 0 && col > 0 && row + 1 < o.grid_rows && col + 1 < o.grid_columns) {
        EXPECT_EQ(n, o.ShareOfCell()) << row << " " << col;
      }
    }
}

TEST(DetectGridCorners, KeepsTheMinimumDistanceToLiveTracksAndEachOther) {
  CornerGridOptions o;
  o.min_distance_px = 10;
  const cv::Mat image = NoiseTexture(320, 240, 5);
  std::vector<cv::Point2f> live;
  for (int i = 0; i < 40; ++i) live.emplace_back(20.f + 7.f * i, 120.f);
  const std::vector<cv::Point2f> corners = DetectGridCorners(image, live, o);
  ASSERT_FALSE(corners.empty());
  for (std::size_t i = 0; i < corners.size(); ++i) {
    for (const cv::Point2f& l : live) EXPECT_GE(std::hypot(corners[i].x - l.x, corners[i].y - l.y), 10.0);
    for (std::size_t j = i + 1; j < corners.size(); ++j)
      EXPECT_GE(std::hypot(corners[i].x - corners[j].x, corners[i].y - corners[j].y), 10.0);
  }
}

TEST(DetectGridCorners, AddsNothingToFullCellsOrTexturelessImages) {
  CornerGridOptions o;
  o.grid_columns = 2;
  o.grid_rows = 1;
  o.max_corners = 2;  // one per cell
  const cv::Mat image = NoiseTexture(200, 100, 5);
  // The left cell holds a live track: only the right cell gets a corner.
  const std::vector<cv::Point2f> corners = DetectGridCorners(image, {cv::Point2f(50, 50)}, o);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_GE(corners[0].x, 100.f);
  EXPECT_TRUE(DetectGridCorners(cv::Mat(100, 200, CV_8UC1, cv::Scalar(77)), {}, o).empty());
}

TEST(DetectGridCorners, FindsTheCornersOfASquare) {
  cv::Mat image(120, 120, CV_8UC1, cv::Scalar(40));
  cv::rectangle(image, cv::Rect(40, 40, 40, 40), cv::Scalar(220), cv::FILLED);
  CornerGridOptions o;
  o.grid_columns = o.grid_rows = 2;
  o.max_corners = 4;
  const std::vector<cv::Point2f> corners = DetectGridCorners(image, {}, o);
  ASSERT_EQ(corners.size(), 4u);
  // Each response peak within 1.5 px of a true corner (39.5 / 79.5: between pixels).
  for (const cv::Point2f& p : corners) {
    const double dx = std::min(std::abs(p.x - 39.5), std::abs(p.x - 79.5));
    const double dy = std::min(std::abs(p.y - 39.5), std::abs(p.y - 79.5));
    EXPECT_LE(std::hypot(dx, dy), 1.5) << p;
  }
}

TEST(GridCellOf, AgreesWithTheCellsTheDetectorScans) {
  // 100 px over 3 cells: pixels 0..32, 33..65, 66..99 (floor(i·100/3)).
  CornerGridOptions o;
  o.grid_columns = 3;
  o.grid_rows = 1;
  EXPECT_EQ(GridCellOf(cv::Point2f(32, 0), 100, 10, o), 0);
  EXPECT_EQ(GridCellOf(cv::Point2f(33, 0), 100, 10, o), 1);
  EXPECT_EQ(GridCellOf(cv::Point2f(65, 0), 100, 10, o), 1);
  EXPECT_EQ(GridCellOf(cv::Point2f(66, 0), 100, 10, o), 2);
  EXPECT_EQ(GridCellOf(cv::Point2f(99, 0), 100, 10, o), 2);
  EXPECT_EQ(GridCellOf(cv::Point2f(-5, 0), 100, 10, o), 0);
  EXPECT_EQ(GridCellOf(cv::Point2f(150, 0), 100, 10, o), 2);
}

TEST(CornerGridOptions, CheckNamesTheField) {
  CornerGridOptions o;
  o.quality_level = 0;
  try {
    o.Check();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("CornerGridOptions.quality_level"), std::string::npos);
  }
  EXPECT_THROW(DetectGridCorners(cv::Mat(10, 10, CV_8UC3), {}, CornerGridOptions{}), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
