#include "v2m/pipeline/undistortion.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"
#include "v2m/io/colmap.h"
#include "v2m/io/image_io.h"
#include "v2m/pipeline/frames_stage.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;

namespace v2m::pipeline {

namespace {

// Pixels on the image border (every `step` px) and, with `interior`, a grid inside.
std::vector<Vec2d> SamplePixels(const Intrinsics& k, int step, bool interior) {
  std::vector<Vec2d> p;
  const double w = k.width - 1, h = k.height - 1;
  for (double x = 0;; x = std::min(w, x + step)) {
    p.push_back({x, 0}), p.push_back({x, h});
    if (x >= w) break;
  }
  for (double y = 0;; y = std::min(h, y + step)) {
    p.push_back({0, y}), p.push_back({w, y});
    if (y >= h) break;
  }
  if (interior)
    for (double y = step; y < h; y += step)
      for (double x = step; x < w; x += step) p.push_back({x, y});
  return p;
}

Intrinsics Pinhole(const Intrinsics& distorted, double scale) {
  Intrinsics k = distorted;
  k.distortion = {};
  k.fx *= scale, k.fy *= scale, k.skew *= scale;
  return k;
}

// Every border pixel of the pinhole camera looks inside the distorted frame.
// For the radial models this tests the whole image: the distortion maps the
// pinhole border onto a closed curve around the principal point.
bool SeesInside(const Intrinsics& distorted, const Intrinsics& pinhole, const std::vector<Vec2d>& border) {
  for (const Vec2d& q : border) {
    const Vec3d ray = pinhole.Unproject(q);
    const Vec2d n(ray.x(), ray.y());
    if (!distorted.OnValidBranch(n) || !distorted.InImage(distorted.Project(ray))) return false;
  }
  return true;
}

}  // namespace

double MaxDistortionShift(const Intrinsics& k) {
  if (k.distortion.IsZero()) return 0;
  const Intrinsics pinhole = Pinhole(k, 1);
  double shift = 0;
  for (const Vec2d& q : SamplePixels(k, 16, true)) {
    const Vec3d ray = pinhole.Unproject(q);
    shift = std::max(shift, (k.Project(ray) - q).norm());
  }
  return shift;
}

Undistortion MakeUndistortion(const Intrinsics& distorted, const std::string& what) {
  distorted.Validate(what);
  const std::vector<Vec2d> border = SamplePixels(distorted, 4, false);
  // The smallest focal scale whose view fits: bisection on [1/4, 4], where
  // seeing inside is monotone in the scale (a narrower view stays inside).
  double lo = 0.25, hi = 4;
  if (!SeesInside(distorted, Pinhole(distorted, hi), border))
    throw GeometryError(what + ": the lens distortion (k1 = " + std::to_string(distorted.distortion.k1) +
                        ", k2 = " + std::to_string(distorted.distortion.k2) +
                        ") folds the image: no pinhole view of it fits inside the frame");
  if (SeesInside(distorted, Pinhole(distorted, lo), border)) hi = lo;
  for (int i = 0; i < 40 && hi - lo > 1e-6; ++i) {
    const double mid = 0.5 * (lo + hi);
    (SeesInside(distorted, Pinhole(distorted, mid), border) ? hi : lo) = mid;
  }
  Undistortion u;
  u.pinhole = Pinhole(distorted, hi);
  u.map_x.create(distorted.height, distorted.width, CV_32FC1);
  u.map_y.create(distorted.height, distorted.width, CV_32FC1);
  ParallelFor(0, distorted.height, [&](std::int64_t y0, std::int64_t y1) {
    for (int y = static_cast<int>(y0); y < y1; ++y)
      for (int x = 0; x < distorted.width; ++x) {
        const Vec2d source = distorted.Project(u.pinhole.Unproject({x, y}));
        u.map_x.at<float>(y, x) = static_cast<float>(source.x());
        u.map_y.at<float>(y, x) = static_cast<float>(source.y());
      }
  });
  return u;
}

Vec2d UndistortPixel(const Intrinsics& distorted, const Intrinsics& pinhole, const Vec2d& pixel) {
  return pinhole.Project(distorted.Unproject(pixel));
}

namespace {

// Undistorts the images of `model` (read from frames_dir, written under the
// same names to images_dir) and returns the model for them.
SparseModel UndistortImages(const SparseModel& model, const fs::path& frames_dir, const fs::path& images_dir) {
  SparseModel out = model;
  std::map<std::uint32_t, Undistortion> by_camera;
  for (auto& [id, camera] : out.cameras) {
    const Undistortion& u = by_camera[id] =
        MakeUndistortion(camera.intrinsics, frames_dir.string() + ": camera " + std::to_string(id));
    camera.intrinsics = u.pinhole;
    camera.model = SimplestCameraModel(u.pinhole);
  }
  for (auto& [id, image] : out.images) {
    const Intrinsics& before = model.cameras.at(image.camera_id).intrinsics;
    const Intrinsics& after = by_camera.at(image.camera_id).pinhole;
    for (Vec2d& p : image.points2d) p = UndistortPixel(before, after, p);
  }
  std::vector<const SparseImage*> images;
  for (const auto& [id, image] : out.images) images.push_back(&image);
  for (const SparseImage* image : images)
    if (!fs::exists(frames_dir / image->name))
      throw IoError(frames_dir.string() + ": keyframe " + image->name + " of the sparse model is missing");
  fs::create_directories(images_dir);
  ParallelFor(0, static_cast<std::int64_t>(images.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      const SparseImage& image = *images[static_cast<std::size_t>(i)];
      const Undistortion& u = by_camera.at(image.camera_id);
      const cv::Mat frame = io::ReadImage(frames_dir / image.name, cv::IMREAD_UNCHANGED);
      if (frame.cols != u.map_x.cols || frame.rows != u.map_x.rows)
        throw FormatError((frames_dir / image.name).string() + ": the image is " + std::to_string(frame.cols) + "×" +
                          std::to_string(frame.rows) + ", its camera " + std::to_string(u.map_x.cols) + "×" +
                          std::to_string(u.map_x.rows));
      cv::Mat undistorted;
      cv::remap(frame, undistorted, u.map_x, u.map_y, cv::INTER_CUBIC, cv::BORDER_REPLICATE);
      io::WriteImage(images_dir / image.name, undistorted);
    }
  });
  return out;
}

}  // namespace

