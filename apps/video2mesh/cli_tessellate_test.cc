// End-to-end tests of `video2mesh tessellate` on a tiny dataset the test
// writes: two nadir frames of a flat ground, 64 × 48 pixels.
#include "v2m/core/depth_map.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/ply.h"
#include "v2m/io/projection_matrices.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <set>

namespace v2m {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

constexpr int kW = 64, kH = 48;
constexpr double kF = 60, kHeight = 10;

std::string Cli() { return testing::CliPath().string() + " --progress none"; }

// images/f<i>.png, pm/f<i>.projmatrix, depth/f<i>.depth.bin: cameras 10 m
// above z = 0 looking down, 2 m apart in x.
void MakeDataset(const fs::path& root) {
  std::vector<io::FrameProjection> frames;
  fs::create_directories(root / "images");
  for (int i = 0; i < 2; ++i) {
    const std::string name = testing::Numbered("f", i);
    Mat3d K;
    K << kF, 0, 0.5 * (kW - 1), 0, kF, 0.5 * (kH - 1), 0, 0, 1;
    const Mat3d R = Vec3d(1, -1, -1).asDiagonal();
    const Vec3d C(2.0 * i, 0, kHeight);
    Mat34d Rt;
    Rt << R, -R * C;
    frames.push_back({name, K * Rt, {}, {}, {}});
    cv::Mat image(kH, kW, CV_8UC3);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) image.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 4, y * 5, 100 + 50 * i);
    cv::imwrite((root / "images" / (name + ".png")).string(), image);
    DepthMap depth(kW, kH);
    for (float& d : depth.depth()) d = static_cast<float>(kHeight);
    io::WriteDepthMap(root / "depth" / (name + ".depth.bin"), depth);
  }
  io::WriteProjMatrixDir(frames, root / "pm");
}

std::string Args(const fs::path& root, const fs::path& out, const std::string& fusion = "lift") {
  return " tessellate --depth " + (root / "depth").string() + " --images " + (root / "images").string() +
         " --poses projmatrix:" + (root / "pm").string() + " --out " + out.string() + " --fusion " + fusion;
}

TEST(CliTessellate, WritesFrameMeshesFusedMeshAndSummary) {
  testing::ScratchDir dir;
  MakeDataset(dir.path());
  for (const std::string fusion : {"lift", "filter", "none"}) {
    SCOPED_TRACE(fusion);
    const fs::path out = dir / ("out-" + fusion);
    std::string log;
    ASSERT_EQ(RunCommand(Cli() + Args(dir.path(), out, fusion) + " --duplication 0.05", &log), 0) << log;
    EXPECT_NE(log.find("kept"), std::string::npos) << log;
    EXPECT_NE(log.find("redundant"), std::string::npos) << log;
    const TriangleMesh fused = io::ReadPly(out / "fused.ply");
    EXPECT_GT(fused.faces.size(), 0u);
    EXPECT_EQ(fused.colors.size(), fused.vertices.size());
    for (const Vec3f& v : fused.vertices) EXPECT_NEAR(v.z(), 0, 1e-4);
    EXPECT_GT(io::ReadPly(out / "frames" / "f0.ply").faces.size(), 0u);
    std::ifstream in(out / "summary.json");
    const nlohmann::json summary = nlohmann::json::parse(in);
    const auto& t = summary["totals"];
    EXPECT_EQ(t["frames"], 2);
    EXPECT_EQ(t["kept"].get<int>() + t["redundant"].get<int>() + t["occluded"].get<int>() +
                  t["unreliable"].get<int>() + t["uncertain"].get<int>(),
              t["triangles_in"].get<int>());
    EXPECT_EQ(summary["fused"]["faces"].get<std::size_t>(), fused.faces.size());
    // Nothing but the documented outputs (no temporary files left).
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(out)) names.insert(fs::relative(e.path(), out).string());
    EXPECT_EQ(names, (std::set<std::string>{"frames", "frames/f0.ply", "frames/f1.ply", "fused.ply", "summary.json"}));
  }
}

