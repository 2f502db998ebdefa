#include "v2m/io/pose_source.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/io/colmap.h"
#include "v2m/io/image_io.h"
#include "v2m/io/projection_matrices.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace v2m::io {

namespace fs = std::filesystem;

PoseSource PoseSource::Parse(const std::string& text) {
  static const std::pair<const char*, Kind> kPrefixes[] = {
      {"colmap:", Kind::kColmap}, {"par:", Kind::kPar}, {"projmatrix:", Kind::kProjMatrix}};
  for (const auto& [prefix, kind] : kPrefixes) {
    const std::string p = prefix;
    if (text.rfind(p, 0) == 0 && text.size() > p.size()) return {kind, fs::path(text.substr(p.size()))};
  }
  throw InvalidArgument("pose source '" + text + "' is not one of colmap:DIR, par:FILE, projmatrix:DIR");
}

std::string PoseSource::ToString() const {
  switch (kind) {
    case Kind::kColmap: return "colmap:" + path.string();
    case Kind::kPar: return "par:" + path.string();
    case Kind::kProjMatrix: return "projmatrix:" + path.string();
  }
  return path.string();
}

namespace {

std::string StemOf(const std::string& name) { return fs::path(name).stem().string(); }

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  const std::size_t shown = std::min<std::size_t>(names.size(), 8);
  for (std::size_t i = 0; i < shown; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > shown) out += ", … (" + std::to_string(names.size()) + " in all)";
  return out;
}

std::vector<std::string> ImageFileNames(const fs::path& image_dir) {
  std::vector<std::string> names;
  for (const fs::path& p : ListImages(image_dir)) names.push_back(p.filename().string());
  return names;
}

std::string Scientific(double value) { return fmt::format("{:.1e}", value); }

// R of a file written by another tool, rounded as it printed it: refused
// beyond kRotationRepairTolerance (the message says by how much), replaced by
// the nearest rotation beyond kRotationRoundingTolerance, else kept as
// written. Returns the deviation it had.
double RepairRotation(Mat3d* R, const std::string& what) {
  const double deviation = RotationDeviation(*R);
  if (!(deviation <= kRotationRepairTolerance)) {
    const double orthogonality = R->allFinite() ? (R->transpose() * *R - Mat3d::Identity()).cwiseAbs().maxCoeff() : NAN;
    throw GeometryError(what + ": R is not a rotation: max |RᵀR − I| = " + Scientific(orthogonality) + ", det R = " +
                        fmt::format("{:.6f}", R->determinant()) + " (a rotation within rounding needs both within " +
                        Scientific(kRotationRepairTolerance) + "; docs/formats.md)");
  }
  if (deviation > kRotationRoundingTolerance) *R = NearestRotation(*R);
  return deviation;
}

// Intrinsics + pose of one frame; decomposes P unless K, R, t are given.
// `rotation_deviation` gets how far the given R was from a rotation.
Camera CameraOfFrame(const FrameProjection& frame, const ImageSize& size, const std::string& what,
                     double* rotation_deviation) {
  Mat3d K;
  Pose pose;
  *rotation_deviation = 0;
  if (frame.K && frame.R && frame.t) {
    K = *frame.K / (*frame.K)(2, 2);
    pose = {*frame.R, *frame.t};
    *rotation_deviation = RepairRotation(&pose.R, what);
  } else {
    const ProjectionDecomposition d = DecomposeProjection(frame.P);
    K = d.K;
    pose = d.pose;
  }
  ValidatePose(pose, what);
  Intrinsics in = Intrinsics::FromK(K, size.width, size.height);
  // Decomposition leaves a skew of rounding size; COLMAP's models have none.
  if (std::abs(in.skew) <= 1e-6 * in.fx) in.skew = 0;
  in.Validate(what);
  return {in, pose};
}

SparseModel ModelFromProjections(const std::vector<FrameProjection>& frames, const fs::path& image_dir,
                                 const std::string& source) {
  if (image_dir.empty()) throw InvalidArgument(source + ": --images is required to pair these poses with images");
  const std::vector<std::string> images = ImageFileNames(image_dir);
  std::vector<std::string> pose_names;
  for (const auto& f : frames) pose_names.push_back(f.name);
  const std::vector<std::size_t> pairing = PairPosesWithImages(pose_names, images, source);
  SparseModel model;
  std::map<std::tuple<int, int, double, double, double, double, double>, std::uint32_t> camera_ids;
  double worst_deviation = 0;
  std::size_t rounded = 0, worst = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string& image_name = images[pairing[i]];
    const ImageSize size = ReadImageSize(image_dir / image_name);
    double deviation = 0;
    const Camera camera = CameraOfFrame(frames[i], size, source + ": frame " + frames[i].name, &deviation);
    if (deviation > kRotationRoundingTolerance) ++rounded;
    if (deviation > worst_deviation) worst_deviation = deviation, worst = i;
    const Intrinsics& in = camera.intrinsics;
    // Frames with identical intrinsics share one camera, as in COLMAP.
    const auto key = std::make_tuple(in.width, in.height, in.fx, in.fy, in.cx, in.cy, in.skew);
    auto [it, inserted] = camera_ids.emplace(key, static_cast<std::uint32_t>(camera_ids.size() + 1));
    if (inserted) model.cameras[it->second] = {it->second, in.skew == 0 ? SimplestCameraModel(in) : CameraModel::kPinhole, in};
    SparseImage image;
    image.id = static_cast<std::uint32_t>(i + 1);
    image.camera_id = it->second;
    image.name = image_name;
    image.set_pose(camera.pose);
    model.images[image.id] = std::move(image);
  }
  if (rounded > 0)
    V2M_LOG_WARN("{}: {} of {} rotations are orthonormal only to {} (the largest, frame {}): re-orthonormalised "
                 "to the nearest rotation (tolerance {}, docs/formats.md)",
                 source, rounded, frames.size(), Scientific(worst_deviation), frames[worst].name,
                 Scientific(kRotationRepairTolerance));
  return model;
}

