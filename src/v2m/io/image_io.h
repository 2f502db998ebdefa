// Images and videos: decoding, atomic encoding, listing image folders.
//
// A missing or unreadable file raises v2m::IoError naming it; a file that
// exists but cannot be decoded raises v2m::FormatError; a bad argument (an
// empty image, an unknown extension, an impossible frame selection) raises
// v2m::InvalidArgument.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <functional>
#include <vector>

namespace v2m::io {

// Decodes an image with OpenCV's imread `flags` (default: 8-bit BGR, EXIF
// orientation applied).
cv::Mat ReadImage(const std::filesystem::path& path, int flags = cv::IMREAD_COLOR);

// Encodes `image` with the codec its extension names (.png, .jpg, .tif, .bmp,
// .ppm, .pgm, .pfm, .exr, ...) and writes it atomically: the file appears
// complete or not at all.
void WriteImage(const std::filesystem::path& path, const cv::Mat& image);

struct ImageSize {
  int width = 0, height = 0;
};
// The size of the decoded image (as ReadImage would return it).
ImageSize ReadImageSize(const std::filesystem::path& path);

// The image files (png jpg jpeg tif tiff bmp ppm pgm, any letter case) directly
// inside `dir`, sorted naturally by file name ("2.png" before "10.png").
// IoError if `dir` is not a folder, Error if it holds no image.
std::vector<std::filesystem::path> ListImages(const std::filesystem::path& dir);

// True when `a` sorts before `b` in natural order: runs of digits compare by
// value, other characters case-insensitively; ties fall back to plain order.
bool NaturalLess(const std::string& a, const std::string& b);

// Frames start, start+step, start+2·step, ... before `end` (exclusive; -1 = to
// the end of the video), at most `max_count` of them (-1 = no limit).
struct VideoFrameSelection {
  int start = 0;
  int end = -1;
  int step = 1;
  int max_count = -1;
  // Throws InvalidArgument naming the bad field.
  void Check() const;
};

struct VideoInfo {
  int width = 0, height = 0;
  int frame_count = -1;  // as the container states it; -1 when it does not say
  double fps = 0;        // 0 when unknown
};

VideoInfo ProbeVideo(const std::filesystem::path& path);

// Decodes the selected frames in order and calls sink(frame_index, frame) for
// each (frame: 8-bit BGR; its buffer is reused, clone it to keep it). Frames
// are counted by decoding, not by seeking, so indices are exact. Throws
// FormatError if the video yields no frame at all, InvalidArgument if the
// selection starts past the last frame.
void DecodeVideo(const std::filesystem::path& path, const VideoFrameSelection& selection,
                 const std::function<void(int frame_index, const cv::Mat& frame)>& sink);

// Encodes `frames` (image files of one size, in this order) as a Motion-JPEG
// AVI at `fps` with OpenCV's own MJPEG encoder at JPEG quality `quality`
// (1–100) — a codec every OpenCV build reads back, whatever its FFmpeg — and
// writes it atomically. InvalidArgument for no frames, an extension other
// than .avi, fps <= 0 or a quality outside 1–100; Error naming both files
// and sizes when a frame differs in size from the first; IoError when the
// encoder cannot be opened.
void WriteMjpegVideo(const std::filesystem::path& path, const std::vector<std::filesystem::path>& frames,
                     double fps, int quality = 95);

}  // namespace v2m::io
