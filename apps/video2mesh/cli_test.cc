// End-to-end tests of the video2mesh binary on data the tests make.
#include "v2m/core/sparse_model.h"
#include "v2m/io/colmap.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/ply.h"
#include "v2m/core/depth_map.h"
#include "v2m/core/point_cloud.h"
#include "v2m/io/projection_matrices.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <random>

namespace v2m {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

std::string Cli() { return testing::CliPath().string() + " --progress none"; }

TEST(Cli, VersionAndHelpExitZero) {
  std::string out;
  EXPECT_EQ(RunCommand(testing::CliPath().string() + " --version", &out), 0);
  EXPECT_NE(out.find("video2mesh"), std::string::npos);
  for (const char* sub : {"", " info", " convert"}) {
    EXPECT_EQ(RunCommand(testing::CliPath().string() + sub + " --help", &out), 0) << sub;
    EXPECT_NE(out.find("--"), std::string::npos);
  }
}

TEST(Cli, UsageErrorsExitTwo) {
  std::string out;
  EXPECT_EQ(RunCommand(Cli() + " no-such-command", &out), 2);
  EXPECT_EQ(RunCommand(Cli(), &out), 2);  // a subcommand is required
  EXPECT_EQ(RunCommand(Cli() + " --threads 99999 info .", &out), 2);
  EXPECT_NE(out.find("error:"), std::string::npos) << out;
}

TEST(Cli, InfoOnAMissingPathNamesIt) {
  std::string out;
  EXPECT_EQ(RunCommand(Cli() + " info /nonexistent/model", &out), 2);
  EXPECT_NE(out.find("/nonexistent/model"), std::string::npos) << out;
}

TEST(Cli, InfoOnACorruptFileIsBadInputNotACrash) {
  testing::ScratchDir dir;
  testing::WriteFileBytes(dir / "broken.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n");
  std::string out;
  EXPECT_EQ(RunCommand(Cli() + " info " + (dir / "broken.ply").string(), &out), 2) << out;
  EXPECT_NE(out.find("broken.ply"), std::string::npos) << out;
}

TEST(Cli, ConvertPlyAsciiBinaryAsciiIsByteExact) {
  testing::ScratchDir dir;
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0.5f}, {0.1f, 0.2f, 0.3f}};
  mesh.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {7, 8, 9}};
  mesh.faces = {{0, 1, 2}, {1, 3, 2}};
  io::WritePly(dir / "a.ply", mesh, io::PlyFormat::kAscii);
  std::string out;
  ASSERT_EQ(RunCommand(Cli() + " convert " + (dir / "a.ply").string() + " " + (dir / "b.ply").string(), &out), 0) << out;
  EXPECT_EQ(io::ReadPlyHeader(dir / "b.ply").format, io::PlyFormat::kBinaryLittleEndian);
  ASSERT_EQ(RunCommand(Cli() + " convert --ascii " + (dir / "b.ply").string() + " " + (dir / "c.ply").string(), &out), 0) << out;
  EXPECT_EQ(testing::ReadFileBytes(dir / "a.ply"), testing::ReadFileBytes(dir / "c.ply"));
}

// Four frames of a camera moving along x, written as .projmatrix files next
// to 32×24 images.
fs::path MakeProjMatrixDataset(const fs::path& root) {
  std::vector<io::FrameProjection> frames;
  for (int i = 0; i < 4; ++i) {
    Mat3d K;
    K << 40, 0, 15.5, 0, 40, 11.5, 0, 0, 1;
    Mat34d Rt = Mat34d::Zero();
    Rt.leftCols<3>().setIdentity();
    Rt(0, 3) = -0.1 * i;
    frames.push_back({testing::Numbered("f", i), K * Rt, {}, {}, {}});
    fs::create_directories(root / "images");
    cv::imwrite((root / "images" / (testing::Numbered("f", i) + ".png")).string(), cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(i * 40)));
  }
  io::WriteProjMatrixDir(frames, root / "pm");
  return root;
}

