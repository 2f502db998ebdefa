#include "v2m/io/image_io.h"

#include "v2m/core/error.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace v2m::io {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::WriteFileBytes;

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

cv::Mat Pattern(int w, int h, int type) {
  cv::Mat m(h, w, type);
  cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(255));
  return m;
}

TEST(ImageIo, PngRoundTripIsExact) {
  ScratchDir dir;
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1}) {
    const cv::Mat image = Pattern(31, 17, type);
    WriteImage(dir / "sub" / "a.png", image);  // the folder is created
    const cv::Mat back = ReadImage(dir / "sub" / "a.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), type);
    EXPECT_EQ(cv::norm(image, back, cv::NORM_INF), 0);
  }
  const ImageSize size = ReadImageSize(dir / "sub" / "a.png");
  EXPECT_EQ(size.width, 31);
  EXPECT_EQ(size.height, 17);
  // Only the final file remains: no temporary left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "sub")) ++files;
  EXPECT_EQ(files, 1);
}

TEST(ImageIo, OtherCodecsByExtension) {
  ScratchDir dir;
  const cv::Mat image = Pattern(8, 6, CV_8UC3);
  for (const char* name : {"a.bmp", "a.ppm", "a.tif", "a.JPG"}) {
    WriteImage(dir / name, image);
    EXPECT_EQ(ReadImage(dir / name).size(), image.size()) << name;
  }
  EXPECT_EQ(cv::norm(image, ReadImage(dir / "a.bmp"), cv::NORM_INF), 0);
}

TEST(ImageIo, ErrorsNameTheFile) {
  ScratchDir dir;
  const std::string missing = MessageOf([&] { ReadImage(dir / "none.png"); });
  EXPECT_NE(missing.find("none.png: no such file"), std::string::npos) << missing;
  EXPECT_THROW(ReadImage(dir / "none.png"), IoError);
  EXPECT_THROW(ReadImage(dir.path()), IoError);
  WriteFileBytes(dir / "bad.png", "this is not a png");
  EXPECT_THROW(ReadImage(dir / "bad.png"), FormatError);
  EXPECT_NE(MessageOf([&] { ReadImage(dir / "bad.png"); }).find("bad.png: cannot decode"), std::string::npos);
  EXPECT_THROW(ReadImageSize(dir / "bad.png"), FormatError);
  EXPECT_THROW(WriteImage(dir / "x.png", cv::Mat()), InvalidArgument);
  EXPECT_THROW(WriteImage(dir / "x.nosuchcodec", Pattern(4, 4, CV_8UC1)), InvalidArgument);
  EXPECT_FALSE(fs::exists(dir / "x.nosuchcodec"));
}

TEST(ImageIo, NaturalOrder) {
  EXPECT_TRUE(NaturalLess("2.png", "10.png"));
  EXPECT_FALSE(NaturalLess("10.png", "2.png"));
  EXPECT_TRUE(NaturalLess("frame_9.png", "frame_010.png"));
  EXPECT_TRUE(NaturalLess("a.png", "B.png"));
  EXPECT_TRUE(NaturalLess("img", "img1"));
  EXPECT_TRUE(NaturalLess("x1y2", "x1y10"));
  EXPECT_FALSE(NaturalLess("same", "same"));
  EXPECT_NE(NaturalLess("01", "1"), NaturalLess("1", "01"));  // a total order
}

TEST(ImageIo, ListImagesFiltersAndSorts) {
  ScratchDir dir;
  const cv::Mat tiny = Pattern(2, 2, CV_8UC1);
  for (const char* name : {"10.png", "2.PNG", "1.jpeg", "3.TIFF", "notes.txt", "20.bmp"}) WriteFileBytes(dir / name, "x");
  fs::create_directory(dir / "7.png");  // a folder, not an image
  std::vector<std::string> names;
  for (const fs::path& p : ListImages(dir.path())) names.push_back(p.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"1.jpeg", "2.PNG", "3.TIFF", "10.png", "20.bmp"}));
  EXPECT_THROW(ListImages(dir / "absent"), IoError);
  ScratchDir empty;
  WriteFileBytes(empty / "readme.md", "x");
  EXPECT_THROW(ListImages(empty.path()), Error);
  EXPECT_NE(MessageOf([&] { ListImages(empty.path()); }).find("no images"), std::string::npos);
}

// Frame i: black with a white 8×8 square whose left edge is at x = 4 + 6·i.
cv::Mat VideoFrame(int i) {
  cv::Mat frame(48, 160, CV_8UC3, cv::Scalar::all(0));
  cv::rectangle(frame, cv::Rect(4 + 6 * i, 20, 8, 8), cv::Scalar::all(255), cv::FILLED);
  return frame;
}

// The x of the bright square's centre, found in the decoded (lossy) frame.
double SquareCentreX(const cv::Mat& frame) {
  cv::Mat grey, mask;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  cv::threshold(grey, mask, 128, 255, cv::THRESH_BINARY);
  const cv::Moments m = cv::moments(mask, true);
  return m.m00 > 0 ? m.m10 / m.m00 : -1;
}

// Writes `count` frames as MJPG in AVI; false when OpenCV has no writer for it.
bool WriteTestVideo(const fs::path& path, int count) {
  cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(160, 48));
  if (!writer.isOpened()) return false;
  for (int i = 0; i < count; ++i) writer.write(VideoFrame(i));
  writer.release();
  return fs::exists(path) && fs::file_size(path) > 0;
}

