#include "v2m/io/colmap.h"

#include "v2m/core/error.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace v2m::io {
namespace {

namespace fs = std::filesystem;
using testing::ReadFileBytes;
using testing::ScratchDir;
using testing::WriteFileBytes;

const char* const kAllFiles[] = {"cameras.txt", "images.txt", "points3D.txt",
                                 "cameras.bin", "images.bin", "points3D.bin"};

// ---- a random, consistent model -------------------------------------------

SparseCamera RandomCamera(std::uint32_t id, CameraModel model, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1), small(-0.2, 0.2);
  SparseCamera camera;
  camera.id = id;
  camera.model = model;
  Intrinsics& in = camera.intrinsics;
  in.width = 320 + static_cast<int>(rng() % 3700);
  in.height = 240 + static_cast<int>(rng() % 2800);
  in.fx = 300 + 3000 * unit(rng);
  const bool single_focal = model == CameraModel::kSimplePinhole ||
                            model == CameraModel::kSimpleRadial || model == CameraModel::kRadial;
  in.fy = single_focal ? in.fx : in.fx * (0.9 + 0.2 * unit(rng));
  in.cx = in.width * (0.4 + 0.2 * unit(rng));
  in.cy = in.height * (0.4 + 0.2 * unit(rng));
  Distortion& d = in.distortion;
  if (model != CameraModel::kSimplePinhole && model != CameraModel::kPinhole) d.k1 = small(rng);
  if (model == CameraModel::kRadial || model == CameraModel::kOpenCV ||
      model == CameraModel::kFullOpenCV) {
    d.k2 = small(rng);
  }
  if (model == CameraModel::kOpenCV || model == CameraModel::kFullOpenCV) {
    d.p1 = small(rng) * 0.01;
    d.p2 = small(rng) * 0.01;
  }
  if (model == CameraModel::kFullOpenCV) d.k3 = small(rng);
  return camera;
}

SparseImage RandomImage(std::uint32_t id, const SparseModel& model, std::mt19937_64& rng,
                        int max_points) {
  std::normal_distribution<double> normal;
  SparseImage image;
  image.id = id;
  auto camera = model.cameras.begin();
  std::advance(camera, rng() % model.cameras.size());
  image.camera_id = camera->first;
  image.name = "frames/frame_" + std::to_string(id) + (id % 3 == 0 ? " copy.png" : ".png");
  image.qvec = Vec4d(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
  image.tvec = Vec3d(normal(rng), normal(rng), normal(rng)) * 5;
  const int count = static_cast<int>(rng() % (max_points + 1));
  const Intrinsics& in = camera->second.intrinsics;
  std::uniform_real_distribution<double> u(0, in.width - 1), v(0, in.height - 1);
  for (int i = 0; i < count; ++i) {
    image.points2d.emplace_back(u(rng), v(rng));
    image.point3d_ids.push_back(kInvalidPoint3DId);
  }
  return image;
}

// A track over distinct images, each observation a 2D point not yet used.
void AddRandomPoint(std::uint64_t id, SparseModel* model, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  SparsePoint point;
  point.id = id;
  point.xyz = Vec3d(normal(rng), normal(rng), normal(rng)) * 10;
  point.color = Rgb8(static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()),
                     static_cast<std::uint8_t>(rng()));
  point.error = std::uniform_real_distribution<double>(0, 2)(rng);
  for (auto& [image_id, image] : model->images) {
    if (rng() % 2 != 0) continue;
    for (std::size_t i = 0; i < image.points2d.size(); ++i) {
      if (image.point3d_ids[i] != kInvalidPoint3DId) continue;
      image.point3d_ids[i] = id;
      point.track.push_back({image_id, static_cast<std::uint32_t>(i)});
      break;
    }
  }
  model->points.emplace(id, point);
}

