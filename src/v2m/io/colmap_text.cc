// COLMAP's text sparse model: cameras.txt, images.txt, points3D.txt.
#include "v2m/io/colmap.h"
#include "v2m/io/read_file.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>
#include <type_traits>

namespace v2m::io {

namespace fs = std::filesystem;
using namespace colmap_internal;

namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

// A token quoted for an error message: short, and without bytes that would
// garble a terminal (the input may be binary garbage).
std::string Quote(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (char c : token.substr(0, kMax)) {
    out += (static_cast<unsigned char>(c) >= 0x20 && c != 0x7f) ? c : '?';
  }
  return out + (token.size() > kMax ? "...'" : "'");
}

// The lines of a file, numbered from 1.
class Lines {
 public:
  explicit Lines(std::string_view text) : rest_(text) {}

  // The next line (without its '\n'); false at the end of the file.
  bool Next(std::string_view* line) {
    if (rest_.empty()) return false;
    const std::size_t end = rest_.find('\n');
    *line = rest_.substr(0, end);
    rest_.remove_prefix(end == std::string_view::npos ? rest_.size() : end + 1);
    ++number_;
    return true;
  }

  // The next line that is neither blank nor a '#' comment.
  bool NextData(std::string_view* line) {
    while (Next(line)) {
      const std::string_view trimmed = Trim(*line);
      if (!trimmed.empty() && trimmed.front() != '#') return true;
    }
    return false;
  }

  std::int64_t number() const { return number_; }

 private:
  std::string_view rest_;
  std::int64_t number_ = 0;
};

// Parses the blank-separated fields of one line; every failure names the
// file, the line and the expected field.
class LineParser {
 public:
  LineParser(const std::string& file, std::int64_t line, std::string_view text)
      : file_(file), line_(line), rest_(text) {}

  [[noreturn]] void Fail(const std::string& what) const {
    throw FormatError::AtLine(file_, line_, what);
  }

  bool AtEnd() {
    rest_ = Trim(rest_);
    return rest_.empty();
  }

  std::string_view Token(const char* what) {
    if (AtEnd()) Fail(std::string("expected ") + what + ", found the end of the line");
    std::size_t end = 0;
    while (end < rest_.size() && !IsBlank(rest_[end])) ++end;
    std::string_view token = rest_.substr(0, end);
    rest_.remove_prefix(end);
    return token;
  }

  // The remainder of the line, without surrounding blanks.
  std::string_view Rest() { return Trim(rest_); }

  template <typename T>
  T Integer(const char* what) {
    return ParseInteger<T>(Token(what), what);
  }

  double Double(const char* what) {
    const std::string_view token = Token(what);
    double value = 0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value)) {
      Fail(std::string("expected ") + what + " (a finite number), got " + Quote(token));
    }
    return value;
  }

  // COLMAP writes -1 for "no 3D point".
  std::uint64_t Point3DIdOrNone(const char* what) {
    const std::string_view token = Token(what);
    return token == "-1" ? kInvalidPoint3DId : ParseInteger<std::uint64_t>(token, what);
  }

 private:
  template <typename T>
  T ParseInteger(std::string_view token, const char* what) const {
    T value{};
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size()) {
      Fail(std::string("expected ") + what + " (an integer in [" +
           std::to_string(+std::numeric_limits<T>::min()) + ", " +
           std::to_string(+std::numeric_limits<T>::max()) + "]), got " + Quote(token));
    }
    return value;
  }

  const std::string& file_;
  std::int64_t line_;
  std::string_view rest_;
};

// ---- reading ------------------------------------------------------------