void CheckColmapImagesExist(const SparseModel& model, const fs::path& image_dir, const std::string& source) {
  std::vector<std::string> missing;
  for (const auto& [id, image] : model.images)
    if (!fs::exists(image_dir / image.name)) missing.push_back(image.name);
  if (!missing.empty())
    throw InvalidArgument(source + ": " + std::to_string(missing.size()) + " image(s) named by the model are not in " +
                          image_dir.string() + ": " + JoinNames(missing));
}

}  // namespace

std::vector<std::size_t> PairPosesWithImages(const std::vector<std::string>& pose_names,
                                             const std::vector<std::string>& image_names,
                                             const std::string& source) {
  std::map<std::string, std::size_t> image_by_stem;
  for (std::size_t i = 0; i < image_names.size(); ++i) image_by_stem.emplace(StemOf(image_names[i]), i);
  std::vector<std::size_t> pairing;
  for (const std::string& name : pose_names) {
    auto it = image_by_stem.find(StemOf(name));
    if (it == image_by_stem.end()) break;
    pairing.push_back(it->second);
  }
  if (pairing.size() == pose_names.size()) return pairing;
  if (pose_names.size() == image_names.size()) {
    V2M_LOG_WARN("{}: pose names do not match the image names; pairing {} poses with the images in sorted order",
                 source, pose_names.size());
    pairing.resize(pose_names.size());
    for (std::size_t i = 0; i < pairing.size(); ++i) pairing[i] = i;
    return pairing;
  }
  std::vector<std::string> without_image;
  for (const std::string& name : pose_names)
    if (!image_by_stem.count(StemOf(name))) without_image.push_back(name);
  throw InvalidArgument(source + ": cannot pair " + std::to_string(pose_names.size()) + " poses with " +
                        std::to_string(image_names.size()) + " images (names differ and counts differ).\n  poses:  " +
                        JoinNames(pose_names) + "\n  images: " + JoinNames(image_names) +
                        "\n  no image for: " + JoinNames(without_image));
}

SparseModel LoadPoses(const PoseSource& source, const fs::path& image_dir) {
  const std::string what = source.ToString();
  switch (source.kind) {
    case PoseSource::Kind::kColmap: {
      SparseModel model = ReadColmapModel(source.path);
      if (!image_dir.empty()) CheckColmapImagesExist(model, image_dir, what);
      return model;
    }
    case PoseSource::Kind::kPar:
      return ModelFromProjections(ReadMiddleburyPar(source.path), image_dir, what);
    case PoseSource::Kind::kProjMatrix:
      return ModelFromProjections(ReadProjMatrixDir(source.path), image_dir, what);
  }
  throw InvalidArgument("unknown pose source kind");
}

void WritePoses(const SparseModel& model, const PoseSource& target) {
  if (target.kind == PoseSource::Kind::kColmap) {
    WriteColmapModel(model, target.path, ColmapFormat::kText);
    return;
  }
  std::vector<FrameProjection> frames;
  for (const auto& [id, image] : model.images) {
    const Camera camera = model.CameraOf(id);
    if (!camera.intrinsics.distortion.IsZero())
      throw InvalidArgument(target.ToString() + ": image " + image.name +
                            " has lens distortion, which projection matrices cannot carry; undistort the images first");
    FrameProjection f;
    f.name = target.kind == PoseSource::Kind::kPar ? image.name : fs::path(image.name).stem().string();
    f.K = camera.intrinsics.K();
    f.R = camera.pose.R;
    f.t = camera.pose.t;
    f.P = camera.ProjectionMatrix();
    frames.push_back(std::move(f));
  }
  if (target.kind == PoseSource::Kind::kPar)
    WriteMiddleburyPar(frames, target.path);
  else
    WriteProjMatrixDir(frames, target.path);
}

}  // namespace v2m::io