SparseModel RandomModel(std::uint64_t seed, int cameras_per_model, int num_images,
                        int max_points2d, int num_points) {
  std::mt19937_64 rng(seed);
  SparseModel model;
  std::uint32_t camera_id = 3;
  for (CameraModel m : {CameraModel::kSimplePinhole, CameraModel::kPinhole,
                        CameraModel::kSimpleRadial, CameraModel::kRadial, CameraModel::kOpenCV,
                        CameraModel::kFullOpenCV}) {
    for (int i = 0; i < cameras_per_model; ++i, camera_id += 2) {
      model.cameras.emplace(camera_id, RandomCamera(camera_id, m, rng));
    }
  }
  for (int i = 0; i < num_images; ++i) {
    const std::uint32_t id = 10 + 3 * i;
    model.images.emplace(id, RandomImage(id, model, rng, max_points2d));
  }
  model.images.begin()->second.points2d.clear();  // one image without 2D points
  model.images.begin()->second.point3d_ids.clear();
  // Sparse ids, some beyond 32 bits.
  for (int i = 0; i < num_points; ++i) {
    AddRandomPoint(1 + 5 * i + (i % 2 ? 1ull << 40 : 0), &model, rng);
  }
  return model;
}

SparseModel TestModel() { return RandomModel(42, 3, 12, 60, 150); }
SparseModel SmallModel() { return RandomModel(7, 1, 3, 6, 5); }

// ---- comparisons ------------------------------------------------------------

// Values that pass through the ±0.5 shift may differ in the last bit.
void ExpectShiftedNear(double expected, double actual) {
  EXPECT_NEAR(expected, actual, 1e-12 * std::max(1.0, std::abs(expected)));
}

void ExpectIntrinsicsEqual(const Intrinsics& a, const Intrinsics& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  ExpectShiftedNear(a.cx, b.cx);
  ExpectShiftedNear(a.cy, b.cy);
  EXPECT_EQ(a.skew, b.skew);
  EXPECT_EQ(a.distortion.k1, b.distortion.k1);
  EXPECT_EQ(a.distortion.k2, b.distortion.k2);
  EXPECT_EQ(a.distortion.k3, b.distortion.k3);
  EXPECT_EQ(a.distortion.p1, b.distortion.p1);
  EXPECT_EQ(a.distortion.p2, b.distortion.p2);
}

void ExpectImagesEqual(const SparseImage& a, const SparseImage& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.camera_id, b.camera_id);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.qvec, b.qvec);
  EXPECT_EQ(a.tvec, b.tvec);
  EXPECT_EQ(a.point3d_ids, b.point3d_ids);
  ASSERT_EQ(a.points2d.size(), b.points2d.size());
  for (std::size_t i = 0; i < a.points2d.size(); ++i) {
    ExpectShiftedNear(a.points2d[i].x(), b.points2d[i].x());
    ExpectShiftedNear(a.points2d[i].y(), b.points2d[i].y());
  }
}

void ExpectModelsEqual(const SparseModel& a, const SparseModel& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  ASSERT_EQ(a.images.size(), b.images.size());
  ASSERT_EQ(a.points.size(), b.points.size());
  for (auto ia = a.cameras.begin(), ib = b.cameras.begin(); ia != a.cameras.end(); ++ia, ++ib) {
    EXPECT_EQ(ia->first, ib->first);
    EXPECT_EQ(ia->second.id, ib->second.id);
    EXPECT_EQ(ia->second.model, ib->second.model);
    ExpectIntrinsicsEqual(ia->second.intrinsics, ib->second.intrinsics);
  }
  for (auto ia = a.images.begin(), ib = b.images.begin(); ia != a.images.end(); ++ia, ++ib) {
    EXPECT_EQ(ia->first, ib->first);
    ExpectImagesEqual(ia->second, ib->second);
  }
  for (auto ia = a.points.begin(), ib = b.points.begin(); ia != a.points.end(); ++ia, ++ib) {
    EXPECT_EQ(ia->first, ib->first);
    EXPECT_EQ(ia->second.id, ib->second.id);
    EXPECT_EQ(ia->second.xyz, ib->second.xyz);
    EXPECT_EQ(ia->second.color, ib->second.color);
    EXPECT_EQ(ia->second.error, ib->second.error);
    EXPECT_EQ(ia->second.track, ib->second.track);
  }
}