void ParseCameraLine(LineParser& p, SparseModel* model) {
  SparseCamera camera;
  camera.id = p.Integer<std::uint32_t>("CAMERA_ID");
  const std::string name(p.Token("MODEL"));
  if (!CameraModelFromName(name, &camera.model)) {
    p.Fail("unknown camera model " + Quote(name) +
           " (expected SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV or FULL_OPENCV)");
  }
  const auto width = p.Integer<std::int64_t>("WIDTH");
  const auto height = p.Integer<std::int64_t>("HEIGHT");
  std::vector<double> params;
  while (!p.AtEnd()) params.push_back(p.Double("PARAMS[]"));
  const std::string error =
      IntrinsicsFromColmapParams(camera.model, params, width, height, &camera.intrinsics);
  if (!error.empty()) p.Fail(error);
  if (!model->cameras.emplace(camera.id, camera).second) {
    p.Fail("duplicate CAMERA_ID " + std::to_string(camera.id));
  }
}

void ParseImageHeader(LineParser& p, SparseImage* image) {
  image->id = p.Integer<std::uint32_t>("IMAGE_ID");
  for (int i = 0; i < 4; ++i) image->qvec[i] = p.Double("QW QX QY QZ");
  for (int i = 0; i < 3; ++i) image->tvec[i] = p.Double("TX TY TZ");
  image->camera_id = p.Integer<std::uint32_t>("CAMERA_ID");
  image->name = std::string(p.Rest());
  if (image->name.empty()) p.Fail("expected NAME after CAMERA_ID");
}

void ParseImagePoints(LineParser& p, SparseImage* image) {
  while (!p.AtEnd()) {
    const double x = p.Double("X of a 2D point");
    const double y = p.Double("Y of a 2D point");
    image->point3d_ids.push_back(p.Point3DIdOrNone("POINT3D_ID of a 2D point (or -1)"));
    image->points2d.emplace_back(x - kPixelOffset, y - kPixelOffset);
  }
}

void ParsePointLine(LineParser& p, SparseModel* model) {
  SparsePoint point;
  point.id = p.Integer<std::uint64_t>("POINT3D_ID");
  if (point.id == kInvalidPoint3DId) p.Fail("POINT3D_ID 2^64-1 is reserved for 'none'");
  for (int i = 0; i < 3; ++i) point.xyz[i] = p.Double("X Y Z");
  for (int i = 0; i < 3; ++i) point.color[i] = p.Integer<std::uint8_t>("R G B");
  point.error = p.Double("ERROR");
  while (!p.AtEnd()) {
    TrackElement element;
    element.image_id = p.Integer<std::uint32_t>("IMAGE_ID of a track element");
    element.point2d_idx = p.Integer<std::uint32_t>("POINT2D_IDX of a track element");
    point.track.push_back(element);
  }
  const std::uint64_t id = point.id;
  if (!model->points.emplace(id, std::move(point)).second) {
    p.Fail("duplicate POINT3D_ID " + std::to_string(id));
  }
}

// Files with one record per data line: cameras.txt and points3D.txt.
void ReadLineRecords(const fs::path& path, void (*parse)(LineParser&, SparseModel*),
                     SparseModel* model) {
  const std::string text = ReadWholeFile(path, "COLMAP file"), file = path.string();
  Lines lines(text);
  std::string_view line;
  while (lines.NextData(&line)) {
    LineParser p(file, lines.number(), line);
    parse(p, model);
  }
}

void ReadImagesText(const fs::path& path, SparseModel* model) {
  const std::string text = ReadWholeFile(path, "COLMAP file"), file = path.string();
  Lines lines(text);
  std::string_view line;
  while (lines.NextData(&line)) {
    const std::int64_t header_line = lines.number();
    SparseImage image;
    LineParser header(file, header_line, line);
    ParseImageHeader(header, &image);
    // The points line always follows, even when empty; like COLMAP, a
    // missing last line at the end of the file means no points.
    if (lines.Next(&line)) {
      LineParser points(file, lines.number(), line);
      ParseImagePoints(points, &image);
    }
    const std::uint32_t id = image.id;
    if (!model->images.emplace(id, std::move(image)).second) {
      header.Fail("duplicate IMAGE_ID " + std::to_string(id));
    }
  }
}

// ---- writing ------------------------------------------------------------

// Appends numbers in their shortest exact form, separated by single spaces.
class TextLine {
 public:
  explicit TextLine(std::string* out) : out_(*out) {}

