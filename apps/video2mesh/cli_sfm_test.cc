// End-to-end tests of `video2mesh sfm` (the binary) on a synthetic flight (a line):
// every frame registered, poses matching the ground truth after alignment,
// a COLMAP model that `info` reads; and bad input (exit 2, the problem named).
#include "v2m/io/colmap.h"
#include "v2m/io/image_io.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <map>

namespace v2m {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

class SfmCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir;
    std::string out;
    ASSERT_EQ(RunCommand(Cli() + " --log-level warn synth --frames 16 --size 320x240 --gt-points 1000 --path line --out " +
                             Data().string(),
                         &out),
              0)
        << out;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Cli() { return testing::CliPath().string() + " --progress none"; }
  static fs::path Data() { return dir_->path() / "urban"; }
  static std::string Sfm(const std::string& images, const std::string& out) {
    return Cli() + " sfm --images " + images + " --out " + out;
  }
  static testing::ScratchDir* dir_;
};
testing::ScratchDir* SfmCli::dir_ = nullptr;

TEST_F(SfmCli, RegistersEveryFrameOfAFlightAndMatchesTheTruth) {
  testing::ScratchDir out;
  // The lab's camera (60° horizontal field of view), held: a straight line
  // at constant attitude does not determine the focal length.
  const double focal = 160 / std::tan(30 * M_PI / 180);
  std::string log;
  ASSERT_EQ(RunCommand(Sfm((Data() / "images").string(), (out / "sfm").string()) + " --focal " +
                           std::to_string(focal) + " --no-refine-intrinsics --reference colmap:" + (Data() / "sparse").string(),
                       &log),
            0)
      << log;
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt", "sfm.json"})
    EXPECT_TRUE(fs::exists(out / "sfm" / name)) << name;
  const auto s = nlohmann::json::parse(testing::ReadFileBytes(out / "sfm" / "sfm.json"));
  EXPECT_EQ(s["frames"], 16);
  EXPECT_EQ(s["registered"], 16);
  EXPECT_GT(s["points"].get<int>(), 500);
  EXPECT_LT(s["reprojection_error"]["mean_px"].get<double>(), 0.5);
  EXPECT_LT(s["reference"]["rotation_deg"]["median"].get<double>(), 0.2);
  EXPECT_LT(s["reference"]["centre_percent"]["median"].get<double>(), 0.5);
  EXPECT_NEAR(s["intrinsics"]["f"].get<double>(), focal, 1e-3);
  for (const auto& frame : s["per_frame"]) EXPECT_GT(frame["points"].get<int>(), 50) << frame["name"];
  // The model is a COLMAP model other commands read, in the truth's frame.
  EXPECT_EQ(RunCommand(Cli() + " info " + (out / "sfm").string(), &log), 0) << log;
  EXPECT_NE(log.find("16"), std::string::npos) << log;
}

// Camera centres by image name.
std::map<std::string, Vec3d> CentresOf(const fs::path& model) {
  std::map<std::string, Vec3d> c;
  for (const auto& [id, image] : io::ReadColmapModel(model).images) c[image.name] = image.pose().Center();
  return c;
}

TEST_F(SfmCli, AKnownDistanceBetweenTwoCentresGivesTheScale) {
  testing::ScratchDir out;
  const double focal = 160 / std::tan(30 * M_PI / 180);
  const auto truth = CentresOf(Data() / "sparse");
  const double d = 7.5;  // not the truth's: the model must take this scale, not the synthetic one
  std::string log;
  // Frames named three ways: file name, stem and frame number.
  ASSERT_EQ(RunCommand(Sfm((Data() / "images").string(), (out / "sfm").string()) + " --focal " +
                           std::to_string(focal) + " --no-refine-intrinsics --known-distance frame_0000.png 15 " +
                           std::to_string(d) + " 2>&1",
                       &log),
            0)
      << log;
  const auto c = CentresOf(out / "sfm");
  ASSERT_EQ(c.size(), 16u) << log;
  EXPECT_NEAR((c.at("frame_0000.png") - c.at("frame_0015.png")).norm(), d, 1e-5 * d);
  // Every other distance in the same scale: the truth's, times d over the truth's 0–15 distance.
  const double scale = d / (truth.at("frame_0000.png") - truth.at("frame_0015.png")).norm();
  const double d07 = (truth.at("frame_0000.png") - truth.at("frame_0007.png")).norm() * scale;
  EXPECT_NEAR((c.at("frame_0000.png") - c.at("frame_0007.png")).norm(), d07, 0.01 * d07);
  const std::string images = (Data() / "images").string(), o = (out / "bad").string();
  const struct {
    std::string arguments, expect;
  } cases[] = {
      {" --known-distance frame_0000.png frame_0099.png 5", "frame_0099.png is not one of the 16 frames"},
      {" --known-distance frame_0000 15 five", "'five' is not a number"},
      {" --known-distance frame_0000 15 -2", "must be positive"},
      {" --known-distance frame_0000 15 2 --reference colmap:" + (Data() / "sparse").string(), "give one of"},
  };
  for (const auto& bad : cases) {
    EXPECT_EQ(RunCommand(Sfm(images, o) + bad.arguments + " 2>&1", &log), 2) << bad.arguments << "\n" << log;
    EXPECT_NE(log.find(bad.expect), std::string::npos) << bad.arguments << "\n" << log;
  }
  EXPECT_FALSE(fs::exists(out / "bad" / "sfm.json"));
}