void ExpectSameFiles(const fs::path& a, const fs::path& b, const char* extension) {
  for (const char* stem : {"cameras", "images", "points3D"}) {
    const std::string name = std::string(stem) + extension;
    EXPECT_TRUE(ReadFileBytes(a / name) == ReadFileBytes(b / name)) << name << " differs";
  }
}

// ---- round trips ------------------------------------------------------------

TEST(Colmap, TextBinaryTextIsByteExact) {
  ScratchDir dir;
  WriteColmapModel(TestModel(), dir / "t1", ColmapFormat::kText);
  WriteColmapModel(ReadColmapText(dir / "t1"), dir / "b", ColmapFormat::kBinary);
  WriteColmapModel(ReadColmapBinary(dir / "b"), dir / "t2", ColmapFormat::kText);
  ExpectSameFiles(dir / "t1", dir / "t2", ".txt");
}

TEST(Colmap, BinaryTextBinaryIsByteExact) {
  ScratchDir dir;
  WriteColmapModel(TestModel(), dir / "b1", ColmapFormat::kBinary);
  WriteColmapModel(ReadColmapBinary(dir / "b1"), dir / "t", ColmapFormat::kText);
  WriteColmapModel(ReadColmapText(dir / "t"), dir / "b2", ColmapFormat::kBinary);
  ExpectSameFiles(dir / "b1", dir / "b2", ".bin");
}

TEST(Colmap, ValuesReadEqualValuesWritten) {
  const SparseModel model = TestModel();
  ScratchDir dir;
  WriteColmapModel(model, dir / "t", ColmapFormat::kText);
  WriteColmapModel(model, dir / "b", ColmapFormat::kBinary);
  const SparseModel from_text = ReadColmapText(dir / "t");
  const SparseModel from_binary = ReadColmapBinary(dir / "b");
  ExpectModelsEqual(model, from_text);
  ExpectModelsEqual(model, from_binary);
  // Both formats apply the same shift, so they agree bit for bit.
  for (const auto& [id, image] : from_text.images) {
    EXPECT_EQ(image.points2d, from_binary.images.at(id).points2d);
  }
}

TEST(Colmap, AutodetectPrefersBinary) {
  const SparseModel model = TestModel();
  ScratchDir dir;
  WriteColmapModel(model, dir.path(), ColmapFormat::kText);
  EXPECT_TRUE(IsColmapModelDir(dir.path()));
  ExpectModelsEqual(model, ReadColmapModel(dir.path()));
  // Binary files take precedence once all three exist; a corrupt one proves
  // which was read.
  WriteColmapModel(model, dir.path(), ColmapFormat::kBinary);
  WriteFileBytes(dir / "points3D.bin", "garbage");
  EXPECT_THROW(ReadColmapModel(dir.path()), FormatError);
}

TEST(Colmap, MissingFilesAreListed) {
  ScratchDir dir;
  EXPECT_FALSE(IsColmapModelDir(dir.path()));
  WriteFileBytes(dir / "cameras.txt", "");
  WriteFileBytes(dir / "images.bin", "");
  try {
    ReadColmapModel(dir.path());
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    const std::string message = e.what();
    for (const char* name : {"cameras.bin", "points3D.bin", "images.txt", "points3D.txt"}) {
      EXPECT_NE(message.find(name), std::string::npos) << message;
    }
    EXPECT_EQ(message.find("cameras.txt"), std::string::npos) << message;
  }
  try {
    ReadColmapText(dir.path());
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("images.txt"), std::string::npos) << e.what();
  }
}

