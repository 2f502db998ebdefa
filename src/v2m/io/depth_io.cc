#include "v2m/io/depth_io.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/io/read_file.h"
#include "v2m/io/image_io.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string_view>

namespace v2m::io {
namespace {

namespace fs = std::filesystem;

// Large enough for any real map, small enough that sizes cannot overflow.
constexpr std::int64_t kMaxSide = 1 << 20;
constexpr int kMaxChannels = 64;

enum class Kind { kPfm, kColmap };

Kind KindOf(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pfm") return Kind::kPfm;
  if (ext == ".bin") return Kind::kColmap;
  throw InvalidArgument(path.string() + ": unknown float map extension '" + path.extension().string() +
                        "' (expected .pfm or .bin)");
}

// Walks a header byte by byte; every failure names the offset.
class Cursor {
 public:
  Cursor(const std::string& file, std::string_view data) : file_(file), data_(data) {}

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }
  [[noreturn]] void Fail(const std::string& what) const { throw FormatError::AtOffset(file_, pos_, what); }

  bool AtSpace() const { return pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_])); }
  void SkipSpace() {
    while (AtSpace()) ++pos_;
  }
  void Expect(char c, const char* what) {
    if (pos_ >= data_.size() || data_[pos_] != c) Fail(std::string("expected ") + what);
    ++pos_;
  }
  // A decimal integer in [lo, hi] written with at most 9 digits.
  std::int64_t Integer(std::int64_t lo, std::int64_t hi, const char* what) {
    std::size_t start = pos_;
    while (pos_ < data_.size() && pos_ - start < 10 && data_[pos_] >= '0' && data_[pos_] <= '9') ++pos_;
    std::int64_t v = -1;
    if (pos_ > start && pos_ - start <= 9) std::from_chars(data_.data() + start, data_.data() + pos_, v);
    if (v < lo || v > hi) {
      pos_ = start;
      Fail(std::string("expected ") + what + " between " + std::to_string(lo) + " and " + std::to_string(hi));
    }
    return v;
  }
  double Real(const char* what) {
    std::size_t start = pos_;
    while (pos_ < data_.size() && pos_ - start < 64 && !AtSpace()) ++pos_;
    double v = 0;
    auto [end, ec] = std::from_chars(data_.data() + start, data_.data() + pos_, v);
    if (pos_ == start || ec != std::errc() || end != data_.data() + pos_) {
      pos_ = start;
      Fail(std::string("expected ") + what);
    }
    return v;
  }
  const char* here() const { return data_.data() + pos_; }

 private:
  const std::string& file_;
  std::string_view data_;
  std::size_t pos_ = 0;
};

void CheckDataSize(const Cursor& c, std::int64_t width, std::int64_t height, int channels) {
  const std::uint64_t need = static_cast<std::uint64_t>(width) * height * channels * sizeof(float);
  if (c.remaining() != need)
    c.Fail("expected " + std::to_string(need) + " bytes of float data for " + std::to_string(width) + "x" +
           std::to_string(height) + "x" + std::to_string(channels) + ", found " + std::to_string(c.remaining()) +
           (c.remaining() < need ? " (truncated)" : ""));
}

float LoadFloat(const char* p, bool swap) {
  unsigned char b[4];
  std::memcpy(b, p, 4);
  if (swap) std::reverse(b, b + 4);
  float v;
  std::memcpy(&v, b, 4);
  return v;
}

cv::Mat ParsePfm(const std::string& file, std::string_view data) {
  Cursor c(file, data);
  c.Expect('P', "PFM magic 'Pf' or 'PF'");
  if (c.pos() >= data.size() || (data[1] != 'f' && data[1] != 'F')) c.Fail("expected PFM magic 'Pf' or 'PF'");
  const int channels = data[1] == 'F' ? 3 : 1;
  c.Expect(data[1], "PFM magic");
  if (!c.AtSpace()) c.Fail("expected white space after the PFM magic");
  c.SkipSpace();
  const std::int64_t width = c.Integer(1, kMaxSide, "the PFM width");
  c.SkipSpace();
  const std::int64_t height = c.Integer(1, kMaxSide, "the PFM height");
  c.SkipSpace();
  const double scale = c.Real("the PFM scale (a non-zero number)");
  if (!std::isfinite(scale) || scale == 0) c.Fail("the PFM scale must be a finite non-zero number");
  if (!c.AtSpace()) c.Fail("expected one white-space character after the PFM scale");
  c.Expect(*c.here(), "white space");  // exactly one: the data may start with a byte that looks like space
  CheckDataSize(c, width, height, channels);
  const bool big_endian = scale > 0;
  const bool swap = big_endian != (std::endian::native == std::endian::big);
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), CV_32FC(channels));
  const char* p = c.here();
  for (int r = static_cast<int>(height) - 1; r >= 0; --r) {  // stored bottom row first
    float* row = image.ptr<float>(r);
    for (std::int64_t i = 0; i < width * channels; ++i, p += 4) row[i] = LoadFloat(p, swap);
  }
  return image;
}

