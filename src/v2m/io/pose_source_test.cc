#include "v2m/io/pose_source.h"

#include "v2m/core/error.h"
#include "v2m/io/colmap.h"
#include "v2m/io/projection_matrices.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <random>

namespace v2m::io {
namespace {

namespace fs = std::filesystem;

TEST(PoseSource, ParsesTheThreeForms) {
  EXPECT_EQ(PoseSource::Parse("colmap:a/b").kind, PoseSource::Kind::kColmap);
  EXPECT_EQ(PoseSource::Parse("par:x_par.txt").path, fs::path("x_par.txt"));
  EXPECT_EQ(PoseSource::Parse("projmatrix:dir").ToString(), "projmatrix:dir");
  EXPECT_THROW(PoseSource::Parse("dir"), InvalidArgument);
  EXPECT_THROW(PoseSource::Parse("colmap:"), InvalidArgument);
}

TEST(PairPoses, ByStemThenBySortedOrderThenError) {
  EXPECT_EQ(PairPosesWithImages({"b", "a"}, {"a.png", "b.png"}, "src"), (std::vector<std::size_t>{1, 0}));
  EXPECT_EQ(PairPosesWithImages({"001", "002"}, {"f1.png", "f2.png"}, "src"), (std::vector<std::size_t>{0, 1}));
  try {
    PairPosesWithImages({"001", "002", "003"}, {"f1.png", "f2.png"}, "src");
    FAIL() << "expected an error";
  } catch (const InvalidArgument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("001, 002, 003"), std::string::npos) << message;
    EXPECT_NE(message.find("f1.png, f2.png"), std::string::npos) << message;
  }
}

std::vector<FrameProjection> RandomFrames(int n) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  std::vector<FrameProjection> frames;
  for (int i = 0; i < n; ++i) {
    FrameProjection f;
    f.name = "frame" + std::to_string(i + 1) + ".png";
    Mat3d K;
    K << 800 + g(rng), 0, 320 + g(rng), 0, 790 + g(rng), 240 + g(rng), 0, 0, 1;
    const Mat3d R = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    const Vec3d t(g(rng), g(rng), 5 + g(rng));
    f.K = K;
    f.R = R;
    f.t = t;
    f.P.leftCols<3>() = K * R;
    f.P.col(3) = K * t;
    frames.push_back(f);
  }
  return frames;
}

void WriteImages(const fs::path& dir, int n, int width, int height) {
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i)
    cv::imwrite((dir / ("frame" + std::to_string(i + 1) + ".png")).string(), cv::Mat(height, width, CV_8UC3, cv::Scalar(i, 0, 0)));
}

TEST(ProjMatrix, RoundTripIsExact) {
  testing::ScratchDir dir;
  const auto frames = RandomFrames(12);
  WriteProjMatrixDir(frames, dir / "pm");
  const auto back = ReadProjMatrixDir(dir / "pm");
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(back[i].name, fs::path(frames[i].name).stem().string());  // natural order: frame2 before frame10
    EXPECT_EQ(back[i].P, frames[i].P);
  }
}

TEST(Par, RoundTripIsExact) {
  testing::ScratchDir dir;
  const auto frames = RandomFrames(5);
  WriteMiddleburyPar(frames, dir / "x_par.txt");
  const auto back = ReadMiddleburyPar(dir / "x_par.txt");
  ASSERT_EQ(back.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(back[i].name, frames[i].name);
    EXPECT_EQ(*back[i].K, *frames[i].K);
    EXPECT_EQ(*back[i].R, *frames[i].R);
    EXPECT_EQ(*back[i].t, *frames[i].t);
  }
}

TEST(Par, MalformedLinesNameFileAndLine) {
  testing::ScratchDir dir;
  const fs::path file = dir / "bad_par.txt";
  testing::WriteFileBytes(file, "2\nimg1.png 1 0 0 0 1 0 0 0 1 1 0 0 0 1 0 0 0 1 0 0 1\nimg2.png 1 0 0\n");
  try {
    ReadMiddleburyPar(file);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_par.txt:3:"), std::string::npos) << e.what();
  }
  testing::WriteFileBytes(file, "1\nimg1.png 1 0 0 0 1 0 0 0 1 nan 0 0 0 1 0 0 0 1 0 0 1\n");
  EXPECT_THROW(ReadMiddleburyPar(file), FormatError);
  testing::WriteFileBytes(file, "3\nimg1.png 1 0 0 0 1 0 0 0 1 1 0 0 0 1 0 0 0 1 0 0 1\n");
  EXPECT_THROW(ReadMiddleburyPar(file), FormatError);  // declares 3, has 1
  EXPECT_THROW(ReadMiddleburyPar(dir / "missing_par.txt"), IoError);
}