TEST(Colmap, EmptyModelRoundTrips) {
  ScratchDir dir;
  WriteColmapModel(SparseModel(), dir / "t", ColmapFormat::kText);
  WriteColmapModel(SparseModel(), dir / "b", ColmapFormat::kBinary);
  EXPECT_TRUE(ReadColmapText(dir / "t").cameras.empty());
  EXPECT_TRUE(ReadColmapBinary(dir / "b").points.empty());
  EXPECT_EQ(ReadFileBytes(dir / "b" / "cameras.bin"), std::string(8, '\0'));
  EXPECT_EQ(ReadFileBytes(dir / "t" / "points3D.txt"),
            "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: 0, mean track length: 0\n");
}

TEST(Colmap, WriteRejectsWhatItCannotRepresent) {
  ScratchDir dir;
  SparseModel model = SmallModel();
  SparseCamera& camera = model.cameras.begin()->second;  // SIMPLE_PINHOLE
  ASSERT_EQ(camera.model, CameraModel::kSimplePinhole);
  camera.intrinsics.fy += 1;
  EXPECT_THROW(WriteColmapModel(model, dir.path(), ColmapFormat::kText), InvalidArgument);
  camera.intrinsics.fy = camera.intrinsics.fx;
  camera.intrinsics.distortion.k1 = 0.1;
  EXPECT_THROW(WriteColmapModel(model, dir.path(), ColmapFormat::kBinary), InvalidArgument);
  camera.intrinsics.distortion.k1 = 0;
  camera.intrinsics.skew = 1;
  EXPECT_THROW(WriteColmapModel(model, dir.path(), ColmapFormat::kText), InvalidArgument);
  camera.intrinsics.skew = 0;
  model.images.begin()->second.name = "a\nb";
  EXPECT_THROW(WriteColmapModel(model, dir.path(), ColmapFormat::kText), InvalidArgument);
  EXPECT_FALSE(IsColmapModelDir(dir.path()));
}

// ---- the pixel convention and hand-written files ----------------------------

TEST(Colmap, PixelCentreConvention) {
  ScratchDir dir;
  WriteFileBytes(dir / "cameras.txt", "1 PINHOLE 640 480 500 500 320.5 240.5\n");
  WriteFileBytes(dir / "images.txt", "1 1 0 0 0 0 0 0 1 a.png\n320.5 240.5 -1 0.5 0.5 -1\n");
  WriteFileBytes(dir / "points3D.txt", "");
  const SparseModel model = ReadColmapText(dir.path());
  const Intrinsics& in = model.cameras.at(1).intrinsics;
  EXPECT_EQ(in.cx, 320);
  EXPECT_EQ(in.cy, 240);
  EXPECT_EQ(in.width, 640);
  EXPECT_EQ(in.height, 480);
  EXPECT_EQ(model.images.at(1).points2d.at(0), Vec2d(320, 240));
  EXPECT_EQ(model.images.at(1).points2d.at(1), Vec2d(0, 0));
  WriteColmapModel(model, dir / "out", ColmapFormat::kText);
  const std::string cameras = ReadFileBytes(dir / "out" / "cameras.txt");
  EXPECT_NE(cameras.find("\n1 PINHOLE 640 480 500 500 320.5 240.5\n"), std::string::npos);
  const std::string images = ReadFileBytes(dir / "out" / "images.txt");
  EXPECT_NE(images.find("\n320.5 240.5 -1 0.5 0.5 -1\n"), std::string::npos) << images;
}