TEST(ImageIo, DecodeVideoSelection) {
  ScratchDir dir;
  const fs::path video = dir / "clip.avi";
  if (!WriteTestVideo(video, 20)) GTEST_SKIP() << "this OpenCV build cannot write MJPG/AVI video";

  const VideoInfo info = ProbeVideo(video);
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.height, 48);
  EXPECT_EQ(info.frame_count, 20);
  EXPECT_NEAR(info.fps, 10.0, 1e-6);

  std::vector<int> indices;
  VideoFrameSelection selection;
  selection.start = 3;
  selection.step = 4;
  selection.max_count = 3;
  DecodeVideo(video, selection, [&](int i, const cv::Mat& frame) {
    indices.push_back(i);
    ASSERT_EQ(frame.type(), CV_8UC3);
    EXPECT_NEAR(SquareCentreX(frame), 4 + 6 * i + 3.5, 1.0) << "frame " << i;
  });
  EXPECT_EQ(indices, (std::vector<int>{3, 7, 11}));

  indices.clear();
  selection = VideoFrameSelection{.start = 15, .end = 19, .step = 2};
  DecodeVideo(video, selection, [&](int i, const cv::Mat& frame) {
    indices.push_back(i);
    EXPECT_NEAR(SquareCentreX(frame), 4 + 6 * i + 3.5, 1.0) << "frame " << i;
  });
  EXPECT_EQ(indices, (std::vector<int>{15, 17}));

  int all = 0;
  DecodeVideo(video, {}, [&](int i, const cv::Mat&) { EXPECT_EQ(i, all++); });
  EXPECT_EQ(all, 20);

  EXPECT_THROW(DecodeVideo(video, {.start = 25}, [](int, const cv::Mat&) {}), InvalidArgument);
}

TEST(ImageIo, VideoArgumentsAndMissingFiles) {
  ScratchDir dir;
  auto sink = [](int, const cv::Mat&) {};
  EXPECT_THROW(DecodeVideo(dir / "none.avi", {}, sink), IoError);
  EXPECT_NE(MessageOf([&] { ProbeVideo(dir / "none.avi"); }).find("none.avi: no such file"), std::string::npos);
  WriteFileBytes(dir / "junk.avi", std::string(1000, 'j'));
  EXPECT_THROW(ProbeVideo(dir / "junk.avi"), FormatError);
  EXPECT_THROW(DecodeVideo(dir / "junk.avi", {}, sink), FormatError);
  EXPECT_THROW(DecodeVideo(dir / "junk.avi", {.step = 0}, sink), InvalidArgument);  // checked before opening
  EXPECT_THROW((VideoFrameSelection{.start = -1}.Check()), InvalidArgument);
  EXPECT_THROW((VideoFrameSelection{.start = 5, .end = 5}.Check()), InvalidArgument);
  EXPECT_THROW((VideoFrameSelection{.max_count = 0}.Check()), InvalidArgument);
  EXPECT_NO_THROW((VideoFrameSelection{.start = 5, .end = 6, .step = 3, .max_count = 1}.Check()));
}

TEST(ImageIo, MjpegVideoRoundTrip) {
  ScratchDir dir;
  std::vector<fs::path> frames;
  for (int i = 0; i < 12; ++i) {
    frames.push_back(dir / (std::to_string(i) + ".png"));
    WriteImage(frames.back(), VideoFrame(i));
  }
  const fs::path video = dir / "out" / "clip.avi";
  WriteMjpegVideo(video, frames, 10.0);
  const VideoInfo info = ProbeVideo(video);
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.height, 48);
  EXPECT_NEAR(info.fps, 10.0, 1e-6);
  int count = 0;
  DecodeVideo(video, {}, [&](int i, const cv::Mat& frame) {
    ++count;
    EXPECT_NEAR(SquareCentreX(frame), 4 + 6 * i + 3.5, 0.5) << "frame " << i;
    EXPECT_GT(cv::PSNR(frame, VideoFrame(i)), 30.0) << "frame " << i;  // quality 95: a faithful copy
  });
  EXPECT_EQ(count, 12);
  for (const auto& entry : fs::directory_iterator(dir / "out")) EXPECT_EQ(entry.path(), video);  // no temporary
}

TEST(ImageIo, MjpegVideoRefusesBadInput) {
  ScratchDir dir;
  const fs::path a = dir / "a.png", b = dir / "b.png";
  WriteImage(a, VideoFrame(0));
  WriteImage(b, cv::Mat(20, 30, CV_8UC3, cv::Scalar::all(9)));
  const std::string mixed = MessageOf([&] { WriteMjpegVideo(dir / "v.avi", {a, b}, 10.0); });
  EXPECT_NE(mixed.find("b.png is 30x20"), std::string::npos) << mixed;
  EXPECT_NE(mixed.find("a.png is 160x48"), std::string::npos) << mixed;
  EXPECT_FALSE(fs::exists(dir / "v.avi"));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 2u);  // nothing half written
  EXPECT_THROW(WriteMjpegVideo(dir / "v.mp4", {a}, 10.0), InvalidArgument);
  EXPECT_THROW(WriteMjpegVideo(dir / "v.avi", {}, 10.0), InvalidArgument);
  EXPECT_THROW(WriteMjpegVideo(dir / "v.avi", {a}, 0.0), InvalidArgument);
  EXPECT_THROW(WriteMjpegVideo(dir / "v.avi", {a}, 10.0, 0), InvalidArgument);
  EXPECT_THROW(WriteMjpegVideo(dir / "v.avi", {dir / "missing.png"}, 10.0), IoError);
}

}  // namespace
}  // namespace v2m::io
