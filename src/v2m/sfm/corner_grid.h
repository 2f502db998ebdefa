// Shi–Tomasi corners detected per grid cell, so that the tracks of a
// sequence cover the image evenly (the catadioptric-sequence paper tracks
// Harris points; spec §A.3 step 1).
//
// The image is cut into columns × rows cells. Each cell has a share of
// max_corners; a cell holding fewer live tracks than its share receives new
// corners up to it: the strongest local maxima of the minimum eigenvalue of
// the structure tensor (cv::cornerMinEigenVal) in the cell, at least
// min_distance_px from every live track and from each other, and above
// quality_level × the strongest response in the whole image (so that a
// textureless cell — sky, a plain roof — gets no noise corners).
//
// Corners are at integer pixel centres (the maxima of the response): a new
// track starts exactly where the response peaks, and KLT follows it with
// sub-pixel precision from there. Deterministic: ties between equal responses
// are broken by position.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace v2m::sfm {

struct CornerGridOptions {
  // Grid over the whole image. 16 × 12 cells of 40 px at 640 × 480.
  int grid_columns = 16;
  int grid_rows = 12;
  // Live tracks wanted over the whole image; each cell's share is
  // max_corners / (columns · rows), at least 1.
  int max_corners = 1500;
  // Weakest accepted response relative to the image's strongest (OpenCV's
  // goodFeaturesToTrack convention) ...
  double quality_level = 0.01;
  // ... lowered to noise_multiple × the image's median response (the level
  // of its flat parts: plain walls, sky, their noise), but not below
  // min_quality_level × the strongest. Relative to the strongest alone, one
  // high-contrast object (the interior's bookshelf) suppresses the weak
  // texture of everything else: at 0.01 the interior's frames kept 60–550
  // corners, most on the bookshelf and the furniture's edges, none on the
  // floor; with the lowered threshold (6 × the median ≈ 0.003 × the
  // strongest there) the floor's tiles and the furniture's texture get
  // corners too, while the rendering noise of the plain walls (up to about
  // 4 × the median) gets none. On an image textured all over the median is
  // high and the threshold stays at quality_level. noise_multiple = 0: no
  // lowering.
  double noise_multiple = 6;
  double min_quality_level = 0.001;
  // Minimum distance of a new corner to every live track and new corner.
  double min_distance_px = 8;
  // Side of the structure-tensor window (cv::cornerMinEigenVal blockSize).
  int block_size = 3;
  // Corners closer than this to the image border are not detected (KLT's
  // window and the descriptors need a neighbourhood).
  int border_px = 8;

  int ShareOfCell() const;
  // Throws InvalidArgument naming the field ("CornerGridOptions.grid_rows").
  void Check() const;
};

// New corners for `grey` (CV_8UC1) given the live track positions `live`,
// in cell order (row-major), strongest first within a cell.
std::vector<cv::Point2f> DetectGridCorners(const cv::Mat& grey, const std::vector<cv::Point2f>& live,
                                           const CornerGridOptions& options);

// The cell (row-major index) of a pixel; positions outside the image are
// clamped to the nearest cell.
int GridCellOf(const cv::Point2f& p, int width, int height, const CornerGridOptions& options);

}  // namespace v2m::sfm