TEST(Colmap, ReadsHandWrittenMinimalModel) {
  ScratchDir dir;
  WriteFileBytes(dir / "cameras.txt",
                 "# Camera list with one line of data per camera:\n"
                 "\n"
                 "1 SIMPLE_RADIAL 100 80 90 50.5 40.5 -0.01\r\n"
                 "2 FULL_OPENCV 100 80 90 91 50 40 0.1 0.2 0.01 0.02 0.3 0 0 0\n");
  WriteFileBytes(dir / "images.txt",
                 "# two images, the first without 2D points\n"
                 "5 1 0 0 0 1 2 3 1 left.png\n"
                 "\n"
                 "  # a comment between images\n"
                 "7\t0.7071067811865476 0 0.7071067811865476 0 0 0 0 2 right image.png\n"
                 "10.5 20.5 3 30 40 -1");
  WriteFileBytes(dir / "points3D.txt", "3 1 2 3 255 0 7 0.25 7 0\n");
  const SparseModel model = ReadColmapText(dir.path());
  ASSERT_EQ(model.cameras.size(), 2u);
  const Intrinsics& radial = model.cameras.at(1).intrinsics;
  EXPECT_EQ(model.cameras.at(1).model, CameraModel::kSimpleRadial);
  EXPECT_EQ(radial.fx, 90);
  EXPECT_EQ(radial.fy, 90);
  EXPECT_EQ(radial.cx, 50);
  EXPECT_EQ(radial.distortion.k1, -0.01);
  const Intrinsics& full = model.cameras.at(2).intrinsics;
  EXPECT_EQ(full.cx, 49.5);
  EXPECT_EQ(full.distortion.k3, 0.3);
  EXPECT_EQ(full.distortion.p2, 0.02);
  ASSERT_EQ(model.images.size(), 2u);
  EXPECT_TRUE(model.images.at(5).points2d.empty());
  EXPECT_EQ(model.images.at(5).tvec, Vec3d(1, 2, 3));
  const SparseImage& right = model.images.at(7);
  EXPECT_EQ(right.name, "right image.png");
  EXPECT_EQ(right.camera_id, 2u);
  ASSERT_EQ(right.points2d.size(), 2u);
  EXPECT_EQ(right.points2d[0], Vec2d(10, 20));
  EXPECT_EQ(right.point3d_ids, (std::vector<std::uint64_t>{3, kInvalidPoint3DId}));
  const SparsePoint& point = model.points.at(3);
  EXPECT_EQ(point.color, Rgb8(255, 0, 7));
  EXPECT_EQ(point.error, 0.25);
  EXPECT_EQ(point.track, (std::vector<TrackElement>{{7, 0}}));
}

// ---- corrupt input ---------------------------------------------------------

enum class Outcome { kRead, kError };

// Reads `dir` in `format`; anything thrown that is not a v2m::Error fails the test.
Outcome TryRead(const fs::path& dir, ColmapFormat format, const std::string& context) {
  try {
    if (format == ColmapFormat::kText) {
      ReadColmapText(dir);
    } else {
      ReadColmapBinary(dir);
    }
    return Outcome::kRead;
  } catch (const Error&) {
    return Outcome::kError;
  } catch (const std::exception& e) {
    ADD_FAILURE() << context << ": non-v2m exception: " << e.what();
  } catch (...) {
    ADD_FAILURE() << context << ": unknown exception";
  }
  return Outcome::kError;
}

ColmapFormat FormatOf(const std::string& name) {
  return name.ends_with(".bin") ? ColmapFormat::kBinary : ColmapFormat::kText;
}

// A folder holding a valid small model in both formats.
void WriteSmallModel(const fs::path& dir) {
  WriteColmapModel(SmallModel(), dir, ColmapFormat::kText);
  WriteColmapModel(SmallModel(), dir, ColmapFormat::kBinary);
}