// A ring of photos 24° apart (the lab's orbit with 15 frames, as the
// Middlebury temple's 22.5°): KLT loses its tracks between the first frames,
// so the descriptor front end takes over (auto), matches every pair, orders
// the frames along the ring and registers all of them, with the focal length
// self-calibrated from the default guess.
TEST(SfmCliRing, AnImageSetThatIsNotAVideoIsMatchedByDescriptors) {
  testing::ScratchDir dir;
  const std::string cli = testing::CliPath().string() + " --progress none --log-level warn";
  std::string log;
  ASSERT_EQ(RunCommand(cli + " synth --frames 15 --size 320x240 --gt-points 500 --out " + (dir / "ring").string(), &log),
            0)
      << log;
  ASSERT_EQ(RunCommand(cli + " sfm --images " + (dir / "ring" / "images").string() + " --out " +
                           (dir / "sfm").string() + " --reference colmap:" + (dir / "ring" / "sparse").string(),
                       &log),
            0)
      << log;
  const auto s = nlohmann::json::parse(testing::ReadFileBytes(dir / "sfm" / "sfm.json"));
  EXPECT_EQ(s["front_end"]["method"], "descriptors");
  EXPECT_EQ(s["front_end"]["order"].size(), 15u);
  EXPECT_EQ(s["registered"], 15);
  EXPECT_LT(s["reference"]["rotation_deg"]["median"].get<double>(), 0.5);
  EXPECT_LT(s["reference"]["centre_percent"]["median"].get<double>(), 0.5);
  const double focal = 160 / std::tan(30 * M_PI / 180);  // the lab's 60° field of view; the guess is 384
  EXPECT_NEAR(s["intrinsics"]["f"].get<double>(), focal, 0.03 * focal);
  EXPECT_LT(s["reprojection_error"]["mean_px"].get<double>(), 0.5);
}

// `run` without --poses: the sparse stage is structure from motion, aligned
// to --gt's cameras; a rerun skips it; --holdout needs poses.
TEST_F(SfmCli, RunWithoutPosesFindsTheCamerasAndResumes) {
  testing::ScratchDir out;
  const std::string run = Cli() + " run --images " + (Data() / "images").string() + " --out " +
                          (out / "w").string() + " --gt " + Data().string() + " --min-parallax 0 --until sparse";
  std::string log;
  ASSERT_EQ(RunCommand(run + " 2>&1", &log), 0) << log;
  const auto s = nlohmann::json::parse(testing::ReadFileBytes(out / "w" / "sparse" / "sfm.json"));
  EXPECT_EQ(s["registered"], s["frames"]);
  EXPECT_GE(s["frames"].get<int>(), 10);
  EXPECT_LT(s["reference"]["centre_percent"]["median"].get<double>(), 1.0);
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"})
    EXPECT_TRUE(fs::exists(out / "w" / "sparse" / name)) << name;
  ASSERT_EQ(RunCommand(run + " 2>&1", &log), 0) << log;
  EXPECT_NE(log.find("sparse     skipped"), std::string::npos) << log;
  EXPECT_EQ(RunCommand(Cli() + " run --images " + (Data() / "images").string() + " --out " + (out / "h").string() +
                           " --holdout 5 2>&1",
                       &log),
            2);
  EXPECT_NE(log.find("--holdout needs --poses"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out / "h"));
}

TEST_F(SfmCli, BadInputExitsTwoAndNamesTheProblem) {
  testing::ScratchDir out;
  const fs::path images = Data() / "images";
  // One image; two copies of one image (no motion); two sizes.
  fs::create_directories(out / "one");
  fs::copy_file(images / "frame_0000.png", out / "one" / "frame_0000.png");
  fs::create_directories(out / "still");
  for (const char* name : {"a.png", "b.png", "c.png"}) fs::copy_file(images / "frame_0000.png", out / "still" / name);
  fs::create_directories(out / "sizes");
  fs::copy_file(images / "frame_0000.png", out / "sizes" / "frame_0000.png");
  cv::Mat small = io::ReadImage(images / "frame_0001.png");
  cv::resize(small, small, cv::Size(160, 120));
  io::WriteImage(out / "sizes" / "frame_0001.png", small);
  struct Case {
    std::string command, expect;
  };
  const std::string o = (out / "m").string();
  const std::vector<Case> cases = {
      {Sfm("/nonexistent/images", o), "/nonexistent/images"},
      {Sfm((out / "one").string(), o), "at least 2 frames"},
      {Sfm((out / "still").string(), o), "could be reconstructed"},
      {Sfm((out / "sizes").string(), o), "160x120"},
      {Sfm((out / "sizes").string(), o) + " --matcher descriptors", "160x120"},
      {Sfm(images.string(), o) + " --focal -5", "--focal"},
      {Sfm(images.string(), o) + " --reference colmap:/nonexistent/sparse", "/nonexistent/sparse"},
  };
  for (const Case& c : cases) {
    std::string log;
    EXPECT_EQ(RunCommand(c.command + " 2>&1", &log), 2) << c.command << "\n" << log;
    EXPECT_NE(log.find(c.expect), std::string::npos) << c.command << "\n" << log;
  }
  EXPECT_FALSE(fs::exists(out / "m" / "sfm.json"));
}

}  // namespace
}  // namespace v2m