cv::Mat ParseColmap(const std::string& file, std::string_view data) {
  Cursor c(file, data);
  const std::int64_t width = c.Integer(1, kMaxSide, "the width of a COLMAP float map 'W&H&C&'");
  c.Expect('&', "'&' after the width (COLMAP header 'W&H&C&')");
  const std::int64_t height = c.Integer(1, kMaxSide, "the height");
  c.Expect('&', "'&' after the height (COLMAP header 'W&H&C&')");
  const int channels = static_cast<int>(c.Integer(1, kMaxChannels, "the channel count"));
  c.Expect('&', "'&' after the channel count (COLMAP header 'W&H&C&')");
  CheckDataSize(c, width, height, channels);
  const bool swap = std::endian::native == std::endian::big;
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), CV_32FC(channels));
  const char* p = c.here();
  for (int ch = 0; ch < channels; ++ch) {  // channel-planar on disk, interleaved in cv::Mat
    for (int r = 0; r < image.rows; ++r) {
      float* row = image.ptr<float>(r);
      for (int x = 0; x < image.cols; ++x, p += 4) row[x * channels + ch] = LoadFloat(p, swap);
    }
  }
  return image;
}

void PutFloat(std::string& out, float v, bool swap) {
  unsigned char b[4];
  std::memcpy(b, &v, 4);
  if (swap) std::reverse(b, b + 4);
  out.append(reinterpret_cast<const char*>(b), 4);
}

std::string EncodePfm(const cv::Mat& image) {
  const bool native_big = std::endian::native == std::endian::big;
  std::string out = std::string(image.channels() == 3 ? "PF" : "Pf") + "\n" + std::to_string(image.cols) + " " +
                    std::to_string(image.rows) + "\n" + (native_big ? "1" : "-1") + "\n";
  out.reserve(out.size() + image.total() * image.channels() * 4);
  for (int r = image.rows - 1; r >= 0; --r) {
    const float* row = image.ptr<float>(r);
    for (int i = 0; i < image.cols * image.channels(); ++i) PutFloat(out, row[i], false);
  }
  return out;
}

std::string EncodeColmap(const cv::Mat& image) {
  const int channels = image.channels();
  std::string out = std::to_string(image.cols) + "&" + std::to_string(image.rows) + "&" + std::to_string(channels) + "&";
  out.reserve(out.size() + image.total() * channels * 4);
  const bool swap = std::endian::native == std::endian::big;
  for (int ch = 0; ch < channels; ++ch)
    for (int r = 0; r < image.rows; ++r)
      for (int x = 0; x < image.cols; ++x) PutFloat(out, image.ptr<float>(r)[x * channels + ch], swap);
  return out;
}

// A read-only cv::Mat view of a map stored in a DepthMap.
cv::Mat View(const std::vector<float>& values, int width, int height) {
  return cv::Mat(height, width, CV_32F, const_cast<float*>(values.data()));
}

cv::Mat ReadOneChannel(const fs::path& path, const char* what) {
  cv::Mat image = ReadFloatImage(path);
  if (image.channels() != 1)
    throw FormatError::AtOffset(path.string(), 0, std::string("a ") + what + " map has one channel, this file has " +
                                                      std::to_string(image.channels()) +
                                                      (image.channels() == 3 ? " (colour PFM 'PF'; expected 'Pf')" : ""));
  return image;
}

void CopyFinite(const cv::Mat& image, std::vector<float>& out) {
  out.resize(image.total());
  for (int r = 0; r < image.rows; ++r) {
    const float* row = image.ptr<float>(r);
    for (int x = 0; x < image.cols; ++x) out[static_cast<std::size_t>(r) * image.cols + x] = std::isfinite(row[x]) ? row[x] : 0.f;
  }
}