TEST(Colmap, TruncatedFilesThrow) {
  ScratchDir dir;
  WriteSmallModel(dir.path());
  for (const char* name : kAllFiles) {
    const std::string original = ReadFileBytes(dir / name);
    const ColmapFormat format = FormatOf(name);
    int errors = 0;
    for (std::size_t size = 0; size < original.size(); ++size) {
      // Every size near both ends, a stride coprime to the record sizes in
      // between (each trial costs file I/O).
      if (size > 32 && size + 32 < original.size() && size % 7 != 0) continue;
      WriteFileBytes(dir / name, original.substr(0, size));
      const std::string context = std::string(name) + " truncated to " + std::to_string(size);
      const Outcome outcome = TryRead(dir.path(), format, context);
      errors += outcome == Outcome::kError;
      // Every binary truncation is detectable; a text file cut inside a
      // number ("240.5" → "240.") may still be a valid model.
      if (format == ColmapFormat::kBinary) {
        EXPECT_EQ(outcome, Outcome::kError) << context;
      }
    }
    WriteFileBytes(dir / name, original);
    ASSERT_EQ(TryRead(dir.path(), format, "restored"), Outcome::kRead);
    EXPECT_GT(errors, 0) << name;
  }
}

TEST(Colmap, RandomGarbageNeverCrashes) {
  ScratchDir dir;
  WriteSmallModel(dir.path());
  std::mt19937_64 rng(2024);
  for (const char* name : kAllFiles) {
    const std::string original = ReadFileBytes(dir / name);
    const ColmapFormat format = FormatOf(name);
    for (int trial = 0; trial < 200; ++trial) {
      std::string bytes = original;
      if (trial % 4 == 0) {  // all garbage
        bytes.resize(rng() % 600);
        for (char& c : bytes) c = static_cast<char>(rng());
      } else {  // a few bytes changed
        for (int k = 1 + static_cast<int>(rng() % 8); k > 0; --k) {
          bytes[rng() % bytes.size()] = static_cast<char>(rng());
        }
      }
      WriteFileBytes(dir / name, bytes);
      TryRead(dir.path(), format, std::string(name) + " garbage trial " + std::to_string(trial));
    }
    WriteFileBytes(dir / name, original);
  }
}

// Lines of plausible but wrong tokens exercise the text parser beyond the
// first byte it rejects.
TEST(Colmap, RandomTokensNeverCrash) {
  const char* const tokens[] = {"1",    "0",   "-1",   "4294967296", "18446744073709551615",
                                "1e308", "1e999", "nan", "inf",       "-0",
                                "0.5",  "PINHOLE", "FULL_OPENCV", "#", "", "3.5", "a.png"};
  ScratchDir dir;
  WriteSmallModel(dir.path());
  std::mt19937_64 rng(99);
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    const std::string original = ReadFileBytes(dir / name);
    for (int trial = 0; trial < 150; ++trial) {
      std::string text = original;
      for (int line = static_cast<int>(rng() % 4); line >= 0; --line) {
        for (int t = static_cast<int>(rng() % 16); t >= 0; --t) {
          text += tokens[rng() % std::size(tokens)];
          text += ' ';
        }
        text += '\n';
      }
      WriteFileBytes(dir / name, text);
      TryRead(dir.path(), ColmapFormat::kText,
              std::string(name) + " token trial " + std::to_string(trial));
    }
    WriteFileBytes(dir / name, original);
  }
}

// The message of the FormatError that reading `dir` throws.
std::string ErrorOf(const fs::path& dir, ColmapFormat format) {
  try {
    if (format == ColmapFormat::kText) {
      ReadColmapText(dir);
    } else {
      ReadColmapBinary(dir);
    }
  } catch (const FormatError& e) {
    return e.what();
  }
  return "(no FormatError)";
}

std::string TextError(const std::string& cameras, const std::string& images,
                      const std::string& points) {
  ScratchDir dir;
  WriteFileBytes(dir / "cameras.txt", cameras);
  WriteFileBytes(dir / "images.txt", images);
  WriteFileBytes(dir / "points3D.txt", points);
  return ErrorOf(dir.path(), ColmapFormat::kText);
}

const char kHeader[] = "# a\n# b\n# c\n";
const char kCamera[] = "1 PINHOLE 640 480 500 500 320.5 240.5\n";

