// COLMAP's binary sparse model (cameras.bin, images.bin, points3D.bin) as
// COLMAP 3.8 writes it: little-endian, no padding.
#include "v2m/io/colmap.h"
#include "v2m/io/read_file.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace v2m::io {

namespace fs = std::filesystem;
using namespace colmap_internal;

namespace {

// Smallest record sizes, to reject counts the remaining bytes cannot hold
// before allocating anything for them.
constexpr std::size_t kMinCameraBytes = 4 + 4 + 8 + 8 + 3 * 8;  // SIMPLE_PINHOLE
constexpr std::size_t kMinImageBytes = 4 + 7 * 8 + 4 + 2 + 8;   // 1-char name + NUL
constexpr std::size_t kPoint2DBytes = 8 + 8 + 8;
constexpr std::size_t kMinPointBytes = 8 + 3 * 8 + 3 + 8 + 8;
constexpr std::size_t kTrackElementBytes = 4 + 4;

// Reads little-endian values from a file's bytes; every read first checks
// that enough bytes remain, so truncated or garbage input throws instead of
// reading past the end.
class BinaryReader {
 public:
  BinaryReader(std::string bytes, std::string file)
      : bytes_(std::move(bytes)), file_(std::move(file)) {}

  std::size_t offset() const { return offset_; }
  std::size_t remaining() const { return bytes_.size() - offset_; }

  [[noreturn]] void Fail(std::size_t offset, const std::string& what) const {
    throw FormatError::AtOffset(file_, static_cast<std::int64_t>(offset), what);
  }

  std::uint64_t Unsigned(std::size_t size, const char* what) {
    Need(size, what);
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < size; ++i) {
      const auto byte = static_cast<unsigned char>(bytes_[offset_ + i]);
      value |= static_cast<std::uint64_t>(byte) << (8 * i);
    }
    offset_ += size;
    return value;
  }
  std::uint8_t U8(const char* what) { return static_cast<std::uint8_t>(Unsigned(1, what)); }
  std::uint32_t U32(const char* what) { return static_cast<std::uint32_t>(Unsigned(4, what)); }
  std::int32_t I32(const char* what) {
    return std::bit_cast<std::int32_t>(static_cast<std::uint32_t>(Unsigned(4, what)));
  }
  std::uint64_t U64(const char* what) { return Unsigned(8, what); }

  double F64(const char* what) {
    const std::size_t at = offset_;
    const double value = std::bit_cast<double>(Unsigned(8, what));
    if (!std::isfinite(value)) Fail(at, std::string("expected ") + what + " to be finite");
    return value;
  }

  // A count of records of at least `min_record_bytes` each that must fit in
  // the rest of the file.
  std::uint64_t Count(std::size_t min_record_bytes, const char* what) {
    const std::size_t at = offset_;
    const std::uint64_t count = U64(what);
    if (count > remaining() / min_record_bytes) {
      Fail(at, std::string(what) + " " + std::to_string(count) + " exceeds what the remaining " +
                   std::to_string(remaining()) + " bytes can hold");
    }
    return count;
  }

  // A NUL-terminated, non-empty string.
  std::string CString(const char* what) {
    const std::size_t end = bytes_.find('\0', offset_);
    if (end == std::string::npos) {
      Fail(offset_, std::string("expected ") + what + " ending in NUL");
    }
    if (end == offset_) Fail(offset_, std::string("expected a non-empty ") + what);
    std::string value = bytes_.substr(offset_, end - offset_);
    offset_ = end + 1;
    return value;
  }

  void ExpectEnd() const {
    if (remaining() != 0) {
      Fail(offset_, "expected the end of the file, " + std::to_string(remaining()) +
                        " more bytes follow");
    }
  }

 private:
  void Need(std::size_t size, const char* what) const {
    if (remaining() < size) {
      Fail(offset_, std::string("file truncated: expected ") + what + " (" +
                        std::to_string(size) + " bytes), " + std::to_string(remaining()) +
                        " left");
    }
  }

  std::string bytes_;
  std::string file_;
  std::size_t offset_ = 0;
};

