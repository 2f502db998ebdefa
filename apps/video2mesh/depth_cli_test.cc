// End to end: `video2mesh synth` renders a small urban flight with exact
// ground truth, `video2mesh depth` computes multi-view depth maps of two
// reference frames (7 views each), and the result is compared with the
// ground-truth depth. Also the bad inputs of issue 4.
#include "v2m/core/depth_map.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"
#include "v2m/io/ply.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>

namespace v2m {
namespace {

namespace fs = std::filesystem;
using testing::CliPath;
using testing::RunCommand;
using testing::ScratchDir;

std::string Cli() { return CliPath().string() + " --progress none --threads 2 "; }

class DepthCli : public ::testing::Test {
 protected:
  // The default urban orbit, 60 frames at 320×240 without anti-aliasing
  // (≈ 4 s of CPU), rendered once for the suite: consecutive frames have the
  // parallax of a video; 7 frames of the orbit alone would be 50° apart.
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    std::string out;
    ASSERT_EQ(RunCommand(Cli() + "synth --out " + Data().string() + " --size 320x240 --no-antialias --gt-points 1000",
                         &out),
              0)
        << out;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Data() { return *dir_ / "urban"; }
  static ScratchDir* dir_;
};
ScratchDir* DepthCli::dir_ = nullptr;

double FractionWithin(const DepthMap& estimate, const DepthMap& truth, double tolerance) {
  long long n = 0, good = 0;
  for (std::size_t i = 0; i < truth.depth().size(); ++i) {
    const float t = truth.depth()[i], e = estimate.depth()[i];
    if (!(t > 0)) continue;
    ++n;
    good += e > 0 && std::abs(e - t) <= tolerance * t;
  }
  return static_cast<double>(good) / n;
}

TEST_F(DepthCli, SevenViewsMatchTheGroundTruth) {
  ScratchDir out;
  std::string log;
  ASSERT_EQ(RunCommand(Cli() + "depth --images " + (Data() / "images").string() + " --poses colmap:" +
                           (Data() / "sparse").string() + " --out " + out.path().string() + " --frames 29,frame_0030",
                       &log),
            0)
      << log;
  for (const std::string stem : {"frame_0029", "frame_0030"}) {
    const DepthMap estimate = io::ReadDepthMap(out / "depth" / (stem + ".depth.bin"));
    const DepthMap truth = io::ReadDepthMap(Data() / "depth" / (stem + ".depth.bin"));
    ASSERT_EQ(estimate.width(), 320);
    // Measured 80–84 % within 1 % on frames 10, 30, 50 at this size
    // (v2m_bench_dense_multiview; 90 % at 640×480, docs/dense_multiview.md):
    // 75 % leaves room for small changes and still fails for a broken
    // geometry (a sweep with the wrong sign matches nothing).
    EXPECT_GT(FractionWithin(estimate, truth, 0.01), 0.75) << stem;
    EXPECT_GT(FractionWithin(estimate, truth, 0.05), 0.9) << stem;
    DepthMap with_conf = estimate;
    io::ReadConfidenceInto(out / "depth" / (stem + ".conf.bin"), with_conf);
    EXPECT_TRUE(fs::exists(out / "preview" / (stem + ".png")));
    const PointCloud cloud = io::ReadPlyPointCloud(out / "points" / (stem + ".ply"));
    EXPECT_EQ(static_cast<double>(cloud.size()), estimate.Density() * 320 * 240);
    EXPECT_TRUE(cloud.has_colors());
  }
  // The two frames are each other's neighbours: the agreement is reported.
  std::ifstream json_file(out / "depth.json");
  const nlohmann::json report = nlohmann::json::parse(json_file);
  ASSERT_EQ(report.size(), 2u);
  for (const auto& frame : report) {
    EXPECT_EQ(frame["neighbours"].size(), 6u);
    ASSERT_TRUE(frame.contains("agreement"));
    EXPECT_GT(frame["agreement"]["fraction"].get<double>(), 0.8);
  }
}

// The alternative modes end to end: median fusion of pairwise maps (Sec.
// 4.5.2) and per-pixel label windows around the triangulation. Both must
// still match the ground truth, and say in depth.json what they did.
TEST_F(DepthCli, MedianFusionAndLabelWindowsMatchTheGroundTruth) {
  for (const std::string mode : {"--mode median", "--label-window 8"}) {
    ScratchDir out;
    std::string log;
    ASSERT_EQ(RunCommand(Cli() + "depth --images " + (Data() / "images").string() + " --poses colmap:" +
                             (Data() / "sparse").string() + " --out " + out.path().string() + " --frames 30 " + mode +
                             " --no-points",
                         &log),
              0)
        << log;
    const DepthMap estimate = io::ReadDepthMap(out / "depth" / "frame_0030.depth.bin");
    const DepthMap truth = io::ReadDepthMap(Data() / "depth" / "frame_0030.depth.bin");
    // The volume mode's threshold above; median fusion leaves pixels without
    // enough agreeing pairs empty (≈ 6 % at 640×480), hence the lower bar.
    EXPECT_GT(FractionWithin(estimate, truth, 0.01), 0.7) << mode;
    std::ifstream json_file(out / "depth.json");
    const nlohmann::json frame = nlohmann::json::parse(json_file).at(0);
    if (mode == "--mode median") {
      EXPECT_EQ(frame["mode"], "median") << frame.dump();
      EXPECT_EQ(frame["pairwise_maps"], 6) << frame.dump();
    } else {
      EXPECT_LT(frame["evaluated_share"].get<double>(), 0.6) << frame.dump();  // ~22 % at 640×480
    }
  }
}

// --cost-storage recomputed writes the same depth map as stored costs, and
// says so in depth.json (auto's threshold is a unit test of dense).
TEST_F(DepthCli, RecomputedCostsWriteTheStoredDepthMap) {
  std::vector<DepthMap> maps;
  for (const std::string storage : {"stored", "recomputed"}) {
    ScratchDir out;
    std::string log;
    ASSERT_EQ(RunCommand(Cli() + "depth --images " + (Data() / "images").string() + " --poses colmap:" +
                             (Data() / "sparse").string() + " --out " + out.path().string() +
                             " --frames 30 --no-points --cost-storage " + storage,
                         &log),
              0)
        << log;
    maps.push_back(io::ReadDepthMap(out / "depth" / "frame_0030.depth.bin"));
    std::ifstream json_file(out / "depth.json");
    const nlohmann::json frame = nlohmann::json::parse(json_file).at(0);
    EXPECT_EQ(frame["costs"], storage) << storage;
  }
  EXPECT_EQ(maps[0].depth(), maps[1].depth());
  EXPECT_EQ(maps[0].confidence(), maps[1].confidence());
}

TEST_F(DepthCli, BadInputs) {
  ScratchDir out;
  std::string log;
  const std::string base = Cli() + "depth --images " + (Data() / "images").string() + " --poses colmap:" +
                           (Data() / "sparse").string() + " --out " + out.path().string();
  EXPECT_EQ(RunCommand(base + " --frames 99", &log), 2);
  EXPECT_NE(log.find("outside the 60 frames"), std::string::npos) << log;
  EXPECT_EQ(RunCommand(base + " --frames 3 --method gc", &log), 2);
  EXPECT_EQ(RunCommand(base + " --frames 3 --depth-range 50:20", &log), 2);
  EXPECT_NE(log.find("d_min < d_max"), std::string::npos) << log;

  // Images of different sizes.
  ScratchDir images;
  for (const auto& entry : fs::directory_iterator(Data() / "images"))
    fs::copy(entry.path(), images / entry.path().filename().string());
  cv::Mat small = io::ReadImage(images / "frame_0001.png");
  cv::Mat half(small, cv::Rect(0, 0, 160, 120));
  io::WriteImage(images / "frame_0001.png", half.clone());
  EXPECT_EQ(RunCommand(Cli() + "depth --images " + images.path().string() + " --poses colmap:" +
                           (Data() / "sparse").string() + " --out " + out.path().string(),
                       &log),
            2);
  EXPECT_NE(log.find("frame_0001.png"), std::string::npos) << log;

  // Zero baseline: three frames with the same camera and no sparse points.
  ScratchDir same;
  for (int i = 0; i < 3; ++i) {
    const std::string stem = "frame_000" + std::to_string(i);
    fs::copy(Data() / "images" / (stem + ".png"), same / (stem + ".png"));
    std::ofstream(same / (stem + ".projmatrix")) << "200 0 160 0\n0 200 120 0\n0 0 1 0\n";
  }
  const std::string same_base = Cli() + "depth --images " + same.path().string() + " --poses projmatrix:" +
                                same.path().string() + " --out " + out.path().string() + " --frames 1";
  EXPECT_EQ(RunCommand(same_base, &log), 2);  // no points, axes never meet
  EXPECT_NE(log.find("cannot bound the depth range"), std::string::npos) << log;
  EXPECT_EQ(RunCommand(same_base + " --depth-range 10:100", &log), 2);
  EXPECT_NE(log.find("no frame qualifies"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out / "depth" / "frame_0001.depth.bin"));
}

}  // namespace
}  // namespace v2m