TEST(Colmap, TextErrorsNameFileLineAndExpectation) {
  auto contains = [](const std::string& message, const std::string& part) {
    return message.find(part) != std::string::npos;
  };
  std::string m = TextError(std::string(kHeader) + "1 PINHOLE 640 480 500 500 320\n", "", "");
  EXPECT_TRUE(contains(m, "cameras.txt:4: ") && contains(m, "PINHOLE takes 4 parameters, got 3"))
      << m;
  m = TextError("1 FISHEYE 640 480 500 320 240\n", "", "");
  EXPECT_TRUE(contains(m, "cameras.txt:1: ") && contains(m, "unknown camera model 'FISHEYE'")) << m;
  m = TextError("1 PINHOLE -640 480 500 500 320 240\n", "", "");
  EXPECT_TRUE(contains(m, "cameras.txt:1: ") && contains(m, "positive width")) << m;
  m = TextError("1 PINHOLE 640 480 500 nan 320 240\n", "", "");
  EXPECT_TRUE(contains(m, "cameras.txt:1: ") && contains(m, "finite number")) << m;
  m = TextError("1 FULL_OPENCV 640 480 500 500 320 240 0 0 0 0 0 0.1 0 0\n", "", "");
  EXPECT_TRUE(contains(m, "cameras.txt:1: ") && contains(m, "k4, k5, k6 must be 0")) << m;
  m = TextError(std::string(kCamera) + kCamera, "", "");
  EXPECT_TRUE(contains(m, "cameras.txt:2: ") && contains(m, "duplicate CAMERA_ID 1")) << m;
  m = TextError(kCamera, std::string(kHeader) + "1 1 0 0 0 0 0 0 1 a.png\n1 2 x\n", "");
  EXPECT_TRUE(contains(m, "images.txt:5: ") && contains(m, "POINT3D_ID")) << m;
  m = TextError(kCamera, "1 1 0 0 0 0 0 zero 1 a.png\n\n", "");
  EXPECT_TRUE(contains(m, "images.txt:1: ") && contains(m, "'zero'")) << m;
  m = TextError(kCamera, "1 1 0 0 0 0 0 0 1\n\n", "");
  EXPECT_TRUE(contains(m, "images.txt:1: ") && contains(m, "NAME")) << m;
  m = TextError(kCamera, "", "# x\n1 0 0 0 1 2 3 0\n1 0 0 0 1 2 3 0\n");
  EXPECT_TRUE(contains(m, "points3D.txt:3: ") && contains(m, "duplicate POINT3D_ID 1")) << m;
  m = TextError(kCamera, "", "1 0 0 0 1 2 256 0\n");
  EXPECT_TRUE(contains(m, "points3D.txt:1: ") && contains(m, "R G B")) << m;
  m = TextError(kCamera, "", "1 0 0 0 1 2 3 0 5\n");
  EXPECT_TRUE(contains(m, "points3D.txt:1: ") && contains(m, "POINT2D_IDX")) << m;
}

// Overwrites 8 bytes at `offset` of a file with a little-endian value.
void Poke(const fs::path& path, std::size_t offset, std::uint64_t value, int size) {
  std::string bytes = ReadFileBytes(path);
  for (int i = 0; i < size; ++i) bytes[offset + i] = static_cast<char>(value >> (8 * i));
  WriteFileBytes(path, bytes);
}