// Volume fusion of the two frames: one flat surface at the ground (z = 0,
// within a voxel), cleaned to the budget, with the volume's figures in the
// summary; no frame meshes (the volume has none).
TEST(CliTessellate, VolumeFusionGivesOneCleanSurface) {
  testing::ScratchDir dir;
  MakeDataset(dir.path());
  const fs::path out = dir / "out-volume";
  std::string log;
  ASSERT_EQ(RunCommand(Cli() + Args(dir.path(), out, "volume") + " --clean --max-faces 200 --duplication 0.05", &log), 0)
      << log;
  const TriangleMesh fused = io::ReadPly(out / "fused.ply");
  EXPECT_GT(fused.faces.size(), 20u);
  EXPECT_LE(fused.faces.size(), 200u);
  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  const double voxel = summary["volume"]["voxel_size"];
  EXPECT_NEAR(voxel, 2 * kHeight / kF, 1e-9);  // 2 px at the median depth
  for (const Vec3f& v : fused.vertices) EXPECT_NEAR(v.z(), 0, 0.5 * voxel);
  EXPECT_EQ(summary["cleanup"]["components_out"], 1);
  EXPECT_LT(summary["duplicated_surface"][0]["mean_layers_by_face"].get<double>(), 1.01);
  EXPECT_NE(log.find("clean-up"), std::string::npos) << log;
  // A volume option out of range is bad input.
  EXPECT_EQ(RunCommand(Cli() + Args(dir.path(), dir / "bad", "volume") + " --truncation 0", &log), 2);
  EXPECT_NE(log.find("truncation"), std::string::npos) << log;
}

TEST(CliTessellate, BadInputExitsTwoAndNamesTheProblem) {
  testing::ScratchDir dir;
  MakeDataset(dir.path());
  const fs::path out = dir / "out";
  std::string log;
  // No such depth folder.
  EXPECT_EQ(RunCommand(Cli() + " tessellate --depth /nonexistent/depth --images " + (dir / "images").string() +
                           " --poses projmatrix:" + (dir / "pm").string() + " --out " + out.string(), &log), 2);
  EXPECT_NE(log.find("/nonexistent/depth"), std::string::npos) << log;
  // Unknown fusion mode.
  EXPECT_EQ(RunCommand(Cli() + Args(dir.path(), out, "average"), &log), 2);
  EXPECT_NE(log.find("average"), std::string::npos) << log;
  // A frame without a depth map.
  fs::rename(dir / "depth" / "f1.depth.bin", dir / "f1.depth.bin");
  EXPECT_EQ(RunCommand(Cli() + Args(dir.path(), out), &log), 2);
  EXPECT_NE(log.find("f1"), std::string::npos) << log;
  // A depth map of the wrong size.
  io::WriteDepthMap(dir / "depth" / "f1.depth.bin", DepthMap(kW / 2, kH / 2));
  EXPECT_EQ(RunCommand(Cli() + Args(dir.path(), out), &log), 2);
  EXPECT_NE(log.find("f1.depth.bin"), std::string::npos) << log;
  // A corrupt depth map.
  testing::WriteFileBytes(dir / "depth" / "f1.depth.bin", "64&48&1&garbage");
  EXPECT_EQ(RunCommand(Cli() + Args(dir.path(), out), &log), 2);
  EXPECT_NE(log.find("f1.depth.bin"), std::string::npos) << log;
  // Bad options.
  EXPECT_EQ(RunCommand(Cli() + Args(dir.path(), out) + " --q0 1", &log), 2);
  EXPECT_EQ(RunCommand(Cli() + Args(dir.path(), out) + " --window 0", &log), 2);
  EXPECT_FALSE(fs::exists(out / "fused.ply"));
}

}  // namespace
}  // namespace v2m