BinaryReader OpenBinary(const fs::path& path) {
  return BinaryReader(ReadWholeFile(path, "COLMAP file"), path.string());
}

// ---- reading ------------------------------------------------------------

void ReadCamera(BinaryReader& in, SparseModel* model) {
  const std::size_t start = in.offset();
  SparseCamera camera;
  camera.id = in.U32("camera_id");
  const std::size_t model_at = in.offset();
  const std::int32_t model_id = in.I32("model_id");
  if (!CameraModelFromId(model_id, &camera.model)) {
    in.Fail(model_at, "unknown camera model id " + std::to_string(model_id) +
                          " (expected 0-4 or 6: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, "
                          "OPENCV, FULL_OPENCV)");
  }
  const std::size_t size_at = in.offset();
  const std::uint64_t width = in.U64("width"), height = in.U64("height");
  std::vector<double> params(CameraModelParamCount(camera.model));
  for (double& p : params) p = in.F64("camera parameter");
  // Sizes beyond int64 are as invalid as beyond int; clamp so they stay positive.
  auto clamp = [](std::uint64_t v) {
    return static_cast<std::int64_t>(std::min<std::uint64_t>(v, INT64_MAX));
  };
  const std::string error = IntrinsicsFromColmapParams(camera.model, params, clamp(width),
                                                       clamp(height), &camera.intrinsics);
  if (!error.empty()) in.Fail(size_at, "camera " + std::to_string(camera.id) + ": " + error);
  if (!model->cameras.emplace(camera.id, camera).second) {
    in.Fail(start, "duplicate camera_id " + std::to_string(camera.id));
  }
}

void ReadImage(BinaryReader& in, SparseModel* model) {
  const std::size_t start = in.offset();
  SparseImage image;
  image.id = in.U32("image_id");
  for (int i = 0; i < 4; ++i) image.qvec[i] = in.F64("qvec");
  for (int i = 0; i < 3; ++i) image.tvec[i] = in.F64("tvec");
  image.camera_id = in.U32("camera_id");
  image.name = in.CString("image name");
  const std::uint64_t count = in.Count(kPoint2DBytes, "num_points2D");
  image.points2d.reserve(count);
  image.point3d_ids.reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    const double x = in.F64("point2D x");
    const double y = in.F64("point2D y");
    image.points2d.emplace_back(x - kPixelOffset, y - kPixelOffset);
    image.point3d_ids.push_back(in.U64("point3D_id"));
  }
  const std::uint32_t id = image.id;
  if (!model->images.emplace(id, std::move(image)).second) {
    in.Fail(start, "duplicate image_id " + std::to_string(id));
  }
}

void ReadPoint(BinaryReader& in, SparseModel* model) {
  const std::size_t start = in.offset();
  SparsePoint point;
  point.id = in.U64("point3D_id");
  if (point.id == kInvalidPoint3DId) in.Fail(start, "point3D_id 2^64-1 is reserved for 'none'");
  for (int i = 0; i < 3; ++i) point.xyz[i] = in.F64("xyz");
  for (int i = 0; i < 3; ++i) point.color[i] = in.U8("rgb");
  point.error = in.F64("error");
  const std::uint64_t length = in.Count(kTrackElementBytes, "track_length");
  point.track.reserve(length);
  for (std::uint64_t i = 0; i < length; ++i) {
    TrackElement element;
    element.image_id = in.U32("track image_id");
    element.point2d_idx = in.U32("track point2D_idx");
    point.track.push_back(element);
  }
  const std::uint64_t id = point.id;
  if (!model->points.emplace(id, std::move(point)).second) {
    in.Fail(start, "duplicate point3D_id " + std::to_string(id));
  }
}

// Reads a file that is a count followed by that many records.
void ReadRecords(const fs::path& path, std::size_t min_record_bytes, const char* count_name,
                 void (*read_record)(BinaryReader&, SparseModel*), SparseModel* model) {
  BinaryReader in = OpenBinary(path);
  const std::uint64_t count = in.Count(min_record_bytes, count_name);
  for (std::uint64_t i = 0; i < count; ++i) read_record(in, model);
  in.ExpectEnd();
}