TEST(Cli, ConvertPosesProjMatrixToColmapAndBack) {
  testing::ScratchDir dir;
  MakeProjMatrixDataset(dir.path());
  const std::string images = " --images " + (dir / "images").string();
  std::string out;
  ASSERT_EQ(RunCommand(Cli() + " convert --poses projmatrix:" + (dir / "pm").string() + images + " --out colmap:" +
                           (dir / "sparse").string(), &out), 0) << out;
  const SparseModel model = io::ReadColmapModel(dir / "sparse");
  EXPECT_EQ(model.images.size(), 4u);
  EXPECT_EQ(model.cameras.size(), 1u);
  EXPECT_EQ(model.cameras.begin()->second.model, CameraModel::kSimplePinhole);
  ASSERT_EQ(RunCommand(Cli() + " convert --poses colmap:" + (dir / "sparse").string() + images +
                           " --out projmatrix:" + (dir / "pm2").string(), &out), 0) << out;
  const auto a = io::ReadProjMatrixDir(dir / "pm"), b = io::ReadProjMatrixDir(dir / "pm2");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_LT((a[i].P - b[i].P).norm(), 1e-12 * a[i].P.norm());

  ASSERT_EQ(RunCommand(Cli() + " info --json " + (dir / "sparse").string(), &out), 0) << out;
  const auto info = nlohmann::json::parse(out);
  EXPECT_EQ(info["images"], 4);
  EXPECT_EQ(info["image_sizes"][0], "32x24");
  EXPECT_NEAR(info["camera_centres_bbox"]["max"][0].get<double>(), 0.3, 1e-12);
}

TEST(Cli, InfoDescribesImagesDepthMapsAndVideos) {
  testing::ScratchDir dir;
  MakeProjMatrixDataset(dir.path());
  std::string out;
  ASSERT_EQ(RunCommand(Cli() + " info --json " + (dir / "images").string(), &out), 0) << out;
  auto info = nlohmann::json::parse(out);
  EXPECT_EQ(info["kind"], "image folder");
  EXPECT_EQ(info["images"], 4);
  EXPECT_EQ(info["image_sizes"][0], "32x24");

  DepthMap depth(8, 6);
  depth.at(1, 2) = 2.5f;
  depth.at(3, 4) = 7.0f;
  io::WriteDepthMap(dir / "d.depth.bin", depth);
  ASSERT_EQ(RunCommand(Cli() + " info --json " + (dir / "d.depth.bin").string(), &out), 0) << out;
  info = nlohmann::json::parse(out);
  EXPECT_EQ(info["size"], "8x6");
  EXPECT_DOUBLE_EQ(info["density"].get<double>(), 2.0 / 48);
  EXPECT_DOUBLE_EQ(info["depth_max"].get<double>(), 7.0);

  ASSERT_EQ(RunCommand(Cli() + " info --json " + (dir / "pm").string(), &out), 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out)["frames"], 4);

  cv::VideoWriter writer((dir / "v.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(32, 24));
  if (!writer.isOpened()) GTEST_SKIP() << "no video writer backend";
  for (int i = 0; i < 7; ++i) writer.write(cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(30 * i)));
  writer.release();
  ASSERT_EQ(RunCommand(Cli() + " info --json " + (dir / "v.avi").string(), &out), 0) << out;
  info = nlohmann::json::parse(out);
  EXPECT_EQ(info["kind"], "video");
  EXPECT_EQ(info["size"], "32x24");
  EXPECT_EQ(info["frames"], 7);
}

TEST(Cli, ConvertPosesWithMoreFramesThanImagesFails) {
  testing::ScratchDir dir;
  MakeProjMatrixDataset(dir.path());
  fs::remove(dir / "images" / "f3.png");
  std::string out;
  EXPECT_EQ(RunCommand(Cli() + " convert --poses projmatrix:" + (dir / "pm").string() + " --images " +
                           (dir / "images").string() + " --out colmap:" + (dir / "sparse").string(), &out), 2);
  EXPECT_NE(out.find("cannot pair 4 poses with 3 images"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "sparse"));
}