TEST(Colmap, BinaryErrorsNameFileOffsetAndExpectation) {
  auto check = [](const char* file, std::size_t offset, std::uint64_t value, int size,
                  const std::string& expected) {
    ScratchDir dir;
    WriteColmapModel(SmallModel(), dir.path(), ColmapFormat::kBinary);
    Poke(dir / file, offset, value, size);
    const std::string m = ErrorOf(dir.path(), ColmapFormat::kBinary);
    EXPECT_NE(m.find(std::string(file) + ": at byte "), std::string::npos) << m;
    EXPECT_NE(m.find(expected), std::string::npos) << m;
  };
  check("cameras.bin", 12, 5, 4, "at byte 12: unknown camera model id 5");
  check("cameras.bin", 0, 1ull << 60, 8, "num_cameras 1152921504606846976 exceeds");
  check("cameras.bin", 16, 0, 8, "at byte 16: camera 3: expected a positive width");
  check("images.bin", 0, 1000, 8, "num_images 1000 exceeds");
  check("images.bin", 12, 0x7ff0000000000000ull, 8, "at byte 12: expected qvec to be finite");
  check("points3D.bin", 0, 0, 8, "at byte 8: expected the end of the file");

  // A count that fits, then a record cut short: the last camera parameter.
  ScratchDir dir;
  WriteColmapModel(SmallModel(), dir.path(), ColmapFormat::kBinary);
  const std::string cameras = ReadFileBytes(dir / "cameras.bin");
  WriteFileBytes(dir / "cameras.bin", cameras.substr(0, cameras.size() - 3));
  const std::string m = ErrorOf(dir.path(), ColmapFormat::kBinary);
  const std::string expected = "cameras.bin: at byte " + std::to_string(cameras.size() - 8) +
                               ": file truncated: expected camera parameter (8 bytes), 5 left";
  EXPECT_NE(m.find(expected), std::string::npos) << m;
}

TEST(Colmap, CrossReferencesAreValidated) {
  // Image 1 uses camera 2, which does not exist.
  const std::string m = TextError(kCamera, "1 1 0 0 0 0 0 0 2 a.png\n\n", "");
  EXPECT_NE(m.find("camera 2"), std::string::npos) << m;
}

// Quaternions printed with 7 digits (norm off 1 by ~1e-6) load with one
// warning and are normalised; a norm off by 1e-2 is refused naming the file
// and the image; rigs/frames files of COLMAP 3.12+ are named in a warning.
TEST(Colmap, RoundedQuaternionsAreNormalisedWithOneWarning) {
  ScratchDir dir;
  WriteFileBytes(dir / "cameras.txt", "1 PINHOLE 100 80 90 91 50 40\n");
  WriteFileBytes(dir / "points3D.txt", "");
  WriteFileBytes(dir / "images.txt",
                 "1 0.7071068 0 0.7071068 0 0 0 0 1 a.png\n\n"  // norm 1 + 2.7e-8: rounding, kept
                 "2 0.5000012 0.5 0.5 0.5 0 0 0 1 b.png\n\n"     // norm 1 + 6e-7
                 "3 0.999999 0 0 0 0 0 0 1 c.png\n\n");           // norm 1 − 1e-6
  {
    testing::LogCapture log;
    const SparseModel model = ReadColmapModel(dir.path());
    const std::string text = log.text();
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
    EXPECT_NE(text.find("images.txt: 2 of 3 quaternions are of unit length only to 1.0e-06 (the largest, image 3 "
                        "'c.png')"),
              std::string::npos)
        << text;
    EXPECT_NEAR(model.images.at(2).qvec.norm(), 1, 1e-15);
    EXPECT_NEAR(model.images.at(3).qvec.norm(), 1, 1e-15);
    EXPECT_EQ(model.images.at(1).qvec, Vec4d(0.7071068, 0, 0.7071068, 0));
  }
  WriteFileBytes(dir / "frames.txt", "# COLMAP 3.12\n");
  WriteFileBytes(dir / "rigs.txt", "# COLMAP 3.12\n");
  {
    testing::LogCapture log;
    ReadColmapModel(dir.path());
    EXPECT_NE(log.text().find("rigs.txt, frames.txt (COLMAP 3.12+ rigs and frames) not read"), std::string::npos)
        << log.text();
  }
  WriteFileBytes(dir / "images.txt", "1 1.01 0 0 0 0 0 0 1 a.png\n\n");
  try {
    ReadColmapModel(dir.path());
    FAIL() << "accepted a quaternion of norm 1.01";
  } catch (const GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("images.txt: image 1 'a.png': the quaternion's norm is 1.010000"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace v2m::io
