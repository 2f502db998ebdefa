// Format-independent parts of the COLMAP reader/writer: model detection,
// the camera parameter mapping and the checks done before writing.
#include "v2m/io/colmap.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/pose.h"

#include <fmt/format.h>

#include <climits>
#include <cmath>
#include <fstream>

namespace v2m::io {

namespace fs = std::filesystem;
using namespace colmap_internal;

namespace {

// The model files with `extension` that are missing in `dir`.
std::vector<std::string> MissingFiles(const fs::path& dir, const char* extension) {
  std::vector<std::string> missing;
  for (const char* stem : {kCamerasName, kImagesName, kPointsName}) {
    std::string name = std::string(stem) + extension;
    std::error_code ec;
    if (!fs::is_regular_file(dir / name, ec)) missing.push_back(name);
  }
  return missing;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

std::string CameraWhat(const SparseCamera& camera) {
  return "camera " + std::to_string(camera.id) + " (" + CameraModelName(camera.model) + ")";
}

}  // namespace

namespace colmap_internal {

std::vector<double> ColmapParams(const SparseCamera& camera) {
  const Intrinsics& in = camera.intrinsics;
  const Distortion& d = in.distortion;
  const double cx = in.cx + kPixelOffset, cy = in.cy + kPixelOffset;
  // Each model must represent the intrinsics exactly, or the write is lossy.
  auto require = [&](bool ok, const char* what) {
    if (!ok) throw InvalidArgument(CameraWhat(camera) + ": cannot represent " + what);
  };
  require(in.skew == 0, "a non-zero skew");
  const bool single_focal = camera.model == CameraModel::kSimplePinhole ||
                            camera.model == CameraModel::kSimpleRadial ||
                            camera.model == CameraModel::kRadial;
  if (single_focal) require(in.fx == in.fy, "fx != fy");
  switch (camera.model) {
    case CameraModel::kSimplePinhole:
      require(d.IsZero(), "distortion");
      return {in.fx, cx, cy};
    case CameraModel::kPinhole:
      require(d.IsZero(), "distortion");
      return {in.fx, in.fy, cx, cy};
    case CameraModel::kSimpleRadial:
      require(d.k2 == 0 && d.k3 == 0 && d.p1 == 0 && d.p2 == 0, "k2, k3, p1 or p2");
      return {in.fx, cx, cy, d.k1};
    case CameraModel::kRadial:
      require(d.k3 == 0 && d.p1 == 0 && d.p2 == 0, "k3, p1 or p2");
      return {in.fx, cx, cy, d.k1, d.k2};
    case CameraModel::kOpenCV:
      require(d.k3 == 0, "k3");
      return {in.fx, in.fy, cx, cy, d.k1, d.k2, d.p1, d.p2};
    case CameraModel::kFullOpenCV:
      return {in.fx, in.fy, cx, cy, d.k1, d.k2, d.p1, d.p2, d.k3, 0, 0, 0};
  }
  throw InvalidArgument("camera " + std::to_string(camera.id) + ": unknown camera model");
}

std::string IntrinsicsFromColmapParams(CameraModel model, std::span<const double> params,
                                       std::int64_t width, std::int64_t height,
                                       Intrinsics* intrinsics) {
  if (width < 1 || width > INT_MAX || height < 1 || height > INT_MAX) {
    return "expected a positive width and height, got " + std::to_string(width) + " x " +
           std::to_string(height);
  }
  const int count = CameraModelParamCount(model);
  if (static_cast<int>(params.size()) != count) {
    return std::string("camera model ") + CameraModelName(model) + " takes " +
           std::to_string(count) + " parameters, got " + std::to_string(params.size());
  }
  for (double p : params) {
    if (!std::isfinite(p)) return "expected finite camera parameters";
  }
  Intrinsics in;
  in.width = static_cast<int>(width);
  in.height = static_cast<int>(height);
  Distortion& d = in.distortion;
  const double* p = params.data();
  const bool single_focal = model == CameraModel::kSimplePinhole ||
                            model == CameraModel::kSimpleRadial || model == CameraModel::kRadial;
  in.fx = p[0];
  in.fy = single_focal ? p[0] : p[1];
  const int c = single_focal ? 1 : 2;  // index of cx
  in.cx = p[c] - kPixelOffset;
  in.cy = p[c + 1] - kPixelOffset;
  if (model == CameraModel::kSimpleRadial || model == CameraModel::kRadial) d.k1 = p[3];
  if (model == CameraModel::kRadial) d.k2 = p[4];
  if (model == CameraModel::kOpenCV || model == CameraModel::kFullOpenCV) {
    d.k1 = p[4];
    d.k2 = p[5];
    d.p1 = p[6];
    d.p2 = p[7];
  }
  if (model == CameraModel::kFullOpenCV) {
    d.k3 = p[8];
    if (p[9] != 0 || p[10] != 0 || p[11] != 0) {
      return "FULL_OPENCV k4, k5, k6 must be 0 (rational distortion is not supported)";
    }
  }
  if (!(in.fx > 0) || !(in.fy > 0)) return "expected positive focal lengths";
  *intrinsics = in;
  return "";
}

void CheckWritable(const SparseModel& model) {
  for (const auto& [id, camera] : model.cameras) {
    if (camera.intrinsics.width < 1 || camera.intrinsics.height < 1) {
      throw InvalidArgument(CameraWhat(camera) + ": the image size must be positive");
    }
    ColmapParams(camera);
  }
  for (const auto& [id, image] : model.images) {
    const std::string what = "image " + std::to_string(id) + " '" + image.name + "'";
    const std::string& name = image.name;
    bool ok = !name.empty() && name.front() != ' ' && name.back() != ' ';
    for (unsigned char ch : name) ok = ok && ch >= 0x20 && ch != 0x7f;
    // The text format ends the name at the end of the line, binary at a NUL.
    if (!ok) throw InvalidArgument(what + ": the name must be non-empty, without control "
                                          "characters or leading/trailing blanks");
    if (image.points2d.size() != image.point3d_ids.size()) {
      throw InvalidArgument(what + ": points2d and point3d_ids differ in length");
    }
  }
}

void AcceptRoundedModel(SparseModel* model, const fs::path& dir, const fs::path& images_file) {
  double worst = 0;
  std::string worst_image;
  std::size_t rounded = 0;
  for (auto& [id, image] : model->images) {
    if (!image.qvec.allFinite()) continue;  // SparseModel::Validate names it
    const double deviation = std::abs(image.qvec.norm() - 1);
    const std::string what = "image " + std::to_string(id) + " '" + image.name + "'";
    if (deviation > kRotationRepairTolerance)
      throw GeometryError(images_file.string() + ": " + what + ": the quaternion's norm is " +
                          fmt::format("{:.6f}", image.qvec.norm()) + ", expected 1 within " +
                          fmt::format("{:.0e}", kRotationRepairTolerance) + " (docs/formats.md)");
    if (deviation > worst) worst = deviation, worst_image = what;
    // Below the rounding tolerance the file's values stay as written (a
    // model read and written again is byte-identical); Pose::FromQuaternion
    // normalises anyway.
    if (deviation > kRotationRoundingTolerance) {
      ++rounded;
      image.qvec /= image.qvec.norm();
    }
  }
  if (rounded > 0)
    V2M_LOG_WARN("{}: {} of {} quaternions are of unit length only to {:.1e} (the largest, {}): normalised "
                 "(tolerance {:.0e}, docs/formats.md)",
                 images_file.string(), rounded, model->images.size(), worst, worst_image, kRotationRepairTolerance);
  std::vector<std::string> newer;
  for (const char* name : {"rigs.txt", "frames.txt", "rigs.bin", "frames.bin"}) {
    std::error_code ec;
    if (fs::is_regular_file(dir / name, ec)) newer.push_back(name);
  }
  if (!newer.empty())
    V2M_LOG_WARN("{}: {} (COLMAP 3.12+ rigs and frames) not read: every image is taken as its own camera pose, "
                 "as images.{} gives it",
                 dir.string(), Join(newer), images_file.extension().string().substr(1));
}

}  // namespace colmap_internal

SparseModel ReadColmapModel(const fs::path& dir) {
  const std::vector<std::string> missing_bin = MissingFiles(dir, ".bin");
  if (missing_bin.empty()) return ReadColmapBinary(dir);
  const std::vector<std::string> missing_txt = MissingFiles(dir, ".txt");
  if (missing_txt.empty()) return ReadColmapText(dir);
  throw IoError(dir.string() + ": not a COLMAP sparse model: missing " + Join(missing_bin) +
                " (binary) and " + Join(missing_txt) + " (text)");
}

void WriteColmapModel(const SparseModel& model, const fs::path& dir, ColmapFormat format) {
  CheckWritable(model);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create folder: " + ec.message());
  if (format == ColmapFormat::kText) {
    WriteColmapText(model, dir);
  } else {
    WriteColmapBinary(model, dir);
  }
}

bool IsColmapModelDir(const fs::path& dir) {
  return MissingFiles(dir, ".bin").empty() || MissingFiles(dir, ".txt").empty();
}

}  // namespace v2m::io
