// End-to-end tests of `video2mesh run` (the binary) on the two inputs a
// drone or phone user brings besides the frames: poses for a video (paired
// with the decoded frames by frame number), and, without ground truth, what
// gives the structure from motion its scale (poses known for some frames,
// or a known distance between two camera centres); and their bad input.
#include "v2m/io/colmap.h"
#include "v2m/io/pose_source.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

namespace v2m {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

// Camera centres by frame number (the names' last run of digits).
std::map<long long, Vec3d> Centres(const std::string& source) {
  std::map<long long, Vec3d> centres;
  for (const auto& [id, image] : io::LoadPoses(io::PoseSource::Parse(source), {}).images)
    centres[pipeline::FrameNumberInName(image.name)] = image.pose().Center();
  return centres;
}

class RunScaleCli : public ::testing::Test {
 protected:
  // A 16-frame line at constant attitude, as images and as a video.
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir;
    std::string out;
    ASSERT_EQ(RunCommand(Cli() + " synth --frames 16 --size 320x240 --gt-points 1000 --path line --out " +
                             Data().string() + " --video " + Video().string(),
                         &out),
              0)
        << out;
    // The lab's camera (60° field of view), held: a straight line at
    // constant attitude does not determine the focal length.
    std::ofstream(Held()) << R"({"sfm": {"refine_intrinsics": false}})";
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Cli() { return testing::CliPath().string() + " --progress none --log-level warn"; }
  static fs::path Data() { return dir_->path() / "line"; }
  static fs::path Video() { return dir_->path() / "line.avi"; }
  static fs::path Held() { return dir_->path() / "held.json"; }
  static std::string Focal() { return std::to_string(160 / std::tan(30 * M_PI / 180)); }
  static std::string Truth() { return "colmap:" + (Data() / "sparse").string(); }
  // `run` on the images up to the sparse stage, every frame a keyframe.
  static std::string RunSfm(const fs::path& out) {
    return Cli() + " run --images " + (Data() / "images").string() + " --out " + out.string() +
           " --min-parallax 0 --blur-ratio 0 --until sparse --focal " + Focal() + " --config " + Held().string();
  }
  // The ground truth with only some images, renamed by `rename`.
  template <class Keep, class Rename>
  static std::string Subset(const fs::path& dir, Keep keep, Rename rename) {
    SparseModel model = io::LoadPoses(io::PoseSource::Parse(Truth()), {});
    model.points.clear();
    for (auto it = model.images.begin(); it != model.images.end();) {
      if (!keep(pipeline::FrameNumberInName(it->second.name))) {
        it = model.images.erase(it);
        continue;
      }
      it->second.name = rename(it->second.name);
      std::fill(it->second.point3d_ids.begin(), it->second.point3d_ids.end(), kInvalidPoint3DId);
      ++it;
    }
    io::WriteColmapModel(model, dir, io::ColmapFormat::kText);
    return "colmap:" + dir.string();
  }
  static testing::ScratchDir* dir_;
};
testing::ScratchDir* RunScaleCli::dir_ = nullptr;

// The keyframes of the video get the poses whose image names carry their
// frame number (frame_0007.png ↔ frame_000007.png), exactly.
TEST_F(RunScaleCli, PosesForAVideoPairWithTheDecodedFramesByNumber) {
  testing::ScratchDir out;
  std::string log;
  ASSERT_EQ(RunCommand(Cli() + " run --video " + Video().string() + " --poses " + Truth() + " --out " +
                           (out / "w").string() + " --min-parallax 0 --blur-ratio 0 --until sparse 2>&1",
                       &log),
            0)
      << log;
  const SparseModel model = io::LoadPoses(io::PoseSource::Parse("colmap:" + (out / "w" / "sparse").string()), {});
  const auto truth = Centres(Truth());
  ASSERT_EQ(model.images.size(), truth.size());
  for (const auto& [id, image] : model.images) {
    EXPECT_EQ(image.name.rfind("frame_", 0), 0u) << image.name;
    const long long n = pipeline::FrameNumberInName(image.name);
    ASSERT_TRUE(truth.count(n)) << image.name;
    EXPECT_LT((image.pose().Center() - truth.at(n)).norm(), 1e-6) << image.name;
  }
}

// Poses numbered from 1 (ffmpeg's habit) leave the video's frame 0 without
// one: refused, naming it and the rule, and no sparse model is written.
TEST_F(RunScaleCli, VideoPosesCountedFromOneAreRefused) {
  testing::ScratchDir out;
  const std::string shifted = Subset(out / "shifted", [](long long) { return true; }, [](const std::string& name) {
    char renamed[32];
    std::snprintf(renamed, sizeof renamed, "img_%04lld.jpg", pipeline::FrameNumberInName(name) + 1);
    return std::string(renamed);
  });
  std::string log;
  EXPECT_EQ(RunCommand(Cli() + " run --video " + Video().string() + " --poses " + shifted + " --out " +
                           (out / "w").string() + " --min-parallax 0 --blur-ratio 0 --until sparse 2>&1",
                       &log),
            2);
  EXPECT_NE(log.find("keyframe frame 0 of the video has no pose"), std::string::npos) << log;
  EXPECT_NE(log.find("counting from 0"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out / "w" / "sparse" / "images.txt"));
}

// The structure from motion takes the scale of a known distance: the two
// named centres end up that far apart, and every other distance along the
// line scales with them (the truth's, to the accuracy of the SfM).
TEST_F(RunScaleCli, AKnownDistanceGivesTheModelItsScale) {
  testing::ScratchDir out;
  const auto truth = Centres(Truth());
  const double d = (truth.at(0) - truth.at(15)).norm();
  std::string log;
  ASSERT_EQ(RunCommand(RunSfm(out / "w") + " --known-distance frame_0000.png 15 " + std::to_string(d) + " 2>&1", &log),
            0)
      << log;
  const auto model = Centres("colmap:" + (out / "w" / "sparse").string());
  EXPECT_NEAR((model.at(0) - model.at(15)).norm(), d, 1e-5 * d);
  EXPECT_NEAR((model.at(0) - model.at(7)).norm(), (truth.at(0) - truth.at(7)).norm(), 0.01 * d);
  const auto s = nlohmann::json::parse(testing::ReadFileBytes(out / "w" / "sparse" / "sfm.json"));
  EXPECT_EQ(s["known_distance"]["frames"][1], "frame_0015.png");
  EXPECT_NE(s["scale"].get<std::string>().find("known distance"), std::string::npos);
}

// Poses known for 4 of the 16 frames put the whole model into their frame:
// every camera lands where the truth has it.
TEST_F(RunScaleCli, PosesForSomeFramesGiveTheModelTheirFrameAndScale) {
  testing::ScratchDir out;
  const std::string some = Subset(out / "some", [](long long n) { return n % 5 == 0; },
                                  [](const std::string& name) { return name; });
  std::string log;
  ASSERT_EQ(RunCommand(RunSfm(out / "w") + " --align-poses " + some + " 2>&1", &log), 0) << log;
  const auto truth = Centres(Truth());
  const double length = (truth.at(0) - truth.at(15)).norm();
  const auto model = Centres("colmap:" + (out / "w" / "sparse").string());
  ASSERT_EQ(model.size(), truth.size());
  for (const auto& [n, c] : model) EXPECT_LT((c - truth.at(n)).norm(), 0.01 * length) << "frame " << n;
}

TEST_F(RunScaleCli, BadScaleInputExitsTwoAndNamesTheProblem) {
  testing::ScratchDir out;
  const std::string images = " --images " + (Data() / "images").string() + " --out " + (out / "w").string();
  struct Case {
    std::string arguments, expect;
  };
  const std::vector<Case> cases = {
      {images + " --known-distance frame_0000.png frame_0015.png -3", "the distance must be positive"},
      {images + " --known-distance frame_0000.png frame_0015.png far", "'far' is not a number"},
      {images + " --known-distance a b 1 --align-poses " + Truth(), "one of --align-poses and --known-distance"},
      {images + " --poses " + Truth() + " --known-distance a b 1", "with --poses there is none"},
      {images + " --gt " + Data().string() + " --align-poses " + Truth(), "aligned to the ground truth's cameras"},
      {images + " --poses " + Truth() + " --focal 300", "with --poses the cameras are given"},
      {" --video " + Video().string() + " --out " + (out / "v").string() + " --poses par:/nonexistent_par.txt",
       "with --video the poses must be a COLMAP model"},
      {images + " --align-poses colmap:/nonexistent/sparse", "/nonexistent/sparse"},
  };
  for (const Case& c : cases) {
    std::string log;
    EXPECT_EQ(RunCommand(Cli() + " run" + c.arguments + " 2>&1", &log), 2) << c.arguments << "\n" << log;
    EXPECT_NE(log.find(c.expect), std::string::npos) << c.arguments << "\n" << log;
    EXPECT_FALSE(fs::exists(out / "w")) << c.arguments;
  }
  // A frame that is not a keyframe is named when the sfm stage looks it up.
  std::string log;
  EXPECT_EQ(RunCommand(RunSfm(out / "k") + " --known-distance frame_0000.png frame_0099.png 5 2>&1", &log), 2);
  EXPECT_NE(log.find("frame_0099.png is not one of the 16 keyframes"), std::string::npos) << log;
}

}  // namespace
}  // namespace v2m
