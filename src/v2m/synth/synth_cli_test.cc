// End-to-end tests of `video2mesh synth`: exit statuses, messages, outputs.
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace v2m {
namespace {

namespace fs = std::filesystem;

int RunCli(const std::string& args, std::string* output) {
  return testing::RunCommand(testing::CliPath().string() + " " + args, output);
}

TEST(SynthCli, WritesADataset) {
  testing::ScratchDir dir;
  std::string out;
  ASSERT_EQ(0, RunCli("--progress none synth --frames 3 --size 96x72 --gt-points 1000 --out " + (dir / "ds").string() +
                          " --video " + (dir / "ds.avi").string(),
                      &out))
      << out;
  EXPECT_TRUE(fs::exists(dir / "ds" / "dataset.json"));
  EXPECT_TRUE(fs::exists(dir / "ds" / "images" / "frame_0002.png"));
  EXPECT_TRUE(fs::exists(dir / "ds" / "sparse" / "points3D.txt"));
  EXPECT_TRUE(fs::exists(dir / "ds" / "depth" / "frame_0000.depth.bin"));
  EXPECT_TRUE(fs::exists(dir / "ds" / "gt" / "mesh.ply"));
  EXPECT_GT(fs::file_size(dir / "ds.avi"), 0u);  // its frames: io's MjpegVideoRoundTrip
  // `info` reads what synth wrote.
  ASSERT_EQ(0, RunCli("info " + (dir / "ds" / "sparse").string(), &out)) << out;
}

TEST(SynthCli, InteriorTakesItsOwnDefaultsUnlessTold) {
  testing::ScratchDir dir;
  std::string out;
  ASSERT_EQ(0, RunCli("--progress none synth --scene interior --frames 2 --gt-points 1000 --no-antialias --fov 65 "
                      "--noise-sigma 1 --out " + (dir / "in").string(),
                      &out))
      << out;
  const auto j = nlohmann::json::parse(testing::ReadFileBytes(dir / "in" / "dataset.json"));
  EXPECT_EQ(j["scene"], "interior");
  EXPECT_EQ(j["path"], "walk");
  EXPECT_EQ(j["width"], 640);  // the scene's size
  EXPECT_EQ(j["height"], 360);
  EXPECT_EQ(j["fov_deg"], 65.0);  // as told
  EXPECT_EQ(j["sensor"]["noise_sigma"], 1.0);
  EXPECT_EQ(j["sensor"]["exposure_jitter"], 0.04);  // the scene's
  EXPECT_EQ(j["sensor"]["motion_blur_px"], 1.5);
  EXPECT_EQ(j["sky_pixels"], 0);  // a closed room
  int glass = 0;
  for (const auto& m : j["materials"]) glass += m["transmittance"].get<double>() > 0;
  EXPECT_EQ(glass, 1);
}

TEST(SynthCli, HouseCloudOnly) {
  testing::ScratchDir dir;
  std::string out;
  ASSERT_EQ(0, RunCli("synth --scene house --noise 0.05 --outliers 0.01 --house-points 2000 --gt-points 1000 --out " +
                       (dir / "h").string(),
                   &out))
      << out;
  EXPECT_TRUE(fs::exists(dir / "h" / "points.ply"));
}

TEST(SynthCli, BadOptionsExitWithStatus2) {
  testing::ScratchDir dir;
  const std::string out_dir = " --out " + (dir / "bad").string();
  struct Case {
    std::string args, message;
  } cases[] = {
      {"synth --scene city" + out_dir, "--scene 'city'"},
      {"synth --frames 1" + out_dir, "--frames 1"},
      {"synth --size 0x480" + out_dir, "--size 0x480"},
      {"synth --size 640" + out_dir, "--size '640'"},
      {"synth --tilt 95" + out_dir, "--tilt"},
      {"synth --path spiral" + out_dir, "--path 'spiral'"},
      {"synth --vignetting 2" + out_dir, "--vignetting"},
      {"synth --outliers 1.5" + out_dir, "--outliers"},
      {"synth --video clip.mp4" + out_dir, "--video 'clip.mp4'"},
      {"synth --video clip.avi --video-fps 0" + out_dir, "--video-fps"},
      {"synth", "--out"},
  };
  for (const Case& c : cases) {
    std::string out;
    EXPECT_EQ(2, RunCli(c.args, &out)) << c.args << "\n" << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << c.args << "\n" << out;
  }
  EXPECT_FALSE(fs::exists(dir / "bad" / "dataset.json"));
}

}  // namespace
}  // namespace v2m