  template <typename T>
    requires std::is_arithmetic_v<T>
  TextLine& operator<<(T value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    Separate();
    out_.append(buffer, result.ptr);
    return *this;
  }
  TextLine& operator<<(std::string_view text) {
    Separate();
    out_ += text;
    return *this;
  }
  TextLine& operator<<(const char* text) { return *this << std::string_view(text); }
  void End() { out_ += '\n'; }

 private:
  void Separate() {
    if (!first_) out_ += ' ';
    first_ = false;
  }
  std::string& out_;
  bool first_ = true;
};

std::string Number(double value) {
  std::string out;
  TextLine(&out) << value;
  return out;
}

std::string CamerasText(const SparseModel& model) {
  std::string out =
      "# Camera list with one line of data per camera:\n"
      "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      "# Number of cameras: " + std::to_string(model.cameras.size()) + "\n";
  for (const auto& [id, camera] : model.cameras) {
    TextLine line(&out);
    line << id << CameraModelName(camera.model) << camera.intrinsics.width
         << camera.intrinsics.height;
    for (double p : ColmapParams(camera)) line << p;
    line.End();
  }
  return out;
}

void AppendImage(const SparseImage& image, std::string* out) {
  TextLine header(out);
  header << image.id;
  for (int i = 0; i < 4; ++i) header << image.qvec[i];
  for (int i = 0; i < 3; ++i) header << image.tvec[i];
  header << image.camera_id << image.name;
  header.End();
  TextLine points(out);
  for (std::size_t i = 0; i < image.points2d.size(); ++i) {
    points << image.points2d[i].x() + kPixelOffset << image.points2d[i].y() + kPixelOffset;
    if (image.point3d_ids[i] == kInvalidPoint3DId) {
      points << -1;
    } else {
      points << image.point3d_ids[i];
    }
  }
  points.End();
}

std::string ImagesText(const SparseModel& model) {
  std::string out =
      "# Image list with two lines of data per image:\n"
      "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      "# Number of images: " + std::to_string(model.images.size()) +
      ", mean observations per image: " + Number(model.MeanObservationsPerImage()) + "\n";
  for (const auto& [id, image] : model.images) AppendImage(image, &out);
  return out;
}

std::string PointsText(const SparseModel& model) {
  std::string out =
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      "# Number of points: " + std::to_string(model.points.size()) +
      ", mean track length: " + Number(model.MeanTrackLength()) + "\n";
  for (const auto& [id, point] : model.points) {
    TextLine line(&out);
    line << id << point.xyz.x() << point.xyz.y() << point.xyz.z();
    // Widened so that to_chars writes numbers, not characters.
    for (int i = 0; i < 3; ++i) line << static_cast<int>(point.color[i]);
    line << point.error;
    for (const TrackElement& element : point.track) line << element.image_id << element.point2d_idx;
    line.End();
  }
  return out;
}

void WriteText(const fs::path& path, const std::string& content) {
  WriteFileAtomically(path, [&](std::ostream& out) { out.write(content.data(), content.size()); });
}

}  // namespace

SparseModel ReadColmapText(const fs::path& dir) {
  SparseModel model;
  ReadLineRecords(dir / (std::string(kCamerasName) + ".txt"), ParseCameraLine, &model);
  ReadImagesText(dir / (std::string(kImagesName) + ".txt"), &model);
  ReadLineRecords(dir / (std::string(kPointsName) + ".txt"), ParsePointLine, &model);
  AcceptRoundedModel(&model, dir, dir / (std::string(kImagesName) + ".txt"));
  model.Validate(dir.string());
  return model;
}

namespace colmap_internal {

void WriteColmapText(const SparseModel& model, const fs::path& dir) {
  WriteText(dir / (std::string(kCamerasName) + ".txt"), CamerasText(model));
  WriteText(dir / (std::string(kImagesName) + ".txt"), ImagesText(model));
  WriteText(dir / (std::string(kPointsName) + ".txt"), PointsText(model));
}

}  // namespace colmap_internal
}  // namespace v2m::io