// A small synthetic dataset, its ground truth evaluated against itself, then
// with 1 % of the points and depth pixels made outliers.
class CliEvalTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir;
    std::string out;
    ASSERT_EQ(RunCommand(Cli() + " synth --frames 4 --size 160x120 --gt-points 40000 --out " + Dataset().string(), &out), 0) << out;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Dataset() { return dir_->path() / "ds"; }
  static nlohmann::json Eval(const std::string& args) {
    std::string out;
    const fs::path json = dir_->path() / "eval.json";
    EXPECT_EQ(RunCommand(Cli() + " eval --gt " + Dataset().string() + " " + args + " --json " + json.string(), &out), 0) << out;
    return nlohmann::json::parse(testing::ReadFileBytes(json));
  }
  static testing::ScratchDir* dir_;
};
testing::ScratchDir* CliEvalTest::dir_ = nullptr;

TEST_F(CliEvalTest, GroundTruthAgainstItselfIsPerfect) {
  const auto j = Eval("--depth " + (Dataset() / "depth").string() + " --points " + (Dataset() / "gt/points.ply").string() +
                      " --poses colmap:" + (Dataset() / "sparse").string());
  const auto& depth = j["depth"]["summary"]["all"];
  EXPECT_EQ(depth["density"], 1.0);
  EXPECT_EQ(depth["relative_error"]["max"], 0.0);
  EXPECT_EQ(j["depth"]["summary"]["label_metrics"]["bad"], 0);
  for (const auto& score : j["surface"]["scores"]) {
    EXPECT_EQ(score["precision"], 1.0);
    EXPECT_EQ(score["recall"], 1.0);
    EXPECT_EQ(score["f_score"], 1.0);
  }
  EXPECT_LT(j["poses"]["rotation_deg"]["max"].get<double>(), 1e-9);
  EXPECT_LT(j["poses"]["centre"]["max"].get<double>(), 1e-9);
}

TEST_F(CliEvalTest, OnePercentOutliersReportWhatTheyShould) {
  // Points: 1 % extra points far above the scene (farther than any τ from it).
  PointCloud cloud = io::ReadPlyPointCloud(Dataset() / "gt/points.ply");
  const BoundingBox box = BoundsOf(cloud.positions);
  const std::size_t n = cloud.size(), outliers = n / 100;
  std::mt19937 rng(5);
  for (std::size_t i = 0; i < outliers; ++i) {
    Vec3f p = cloud.positions[rng() % n];
    p.z() = static_cast<float>(box.max.z() + 0.2 * box.Diagonal().norm());
    cloud.positions.push_back(p);
  }
  cloud.normals.clear();
  cloud.colors.clear();
  cloud.confidences.clear();
  io::WritePly(dir_->path() / "noisy.ply", cloud, io::PlyFormat::kBinaryLittleEndian);
  // Depth: 1 % of the pixels of every frame 10 % too far.
  const fs::path depth_dir = dir_->path() / "depth";
  for (const auto& entry : fs::directory_iterator(Dataset() / "depth")) {
    if (!entry.path().string().ends_with(".depth.bin")) continue;
    DepthMap depth = io::ReadDepthMap(entry.path());
    for (std::size_t i = 0; i < depth.depth().size(); i += 100) depth.depth()[i] *= 1.1f;
    io::WriteDepthMap(depth_dir / entry.path().filename(), depth);
  }
  const auto j = Eval("--depth " + depth_dir.string() + " --points " + (dir_->path() / "noisy.ply").string());
  const double precision = static_cast<double>(n) / static_cast<double>(n + outliers);
  for (const auto& score : j["surface"]["scores"]) {
    EXPECT_DOUBLE_EQ(score["precision"].get<double>(), precision);
    EXPECT_DOUBLE_EQ(score["recall"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(score["f_score"].get<double>(), 2 * precision / (precision + 1));
  }
  const auto& depth = j["depth"]["summary"]["all"];
  const double pixels = depth["truth_pixels"].get<double>();
  const double bad = depth["relative_bad"].get<double>();  // ε > 5 %: exactly the perturbed pixels with truth
  EXPECT_NEAR(bad / pixels, 0.01, 0.0005);
  for (const auto& w : depth["within"]) EXPECT_DOUBLE_EQ(w["of_truth"].get<double>(), 1 - bad / pixels);
}

}  // namespace
}  // namespace v2m