TEST(LoadPoses, ProjMatrixToColmapKeepsTheCameras) {
  testing::ScratchDir dir;
  const auto frames = RandomFrames(4);
  WriteImages(dir / "images", 4, 64, 48);
  WriteProjMatrixDir(frames, dir / "pm");
  const SparseModel model = LoadPoses(PoseSource::Parse("projmatrix:" + (dir / "pm").string()), dir / "images");
  ASSERT_EQ(model.images.size(), 4u);
  for (const auto& [id, image] : model.images) {
    const Camera camera = model.CameraOf(id);
    EXPECT_EQ(camera.intrinsics.width, 64);
    EXPECT_EQ(camera.intrinsics.height, 48);
    const int index = std::stoi(image.name.substr(5)) - 1;
    const Mat34d P = camera.ProjectionMatrix();
    EXPECT_LT((P - frames[index].P).norm() / P.norm(), 1e-12) << image.name;
  }
  // Through COLMAP text and back: the same projection matrices.
  WritePoses(model, PoseSource::Parse("colmap:" + (dir / "colmap").string()));
  const SparseModel back = LoadPoses(PoseSource::Parse("colmap:" + (dir / "colmap").string()), dir / "images");
  for (const auto& [id, image] : model.images)
    EXPECT_LT((back.CameraOf(id).ProjectionMatrix() - model.CameraOf(id).ProjectionMatrix()).norm(), 1e-9);
}

TEST(LoadPoses, BadPosesAreRejected) {
  testing::ScratchDir dir;
  WriteImages(dir / "images", 1, 32, 32);
  testing::WriteFileBytes(dir / "p_par.txt", "1\nframe1.png 500 0 16 0 500 16 0 0 1 2 0 0 0 1 0 0 0 1 0 0 1\n");
  EXPECT_THROW(LoadPoses(PoseSource::Parse("par:" + (dir / "p_par.txt").string()), dir / "images"), GeometryError);
  testing::WriteFileBytes(dir / "p_par.txt", "2\nframe1.png 500 0 16 0 500 16 0 0 1 1 0 0 0 1 0 0 0 1 0 0 1\n"
                                             "frame9.png 500 0 16 0 500 16 0 0 1 1 0 0 0 1 0 0 0 1 0 0 1\n");
  EXPECT_THROW(LoadPoses(PoseSource::Parse("par:" + (dir / "p_par.txt").string()), dir / "images"), InvalidArgument);
}

// A par file as other tools print it: rotations orthonormal only to ~1.4e-6
// (issue 18: Middlebury's files). They load with one warning that says the
// largest deviation, and the cameras get the nearest rotation.
TEST(LoadPoses, RoundedRotationsAreRepairedWithOneWarning) {
  testing::ScratchDir dir;
  auto frames = RandomFrames(3);
  WriteImages(dir / "images", 3, 32, 32);
  std::vector<Mat3d> exact;
  for (auto& f : frames) {
    exact.push_back(*f.R);
    Mat3d E;
    E << 1.4e-6, -0.3e-6, 0.5e-6, 0.2e-6, -0.9e-6, 0.4e-6, -0.6e-6, 0.1e-6, 0.7e-6;
    f.R = *f.R + E;
  }
  WriteMiddleburyPar(frames, dir / "r_par.txt");
  testing::LogCapture log;
  const SparseModel model = LoadPoses(PoseSource::Parse("par:" + (dir / "r_par.txt").string()), dir / "images");
  const std::string text = log.text();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;  // one warning for the file
  EXPECT_NE(text.find("r_par.txt: 3 of 3 rotations are orthonormal only to "), std::string::npos) << text;
  EXPECT_NE(text.find("e-06"), std::string::npos) << text;  // the deviation, as a number
  for (const auto& [id, image] : model.images) {
    const Mat3d R = image.pose().R;
    EXPECT_LT(RotationDeviation(R), 1e-12) << image.name;
    const int index = std::stoi(image.name.substr(5)) - 1;
    EXPECT_LT((R - exact[index]).cwiseAbs().maxCoeff(), 5e-6) << image.name;
  }
}

TEST(LoadPoses, ARotationOffByMoreThanRoundingIsRefusedWithTheDeviation) {
  testing::ScratchDir dir;
  auto frames = RandomFrames(2);
  WriteImages(dir / "images", 2, 32, 32);
  frames[1].R = 1.01 * *frames[1].R;
  WriteMiddleburyPar(frames, dir / "r_par.txt");
  try {
    LoadPoses(PoseSource::Parse("par:" + (dir / "r_par.txt").string()), dir / "images");
    FAIL() << "accepted a rotation off by 2e-2";
  } catch (const GeometryError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("r_par.txt: frame frame2.png: R is not a rotation: max |RᵀR − I| = 2.0e-02"), std::string::npos)
        << m;
    EXPECT_NE(m.find("det R = 1.030301"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace v2m::io