// Inverse depth scaled to 0..255 between its 2nd and 98th percentiles.
cv::Mat InverseDepthBytes(const DepthMap& depth, cv::Mat& valid) {
  std::vector<float> inv;
  valid = cv::Mat(depth.height(), depth.width(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < depth.height(); ++y)
    for (int x = 0; x < depth.width(); ++x)
      if (float d = depth.at(x, y); d > 0 && std::isfinite(d)) {
        inv.push_back(1.f / d);
        valid.at<std::uint8_t>(y, x) = 255;
      }
  cv::Mat bytes(depth.height(), depth.width(), CV_8U, cv::Scalar(0));
  if (inv.empty()) return bytes;
  auto percentile = [&inv](double q) {
    std::vector<float> copy = inv;
    auto nth = copy.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(copy.size() - 1));
    std::nth_element(copy.begin(), nth, copy.end());
    return *nth;
  };
  const float lo = percentile(0.02), hi = percentile(0.98);
  for (int y = 0; y < depth.height(); ++y)
    for (int x = 0; x < depth.width(); ++x) {
      if (!valid.at<std::uint8_t>(y, x)) continue;
      const float t = hi > lo ? std::clamp((1.f / depth.at(x, y) - lo) / (hi - lo), 0.f, 1.f) : 0.5f;
      bytes.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(255.f * t));
    }
  return bytes;
}

void CheckNotEmpty(const fs::path& path, const DepthMap& depth) {
  if (depth.empty()) throw InvalidArgument("cannot write " + path.string() + ": the depth map is empty");
}

}  // namespace

cv::Mat ReadFloatImage(const fs::path& path) {
  const Kind kind = KindOf(path);
  const std::string data = ReadWholeFile(path, "float map");
  return kind == Kind::kPfm ? ParsePfm(path.string(), data) : ParseColmap(path.string(), data);
}

void WriteFloatImage(const fs::path& path, const cv::Mat& image) {
  const Kind kind = KindOf(path);
  if (image.empty() || image.depth() != CV_32F)
    throw InvalidArgument("cannot write " + path.string() + ": expected a non-empty float (CV_32F) image");
  if (kind == Kind::kPfm && image.channels() != 1 && image.channels() != 3)
    throw InvalidArgument("cannot write " + path.string() + ": PFM holds 1 or 3 channels, not " +
                          std::to_string(image.channels()));
  const std::string bytes = kind == Kind::kPfm ? EncodePfm(image) : EncodeColmap(image);
  WriteFileAtomically(path, [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

fs::path FindDepthMap(const fs::path& dir, const std::string& stem) {
  for (const char* ext : {".depth.bin", ".pfm", ".bin"})
    if (fs::exists(dir / (stem + ext))) return dir / (stem + ext);
  return {};
}

DepthMap ReadDepthMap(const fs::path& path) {
  const cv::Mat image = ReadOneChannel(path, "depth");
  DepthMap depth(image.cols, image.rows);
  CopyFinite(image, depth.depth());
  return depth;
}

void WriteDepthMap(const fs::path& path, const DepthMap& depth) {
  CheckNotEmpty(path, depth);
  WriteFloatImage(path, View(depth.depth(), depth.width(), depth.height()));
}

void WriteConfidenceMap(const fs::path& path, const DepthMap& depth) {
  CheckNotEmpty(path, depth);
  if (!depth.has_confidence()) throw InvalidArgument("cannot write " + path.string() + ": the depth map has no confidence");
  WriteFloatImage(path, View(depth.confidence(), depth.width(), depth.height()));
}

void ReadConfidenceInto(const fs::path& path, DepthMap& depth) {
  const cv::Mat image = ReadOneChannel(path, "confidence");
  if (image.cols != depth.width() || image.rows != depth.height())
    throw FormatError::AtOffset(path.string(), 0, "confidence map is " + std::to_string(image.cols) + "x" +
                                                      std::to_string(image.rows) + " but its depth map is " +
                                                      std::to_string(depth.width()) + "x" + std::to_string(depth.height()));
  CopyFinite(image, depth.confidence());
}

void WriteDepthPreview(const fs::path& path, const DepthMap& depth) {
  CheckNotEmpty(path, depth);
  cv::Mat valid, colour;
  const cv::Mat bytes = InverseDepthBytes(depth, valid);
  cv::applyColorMap(bytes, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar::all(0), valid == 0);
  WriteImage(path, colour);
}

}  // namespace v2m::io
