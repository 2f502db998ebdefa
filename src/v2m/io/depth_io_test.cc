#include "v2m/io/depth_io.h"

#include "v2m/core/error.h"
#include "v2m/io/image_io.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <random>

namespace v2m::io {
namespace {

namespace fs = std::filesystem;
using testing::ReadFileBytes;
using testing::ScratchDir;
using testing::WriteFileBytes;

// Random finite floats of all magnitudes (denormals, negatives, zeros) from raw bits.
DepthMap RandomMap(int w, int h, std::uint32_t seed) {
  std::mt19937 rng(seed);
  DepthMap map(w, h);
  for (float& v : map.depth()) {
    do v = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    while (!std::isfinite(v));
  }
  for (float& v : map.confidence()) v = std::uniform_real_distribution<float>(0, 1)(rng);
  map.at(0, 0) = 0.f;
  map.at(1, 0) = -0.f;
  return map;
}

void ExpectBitwiseEqual(const std::vector<float>& a, const std::vector<float>& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
}

// Replaces the file; removing it first avoids ext4's flush-on-truncate
// (auto_da_alloc), which makes thousands of rewrites crawl.
void Rewrite(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::remove(path);
  WriteFileBytes(path, bytes);
}

std::string MessageOf(const fs::path& path) {
  try {
    (void)ReadDepthMap(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

template <class T>
std::string Bytes(T v, bool big_endian = false) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(s.begin(), s.end());
  return s;
}

TEST(DepthIo, RoundTripsAreBitwiseInBothFormats) {
  ScratchDir dir;
  const DepthMap map = RandomMap(37, 23, 1);
  for (const char* name : {"d.pfm", "d.depth.bin", "D.PFM"}) {
    SCOPED_TRACE(name);
    WriteDepthMap(dir / name, map);
    WriteConfidenceMap(dir / (std::string("conf_") + name), map);
    DepthMap back = ReadDepthMap(dir / name);
    ASSERT_EQ(back.width(), 37);
    ASSERT_EQ(back.height(), 23);
    ExpectBitwiseEqual(back.depth(), map.depth());
    EXPECT_FALSE(back.has_confidence());
    ReadConfidenceInto(dir / (std::string("conf_") + name), back);
    ExpectBitwiseEqual(back.confidence(), map.confidence());
  }
}

TEST(DepthIo, PfmStoresRowsBottomToTop) {
  ScratchDir dir;
  DepthMap map(2, 3);  // value 10·y + x + 1: every pixel distinct, the map is not symmetric
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 2; ++x) map.at(x, y) = static_cast<float>(10 * y + x + 1);
  WriteDepthMap(dir / "a.pfm", map);
  std::string expected = "Pf\n2 3\n-1\n";
  for (float v : {21.f, 22.f, 11.f, 12.f, 1.f, 2.f}) expected += Bytes(v);
  EXPECT_EQ(ReadFileBytes(dir / "a.pfm"), expected);
  EXPECT_EQ(ReadDepthMap(dir / "a.pfm").depth(), map.depth());

  // The same content big-endian (positive scale, and a header laid out differently).
  std::string big = "Pf 2\t3\n1.0\n";
  for (float v : {21.f, 22.f, 11.f, 12.f, 1.f, 2.f}) big += Bytes(v, /*big_endian=*/true);
  WriteFileBytes(dir / "big.pfm", big);
  EXPECT_EQ(ReadDepthMap(dir / "big.pfm").depth(), map.depth());
  // Little-endian with a scale other than -1: the magnitude is ignored.
  WriteFileBytes(dir / "little.pfm", "Pf\n2 3\n-0.5\n" + expected.substr(10));
  EXPECT_EQ(ReadDepthMap(dir / "little.pfm").depth(), map.depth());
}

TEST(DepthIo, ColmapLayoutIsChannelPlanarRowMajor) {
  ScratchDir dir;
  DepthMap map(3, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) map.at(x, y) = static_cast<float>(10 * y + x);
  WriteDepthMap(dir / "a.bin", map);
  std::string expected = "3&2&1&";
  for (float v : {0.f, 1.f, 2.f, 10.f, 11.f, 12.f}) expected += Bytes(v);
  EXPECT_EQ(ReadFileBytes(dir / "a.bin"), expected);

  std::string two = "2&1&2&";  // channel 0 then channel 1
  for (float v : {1.f, 2.f, 3.f, 4.f}) two += Bytes(v);
  WriteFileBytes(dir / "two.bin", two);
  const cv::Mat image = ReadFloatImage(dir / "two.bin");
  ASSERT_EQ(image.type(), CV_32FC2);
  EXPECT_EQ(image.at<cv::Vec2f>(0, 0), cv::Vec2f(1, 3));
  EXPECT_EQ(image.at<cv::Vec2f>(0, 1), cv::Vec2f(2, 4));
  EXPECT_THROW(ReadDepthMap(dir / "two.bin"), FormatError);
  WriteFloatImage(dir / "two_again.bin", image);
  EXPECT_EQ(ReadFileBytes(dir / "two_again.bin"), two);
}

TEST(DepthIo, ColourPfmIsRejectedForDepth) {
  ScratchDir dir;
  std::string colour = "PF\n1 1\n-1\n" + Bytes(1.f) + Bytes(2.f) + Bytes(3.f);
  WriteFileBytes(dir / "c.pfm", colour);
  EXPECT_THROW(ReadDepthMap(dir / "c.pfm"), FormatError);
  EXPECT_NE(MessageOf(dir / "c.pfm").find("colour PFM"), std::string::npos) << MessageOf(dir / "c.pfm");
  const cv::Mat image = ReadFloatImage(dir / "c.pfm");
  EXPECT_EQ(image.at<cv::Vec3f>(0, 0), cv::Vec3f(1, 2, 3));
}

TEST(DepthIo, NonFiniteDepthReadsAsUnknown) {
  ScratchDir dir;
  const float inf = std::numeric_limits<float>::infinity();
  WriteFileBytes(dir / "h.pfm", "Pf\n3 1\n-1\n" + Bytes(inf) + Bytes(std::nanf("")) + Bytes(2.5f));
  EXPECT_EQ(ReadDepthMap(dir / "h.pfm").depth(), (std::vector<float>{0.f, 0.f, 2.5f}));
}

TEST(DepthIo, CorruptHeadersAreFormatErrors) {
  ScratchDir dir;
  const std::string px = Bytes(1.f);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"w0.bin", "0&1&1&" + px},
      {"h0.pfm", "Pf\n1 0\n-1\n" + px},
      {"huge.bin", "1048577&1&1&" + px},
      {"huge2.bin", "99999999999&1&1&" + px},
      {"hugeprod.pfm", "Pf\n1048576 1048576\n-1\n" + px},
      {"noamp.bin", "1&1&1" + px},
      {"noamp2.bin", "1 1 1 " + px},
      {"neg.bin", "-1&1&1&" + px},
      {"chan0.bin", "1&1&0&" + px},
      {"short.bin", "2&1&1&" + px},
      {"short.pfm", "Pf\n2 2\n-1\n" + px + px + px},
      {"long.bin", "1&1&1&" + px + px},
      {"scale0.pfm", "Pf\n1 1\n0\n" + px},
      {"scalenan.pfm", "Pf\n1 1\nnan\n" + px},
      {"scaleword.pfm", "Pf\n1 1\nbig\n" + px},
      {"magic.pfm", "P6\n1 1\n255\n" + px},
      {"nospace.pfm", "Pf1 1\n-1\n" + px},
      {"empty.pfm", ""},
      {"empty.bin", ""},
  };
  for (const auto& [name, bytes] : cases) {
    WriteFileBytes(dir / name, bytes);
    EXPECT_THROW(ReadDepthMap(dir / name), FormatError) << name;
    EXPECT_NE(MessageOf(dir / name).find(name + ": at byte "), std::string::npos) << MessageOf(dir / name);
  }
  EXPECT_NE(MessageOf(dir / "short.bin").find("expected 8 bytes of float data for 2x1x1, found 4"), std::string::npos)
      << MessageOf(dir / "short.bin");
  EXPECT_NE(MessageOf(dir / "noamp.bin").find("at byte 5: expected '&' after the channel count"), std::string::npos)
      << MessageOf(dir / "noamp.bin");
}

TEST(DepthIo, TruncationsAndGarbageGiveErrorsOnly) {
  ScratchDir dir;
  const DepthMap map = RandomMap(5, 4, 2);
  std::mt19937 rng(99);
  for (const char* name : {"m.pfm", "m.bin"}) {
    WriteDepthMap(dir / name, map);
    const std::string full = ReadFileBytes(dir / name);
    for (std::size_t len = 0; len < full.size(); ++len) {
      Rewrite(dir / name, full.substr(0, len));
      EXPECT_THROW(ReadDepthMap(dir / name), FormatError) << name << " cut at " << len;
    }
    for (int trial = 0; trial < 500; ++trial) {
      std::string bytes = full;
      for (int k = 0; k < 3; ++k) bytes[rng() % 16 % bytes.size()] = static_cast<char>(rng());  // hit the header
      Rewrite(dir / name, bytes);
      try {
        (void)ReadDepthMap(dir / name);
      } catch (const Error&) {
      }
    }
  }
}

TEST(DepthIo, ArgumentAndFileErrors) {
  ScratchDir dir;
  const DepthMap map = RandomMap(4, 4, 3);
  EXPECT_THROW(WriteDepthMap(dir / "d.tiff", map), InvalidArgument);
  EXPECT_THROW(ReadDepthMap(dir / "d.txt"), InvalidArgument);
  EXPECT_THROW(ReadDepthMap(dir / "absent.pfm"), IoError);
  EXPECT_NE(MessageOf(dir / "absent.pfm").find("absent.pfm"), std::string::npos);
  EXPECT_THROW(WriteDepthMap(dir / "e.pfm", DepthMap()), InvalidArgument);
  EXPECT_THROW(WriteConfidenceMap(dir / "c.pfm", DepthMap(2, 2)), InvalidArgument);
  WriteDepthMap(dir / "d.pfm", map);
  DepthMap other(3, 4);
  EXPECT_THROW(ReadConfidenceInto(dir / "d.pfm", other), FormatError);
  EXPECT_FALSE(other.has_confidence());
}

TEST(DepthIo, PreviewColoursInverseDepth) {
  ScratchDir dir;
  DepthMap map(64, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 64; ++x) map.at(x, y) = y == 3 ? 0.f : 1.f + static_cast<float>(x);  // row 3 unknown
  WriteDepthPreview(dir / "p.png", map);
  const cv::Mat image = ReadImage(dir / "p.png");
  ASSERT_EQ(image.size(), cv::Size(64, 8));
  for (int x = 0; x < 64; ++x) EXPECT_EQ(image.at<cv::Vec3b>(3, x), cv::Vec3b(0, 0, 0));
  const cv::Vec3b near = image.at<cv::Vec3b>(0, 0), far = image.at<cv::Vec3b>(0, 63);  // BGR
  EXPECT_GT(near[2], near[0]);  // near: red end of TURBO
  EXPECT_GT(far[0], far[2]);    // far: blue end
  EXPECT_NE(near, cv::Vec3b(0, 0, 0));
  EXPECT_NE(far, cv::Vec3b(0, 0, 0));

  DepthMap unknown(4, 4);  // nothing known: all black, no crash
  WriteDepthPreview(dir / "u.png", unknown);
  EXPECT_EQ(cv::countNonZero(ReadImage(dir / "u.png", cv::IMREAD_GRAYSCALE)), 0);
  DepthMap flat(4, 4);
  for (float& d : flat.depth()) d = 2.f;
  WriteDepthPreview(dir / "f.png", flat);
  EXPECT_EQ(cv::countNonZero(ReadImage(dir / "f.png", cv::IMREAD_GRAYSCALE)), 16);
}

TEST(DepthIo, FindDepthMapPrefersDepthBinThenPfmThenBin) {
  ScratchDir dir;
  EXPECT_TRUE(FindDepthMap(dir.path(), "f").empty());
  WriteFileBytes(dir / "f.bin", "x");
  EXPECT_EQ(FindDepthMap(dir.path(), "f"), dir / "f.bin");
  WriteFileBytes(dir / "f.pfm", "x");
  EXPECT_EQ(FindDepthMap(dir.path(), "f"), dir / "f.pfm");
  WriteFileBytes(dir / "f.depth.bin", "x");
  EXPECT_EQ(FindDepthMap(dir.path(), "f"), dir / "f.depth.bin");
  EXPECT_TRUE(FindDepthMap(dir.path(), "g").empty());
}

}  // namespace
}  // namespace v2m::io