bool UndistortSparseModel(const fs::path& sparse_dir, const fs::path& frames_dir, double min_shift_px) {
  const SparseModel model = io::ReadColmapModel(sparse_dir);
  double shift = 0;
  for (const auto& [id, camera] : model.cameras) shift = std::max(shift, MaxDistortionShift(camera.intrinsics));
  if (shift <= min_shift_px) return false;
  V2M_LOG_INFO("sparse: the lens distortion moves pixels by up to {:.2f} px: undistorting the keyframes", shift);
  const fs::path images = sparse_dir / kUndistortedImagesFolder;
  io::WriteColmapModel(model, sparse_dir / "distorted", io::ColmapFormat::kText);
  const SparseModel pinhole = UndistortImages(model, frames_dir, images);
  const fs::path holdout = sparse_dir / kHoldoutFolder;
  if (io::IsColmapModelDir(holdout)) {
    const SparseModel held = io::ReadColmapModel(holdout);
    io::WriteColmapModel(held, sparse_dir / "distorted" / kHoldoutFolder, io::ColmapFormat::kText);
    io::WriteColmapModel(UndistortImages(held, frames_dir / kHoldoutFolder, images / kHoldoutFolder), holdout,
                         io::ColmapFormat::kText);
  }
  io::WriteColmapModel(pinhole, sparse_dir, io::ColmapFormat::kText);
  return true;
}

fs::path KeyframeImages(const fs::path& sparse_dir, const fs::path& frames_dir) {
  const fs::path images = sparse_dir / kUndistortedImagesFolder;
  return fs::is_directory(images) ? images : frames_dir;
}

}  // namespace v2m::pipeline