// ---- writing ------------------------------------------------------------

class BinaryWriter {
 public:
  void Unsigned(std::uint64_t value, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) bytes_ += static_cast<char>((value >> (8 * i)) & 0xff);
  }
  void U8(std::uint8_t value) { Unsigned(value, 1); }
  void U32(std::uint32_t value) { Unsigned(value, 4); }
  void I32(std::int32_t value) { Unsigned(std::bit_cast<std::uint32_t>(value), 4); }
  void U64(std::uint64_t value) { Unsigned(value, 8); }
  void F64(double value) { Unsigned(std::bit_cast<std::uint64_t>(value), 8); }
  void CString(const std::string& value) { bytes_.append(value.c_str(), value.size() + 1); }

  void WriteTo(const fs::path& path) const {
    WriteFileAtomically(path, [&](std::ostream& out) { out.write(bytes_.data(), bytes_.size()); });
  }

 private:
  std::string bytes_;
};

void WriteCameras(const SparseModel& model, const fs::path& path) {
  BinaryWriter out;
  out.U64(model.cameras.size());
  for (const auto& [id, camera] : model.cameras) {
    out.U32(id);
    out.I32(static_cast<std::int32_t>(camera.model));
    out.U64(static_cast<std::uint64_t>(camera.intrinsics.width));
    out.U64(static_cast<std::uint64_t>(camera.intrinsics.height));
    for (double p : ColmapParams(camera)) out.F64(p);
  }
  out.WriteTo(path);
}

void WriteImages(const SparseModel& model, const fs::path& path) {
  BinaryWriter out;
  out.U64(model.images.size());
  for (const auto& [id, image] : model.images) {
    out.U32(id);
    for (int i = 0; i < 4; ++i) out.F64(image.qvec[i]);
    for (int i = 0; i < 3; ++i) out.F64(image.tvec[i]);
    out.U32(image.camera_id);
    out.CString(image.name);
    out.U64(image.points2d.size());
    for (std::size_t i = 0; i < image.points2d.size(); ++i) {
      out.F64(image.points2d[i].x() + kPixelOffset);
      out.F64(image.points2d[i].y() + kPixelOffset);
      out.U64(image.point3d_ids[i]);
    }
  }
  out.WriteTo(path);
}

void WritePoints(const SparseModel& model, const fs::path& path) {
  BinaryWriter out;
  out.U64(model.points.size());
  for (const auto& [id, point] : model.points) {
    out.U64(id);
    for (int i = 0; i < 3; ++i) out.F64(point.xyz[i]);
    for (int i = 0; i < 3; ++i) out.U8(point.color[i]);
    out.F64(point.error);
    out.U64(point.track.size());
    for (const TrackElement& element : point.track) {
      out.U32(element.image_id);
      out.U32(element.point2d_idx);
    }
  }
  out.WriteTo(path);
}

fs::path BinPath(const fs::path& dir, const char* stem) {
  return dir / (std::string(stem) + ".bin");
}

}  // namespace

SparseModel ReadColmapBinary(const fs::path& dir) {
  SparseModel model;
  ReadRecords(BinPath(dir, kCamerasName), kMinCameraBytes, "num_cameras", ReadCamera, &model);
  ReadRecords(BinPath(dir, kImagesName), kMinImageBytes, "num_images", ReadImage, &model);
  ReadRecords(BinPath(dir, kPointsName), kMinPointBytes, "num_points3D", ReadPoint, &model);
  AcceptRoundedModel(&model, dir, BinPath(dir, kImagesName));
  model.Validate(dir.string());
  return model;
}

namespace colmap_internal {

void WriteColmapBinary(const SparseModel& model, const fs::path& dir) {
  WriteCameras(model, BinPath(dir, kCamerasName));
  WriteImages(model, BinPath(dir, kImagesName));
  WritePoints(model, BinPath(dir, kPointsName));
}

}  // namespace colmap_internal
}  // namespace v2m::io
