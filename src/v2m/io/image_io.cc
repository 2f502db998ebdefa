#include "v2m/io/image_io.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <string_view>

namespace v2m::io {
namespace {

namespace fs = std::filesystem;

// IoError unless `path` is a regular file we may open; `kind` names it ("image").
void CheckReadable(const fs::path& path, const char* kind) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError("cannot open " + std::string(kind) + " " + path.string() + ": no such file");
  if (fs::is_directory(path, ec))
    throw IoError("cannot open " + std::string(kind) + " " + path.string() + ": it is a folder, expected a file");
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw IoError("cannot open " + std::string(kind) + " " + path.string() + " for reading");
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool IsImageExtension(const fs::path& path) {
  static constexpr std::array<std::string_view, 8> kExtensions = {".png", ".jpg", ".jpeg", ".tif",
                                                                  ".tiff", ".bmp", ".ppm", ".pgm"};
  const std::string ext = Lower(path.extension().string());
  return std::find(kExtensions.begin(), kExtensions.end(), ext) != kExtensions.end();
}

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Compares the digit runs a[i..) and b[j..) by value; advances i and j.
int CompareNumbers(const std::string& a, std::size_t& i, const std::string& b, std::size_t& j) {
  while (i < a.size() && a[i] == '0' && i + 1 < a.size() && IsDigit(a[i + 1])) ++i;  // leading zeros
  while (j < b.size() && b[j] == '0' && j + 1 < b.size() && IsDigit(b[j + 1])) ++j;
  std::size_t ei = i, ej = j;
  while (ei < a.size() && IsDigit(a[ei])) ++ei;
  while (ej < b.size() && IsDigit(b[ej])) ++ej;
  int result = 0;
  if (ei - i != ej - j) result = ei - i < ej - j ? -1 : 1;
  else result = a.compare(i, ei - i, b, j, ej - j);
  i = ei;
  j = ej;
  return result < 0 ? -1 : (result > 0 ? 1 : 0);
}

cv::VideoCapture OpenVideo(const fs::path& path) {
  CheckReadable(path, "video");
  cv::VideoCapture capture;
  // FFmpeg reads nearly everything; OpenCV's own MJPEG reader is the fallback
  // when FFmpeg is absent. CAP_ANY would also try GStreamer (slow, noisy) and
  // image sequences, which are not what a "video" argument means.
  for (cv::VideoCaptureAPIs api : {cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG}) {
    if (!cv::videoio_registry::hasBackend(api)) continue;
    try {
      if (capture.open(path.string(), api)) break;
    } catch (const cv::Exception& e) {
      throw FormatError(path.string() + ": cannot open as a video: " + e.what());
    }
  }
  if (!capture.isOpened())
    throw FormatError(path.string() + ": cannot open as a video (unknown container or codec, or corrupt file)");
  return capture;
}

// Frames reach the sink as 8-bit BGR whatever the decoder produced.
const cv::Mat& AsBgr(const cv::Mat& frame, cv::Mat& scratch) {
  if (frame.type() == CV_8UC3) return frame;
  cv::Mat eight = frame;
  if (frame.depth() != CV_8U) frame.convertTo(eight, CV_8U, frame.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  if (eight.channels() == 1) cv::cvtColor(eight, scratch, cv::COLOR_GRAY2BGR);
  else if (eight.channels() == 4) cv::cvtColor(eight, scratch, cv::COLOR_BGRA2BGR);
  else scratch = eight;
  return scratch;
}

}  // namespace

cv::Mat ReadImage(const fs::path& path, int flags) {
  CheckReadable(path, "image");
  cv::Mat image;
  try {
    image = cv::imread(path.string(), flags);
  } catch (const cv::Exception& e) {
    throw FormatError(path.string() + ": cannot decode as an image: " + e.what());
  }
  if (image.empty())
    throw FormatError(path.string() + ": cannot decode as an image (corrupt file or unsupported format)");
  return image;
}

void WriteImage(const fs::path& path, const cv::Mat& image) {
  if (image.empty()) throw InvalidArgument("cannot write " + path.string() + ": the image is empty");
  if (!cv::haveImageWriter(path.string()))
    throw InvalidArgument("cannot write " + path.string() + ": no image encoder for the extension '" +
                          path.extension().string() + "'");
  // TemporaryPathFor keeps the extension last, so imwrite picks the same codec.
  WritePathAtomically(path, [&](const fs::path& temp) {
    bool ok = false;
    try {
      ok = cv::imwrite(temp.string(), image);
    } catch (const cv::Exception& e) {
      throw InvalidArgument("cannot write " + path.string() + ": " + e.what());
    }
    if (!ok) throw IoError("cannot write image " + path.string() + " (encoder failed or folder not writable)");
  });
}

ImageSize ReadImageSize(const fs::path& path) {
  const cv::Mat image = ReadImage(path, cv::IMREAD_GRAYSCALE);  // cheapest decode that honours EXIF orientation
  return ImageSize{image.cols, image.rows};
}

bool NaturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (IsDigit(a[i]) && IsDigit(b[j])) {
      int c = CompareNumbers(a, i, b, j);
      if (c != 0) return c < 0;
      continue;
    }
    const int ca = std::tolower(static_cast<unsigned char>(a[i])), cb = std::tolower(static_cast<unsigned char>(b[j]));
    if (ca != cb) return ca < cb;
    ++i;
    ++j;
  }
  if (i < a.size() || j < b.size()) return j < b.size();  // the prefix sorts first
  return a < b;  // equal under the natural order ("01" vs "1", "A" vs "a"): keep a total order
}

