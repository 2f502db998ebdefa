#include "v2m/pipeline/frames_stage.h"

#include "v2m/core/error.h"
#include "v2m/io/image_io.h"
#include "v2m/pipeline/test_views.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <fstream>

namespace v2m::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Texture;
using testing::View;
using v2m::testing::ScratchDir;

// shift (px), blur: 0, 0.4 (duplicate), 12, 12 blurred, 24 — keyframes 0, 2, 4.
std::vector<cv::Mat> Sequence() {
  const cv::Mat t = Texture();
  return {View(t, 0), View(t, 0.4), View(t, 12), View(t, 12, 0, 3), View(t, 24)};
}

std::vector<std::string> FilesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

KeyframeOptions Options() {
  KeyframeOptions o;
  o.min_parallax_px = 5;
  return o;
}

TEST(FramesStage, WritesTheKeyframesOfAnImageFolderAndTheirDecisions) {
  ScratchDir dir;
  const auto frames = Sequence();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    io::WriteImage(dir / ("images/v" + std::to_string(i + 1) + ".jpg"), frames[i]);
  }
  auto runner =
      std::make_unique<StageRunner>(Workspace::Open(dir / "work"), json{{"images", (dir / "images").string()}}, json{});
  runner->Add(MakeFramesStage({dir / "images", {}, {}}, Options()));
  runner->Run();
  EXPECT_EQ(FilesIn(dir / "work/frames"),
            (std::vector<std::string>{"keyframes.json", "v1.png", "v3.png", "v5.png"}));
  // The PNG holds the decoded JPEG exactly.
  const cv::Mat original = io::ReadImage(dir / "images/v3.jpg");
  EXPECT_EQ(cv::norm(io::ReadImage(dir / "work/frames/v3.png"), original, cv::NORM_INF), 0);

  std::ifstream in(dir / "work/frames/keyframes.json");
  const json decisions = json::parse(in)["frames"];
  ASSERT_EQ(decisions.size(), 5u);
  EXPECT_EQ(decisions[1]["reason"], "too little parallax");
  EXPECT_EQ(decisions[3]["reason"], "blurred");
  EXPECT_EQ(decisions[3]["output"], "");
  EXPECT_EQ(decisions[2]["source"], "v3.jpg");
  EXPECT_NEAR(decisions[2]["parallax_px"].get<double>(), 12.0, 0.3);  // JPEG noise
  EXPECT_TRUE(decisions[0]["parallax_px"].is_null());

  // Same inputs and options: skipped. Another threshold: rerun.
  EXPECT_EQ(runner->Run()[0].action, StageAction::kSkipped);
  runner.reset();  // releases the workspace (its lock)
  KeyframeOptions stricter = Options();
  stricter.min_parallax_px = 20;
  StageRunner again(Workspace::Open(dir / "work"), {{"images", (dir / "images").string()}}, {});
  again.Add(MakeFramesStage({dir / "images", {}, {}}, stricter));
  EXPECT_EQ(again.Run()[0].action, StageAction::kRan);
  EXPECT_EQ(FilesIn(dir / "work/frames"),
            (std::vector<std::string>{"keyframes.json", "v1.png", "v5.png"}));
}

TEST(FramesStage, SelectsKeyframesOfAVideo) {
  ScratchDir dir;
  const fs::path video = dir / "flight.avi";
  {
    // Each view twice, like a video at twice the needed frame rate.
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                           cv::Size(320, 240));
    ASSERT_TRUE(writer.isOpened());
    for (const cv::Mat& frame : Sequence()) {
      writer.write(frame);
      writer.write(frame);
    }
  }
  StageRunner runner(Workspace::Open(dir / "work"), {{"video", video.string()}}, {});
  runner.Add(MakeFramesStage({{}, video, {}}, Options()));
  runner.Run();
  EXPECT_EQ(FilesIn(dir / "work/frames"),
            (std::vector<std::string>{"frame_000000.png", "frame_000004.png", "frame_000008.png",
                                      "keyframes.json"}));
}

TEST(FramesStage, OptionsRoundTripAndBadOptions) {
  KeyframeOptions o;
  o.blur_ratio = 0.3;
  o.max_corners = 123;
  const KeyframeOptions back = KeyframeOptionsFromJson(ToJson(o));
  EXPECT_EQ(back.blur_ratio, 0.3);
  EXPECT_EQ(back.max_corners, 123);
  EXPECT_EQ(KeyframeOptionsFromJson(json::object()).min_parallax_px, KeyframeOptions{}.min_parallax_px);
  EXPECT_THROW(KeyframeOptionsFromJson({{"blur", 0.3}}), InvalidArgument);
  EXPECT_THROW(KeyframeOptionsFromJson({{"max_corners", 1.5}}), InvalidArgument);
  EXPECT_THROW(KeyframeOptionsFromJson({{"blur_ratio", 2.0}}), InvalidArgument);
  EXPECT_THROW(MakeFramesStage({}, o), InvalidArgument);
}

TEST(FramesStage, FramesOfDifferentSizesAreRefusedNamingFileAndSizes) {
  ScratchDir dir;
  const auto frames = Sequence();
  io::WriteImage(dir / "images/v1.png", frames[0]);
  io::WriteImage(dir / "images/v2.png", frames[2]);
  cv::Mat small;
  cv::resize(frames[4], small, cv::Size(frames[4].cols / 2, frames[4].rows / 2));
  io::WriteImage(dir / "images/v3.png", small);
  StageRunner runner(Workspace::Open(dir / "work"), json{{"images", (dir / "images").string()}}, json{});
  runner.Add(MakeFramesStage({dir / "images", {}, {}}, Options()));
  try {
    runner.Run();
    FAIL() << "frames of two sizes were accepted";
  } catch (const InvalidArgument& e) {
    const std::string expected = "v3.png is " + std::to_string(small.cols) + "x" + std::to_string(small.rows) +
                                 ", but v1.png (the first frame) is " + std::to_string(frames[0].cols) + "x" +
                                 std::to_string(frames[0].rows);
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "work/frames/keyframes.json"));
}

// The number poses for a video pair by: the last run of digits of the stem,
// whatever the padding, prefix or extension; none → -1.
TEST(FramesStage, FrameNumberInNameIsTheLastRunOfDigitsOfTheStem) {
  EXPECT_EQ(FrameNumberInName("frame_000012.png"), 12);
  EXPECT_EQ(FrameNumberInName("frame 12"), 12);
  EXPECT_EQ(FrameNumberInName("12.jpg"), 12);
  EXPECT_EQ(FrameNumberInName("cam2/shot_0003_v7.png"), 7);
  EXPECT_EQ(FrameNumberInName("img0.2024.jpg"), 2024);  // the stem is img0.2024
  EXPECT_EQ(FrameNumberInName("frame_0000.png"), 0);
  EXPECT_EQ(FrameNumberInName("still.png"), -1);
  EXPECT_EQ(FrameNumberInName("f_1234567890123456789012.png"), -1);
}

}  // namespace
}  // namespace v2m::pipeline
