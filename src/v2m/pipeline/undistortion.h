// Undistorted keyframes: the dense, tessellate, texture and report stages
// assume pinhole frames, while structure from motion refines k1, k2 and a
// user's COLMAP model may carry any distortion of core/camera.h. When the
// sparse model's distortion moves some pixel by more than a tenth of a pixel,
// the sparse stage resamples its keyframes into pinhole images and rewrites
// the model for them — what COLMAP's image_undistorter does before its dense
// stage — so everything after it works on a consistent pinhole camera.
//
// The pinhole camera keeps the image size and principal point and scales the
// focal lengths so that every one of its pixels sees inside the distorted
// frame: no black border for the matcher to match against (barrel distortion
// pulls the pinhole border inwards, so its view widens slightly; pincushion
// narrows it). Beyond where the lens polynomial folds over, nothing is kept.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/core/sparse_model.h"

#include <filesystem>

#include <opencv2/core.hpp>

namespace v2m::pipeline {

// The largest pixel displacement the distortion of `k` causes inside the image
// (sampled on the border and a grid), in pixels; 0 without distortion.
double MaxDistortionShift(const Intrinsics& k);

// The pinhole camera of the undistorted image and, per pixel of it, where it
// samples the distorted image (for cv::remap, CV_32FC1).
struct Undistortion {
  Intrinsics pinhole;
  cv::Mat map_x, map_y;
};
// Throws GeometryError naming `what` when the distortion folds the image (no
// focal scale in [1/4, 4] keeps the pinhole view inside the frame).
Undistortion MakeUndistortion(const Intrinsics& distorted, const std::string& what);

// Where a pixel of the distorted image lands in the pinhole image.
Vec2d UndistortPixel(const Intrinsics& distorted, const Intrinsics& pinhole, const Vec2d& pixel);

// The sparse stage's last step (MakeSparseStage, and run's structure from
// motion): when some camera of the model in `sparse_dir` moves a pixel by more
// than `min_shift_px`, writes
//   sparse_dir/images/<name>          the keyframes of frames_dir, undistorted,
//   sparse_dir/images/holdout/<name>  the held-out ones (with sparse_dir/holdout),
//   sparse_dir/distorted/             the model as it was (and distorted/holdout),
// and rewrites the model in sparse_dir (and sparse_dir/holdout) with pinhole
// cameras and moved 2D points. Returns true when it undistorted. Error naming
// the image when a keyframe of the model is missing from frames_dir.
bool UndistortSparseModel(const std::filesystem::path& sparse_dir, const std::filesystem::path& frames_dir,
                          double min_shift_px = 0.1);

// The keyframe images the stages after `sparse` read: sparse/images when the
// sparse stage undistorted them, else the frames folder. `sparse_dir` and
// `frames_dir` are the two stage folders of a workspace.
std::filesystem::path KeyframeImages(const std::filesystem::path& sparse_dir, const std::filesystem::path& frames_dir);

// The folder name of the undistorted keyframes inside the sparse folder.
inline constexpr const char* kUndistortedImagesFolder = "images";

}  // namespace v2m::pipeline