std::vector<fs::path> ListImages(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw IoError("cannot list images in " + dir.string() + ": no such folder");
  std::vector<fs::path> images;
  fs::directory_iterator it(dir, ec);
  if (ec) throw IoError("cannot list images in " + dir.string() + ": " + ec.message());
  for (const fs::directory_entry& entry : it) {
    if (entry.is_regular_file(ec) && IsImageExtension(entry.path())) images.push_back(entry.path());
  }
  if (images.empty())
    throw Error("no images (png, jpg, jpeg, tif, tiff, bmp, ppm, pgm) in " + dir.string());
  std::sort(images.begin(), images.end(), [](const fs::path& a, const fs::path& b) {
    return NaturalLess(a.filename().string(), b.filename().string());
  });
  return images;
}

void VideoFrameSelection::Check() const {
  if (start < 0) throw InvalidArgument("video frame selection: start must be >= 0, got " + std::to_string(start));
  if (step < 1) throw InvalidArgument("video frame selection: step must be >= 1, got " + std::to_string(step));
  if (end != -1 && end <= start)
    throw InvalidArgument("video frame selection: end must be -1 (to the end) or > start " + std::to_string(start) +
                          ", got " + std::to_string(end));
  if (max_count != -1 && max_count < 1)
    throw InvalidArgument("video frame selection: max_count must be -1 (no limit) or >= 1, got " +
                          std::to_string(max_count));
}

VideoInfo ProbeVideo(const fs::path& path) {
  cv::VideoCapture capture = OpenVideo(path);
  VideoInfo info;
  info.width = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_WIDTH));
  info.height = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  const double count = capture.get(cv::CAP_PROP_FRAME_COUNT);
  const double fps = capture.get(cv::CAP_PROP_FPS);
  info.frame_count = std::isfinite(count) && count >= 1 && count < 2e9 ? static_cast<int>(std::lround(count)) : -1;
  info.fps = std::isfinite(fps) && fps > 0 ? fps : 0;
  if (info.width <= 0 || info.height <= 0) {  // some backends only know after the first frame
    cv::Mat frame;
    if (!capture.read(frame) || frame.empty()) throw FormatError(path.string() + ": the video has no decodable frame");
    info.width = frame.cols;
    info.height = frame.rows;
  }
  return info;
}

void DecodeVideo(const fs::path& path, const VideoFrameSelection& selection,
                 const std::function<void(int, const cv::Mat&)>& sink) {
  selection.Check();
  cv::VideoCapture capture = OpenVideo(path);
  cv::Mat frame, scratch;
  int index = 0, delivered = 0;
  // grab() skips a frame without converting it; seeking is not frame-exact.
  for (;; ++index) {
    if (selection.end >= 0 && index >= selection.end) break;
    if (selection.max_count >= 0 && delivered >= selection.max_count) break;
    const bool wanted = index >= selection.start && (index - selection.start) % selection.step == 0;
    if (!wanted) {
      if (!capture.grab()) break;
      continue;
    }
    if (!capture.read(frame) || frame.empty()) break;
    sink(index, AsBgr(frame, scratch));
    ++delivered;
  }
  if (index == 0) throw FormatError(path.string() + ": the video has no decodable frame");
  if (delivered == 0)
    throw InvalidArgument(path.string() + ": frame selection starts at frame " + std::to_string(selection.start) +
                          " but the video has only " + std::to_string(index) + " frames");
}

void WriteMjpegVideo(const fs::path& path, const std::vector<fs::path>& frames, double fps, int quality) {
  if (frames.empty()) throw InvalidArgument("cannot write video " + path.string() + ": no frames");
  if (Lower(path.extension().string()) != ".avi")
    throw InvalidArgument("cannot write video " + path.string() + ": Motion-JPEG is written as .avi, got '" +
                          path.extension().string() + "'");
  if (!(fps > 0)) throw InvalidArgument("cannot write video " + path.string() + ": fps must be > 0");
  if (quality < 1 || quality > 100)
    throw InvalidArgument("cannot write video " + path.string() + ": JPEG quality must be in 1..100");
  const cv::Mat first = ReadImage(frames.front());
  WritePathAtomically(path, [&](const fs::path& temp) {
    // CAP_OPENCV_MJPEG is built into every OpenCV: the file does not depend
    // on which FFmpeg codecs this machine has, and it honours the quality.
    cv::VideoWriter writer(temp.string(), cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                           first.size(), {cv::VIDEOWRITER_PROP_QUALITY, quality});
    if (!writer.isOpened()) throw IoError("cannot open a Motion-JPEG writer for " + path.string());
    for (const fs::path& file : frames) {
      const cv::Mat frame = file == frames.front() ? first : ReadImage(file);
      if (frame.size() != first.size())
        throw Error("cannot write video " + path.string() + ": " + file.string() + " is " +
                    SizeText(frame.cols, frame.rows) + ", " + frames.front().string() + " is " +
                    SizeText(first.cols, first.rows) +
                    " (a video's frames have one size)");
      writer.write(frame);
    }
    writer.release();
  });
}

}  // namespace v2m::io
