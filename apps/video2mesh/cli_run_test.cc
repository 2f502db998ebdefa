// End-to-end tests of `video2mesh run` (the binary): keyframes and poses into
// a workspace, resuming, and bad input (exit status 2, no partial outputs).
#include "v2m/io/image_io.h"
#include "v2m/pipeline/test_views.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;
using v2m::pipeline::testing::Texture;
using v2m::pipeline::testing::View;
using v2m::testing::CliPath;
using v2m::testing::RunCommand;
using v2m::testing::ScratchDir;
using v2m::testing::WriteFileBytes;

// Views at 0, 0.4 (duplicate), 12, 12 blurred, 24 px → keyframes v1, v3, v5.
void WriteDataset(const fs::path& dir, const std::string& last_t = "-4") {
  const cv::Mat t = Texture();
  const std::vector<cv::Mat> frames = {View(t, 0), View(t, 0.4), View(t, 12), View(t, 12, 0, 3), View(t, 24)};
  std::string par = "5\n";
  for (int i = 0; i < 5; ++i) {
    const std::string name = v2m::testing::Numbered("v", i + 1) + ".png";
    v2m::io::WriteImage(dir / "images" / name, frames[i]);
    par += name + " 500 0 160 0 500 120 0 0 1 1 0 0 0 1 0 0 0 1 " +
           (i == 4 ? last_t : std::to_string(-i)) + " 0 0\n";
  }
  WriteFileBytes(dir / "poses_par.txt", par);
}

std::string RunCli(const ScratchDir& dir, const std::string& args, int* status) {
  std::string output;
  *status = RunCommand(CliPath().string() + " run --images " + (dir / "images").string() + " --poses par:" +
                           (dir / "poses_par.txt").string() + " --min-parallax 5 --until sparse " + args + " 2>&1",
                       &output);
  return output;
}

TEST(CliRun, WritesKeyframesAndPosesThenResumes) {
  ScratchDir dir;
  WriteDataset(dir.path());
  int status = -1;
  std::string out = RunCli(dir, "--out " + (dir / "work").string(), &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_TRUE(fs::exists(dir / "work/frames/v3.png"));
  EXPECT_FALSE(fs::exists(dir / "work/frames/v2.png"));
  EXPECT_FALSE(fs::exists(dir / "work/frames/v4.png"));
  EXPECT_TRUE(fs::exists(dir / "work/sparse/images.txt"));
  out = RunCli(dir, "--out " + (dir / "work").string(), &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("frames     skipped"), std::string::npos) << out;
  EXPECT_NE(out.find("sparse     skipped"), std::string::npos) << out;
  out = RunCli(dir, "--out " + (dir / "work").string() + " --from sparse", &status);
  EXPECT_NE(out.find("sparse     ran          --from"), std::string::npos) << out;
}

TEST(CliRun, RefusesAFolderThatIsNotAWorkspace) {
  ScratchDir dir;
  WriteDataset(dir.path());
  int status = -1;
  const std::string out = RunCli(dir, "--out " + (dir / "images").string(), &status);
  EXPECT_EQ(status, 2) << out;
  EXPECT_NE(out.find("not a video2mesh workspace"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "images/frames"));
}

// Bad input: status 2, a message naming the file and the problem, and no
// workspace left behind (the poses are checked before any stage runs).
void ExpectRefused(const ScratchDir& dir, const std::string& args, const std::string& message) {
  int status = -1;
  const std::string out = RunCli(dir, "--out " + (dir / "work").string() + " " + args, &status);
  std::printf("%s", out.c_str());  // the message, for the log
  EXPECT_EQ(status, 2) << out;
  EXPECT_NE(out.find(message), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "work")) << out;
}

TEST(CliRun, APoseWithNaNIsRefused) {
  ScratchDir dir;
  WriteDataset(dir.path(), "nan");
  ExpectRefused(dir, "", "poses_par.txt");
}

TEST(CliRun, ANonRotationIsRefused) {
  ScratchDir dir;
  WriteDataset(dir.path());
  std::string par = v2m::testing::ReadFileBytes(dir / "poses_par.txt");
  const std::string rotation = " 1 0 0 0 1 0 0 0 1 ";
  par.replace(par.rfind(rotation), rotation.size(), " 1 0 0 0 1 0 0 0 2 ");  // v5: det 2
  WriteFileBytes(dir / "poses_par.txt", par);
  ExpectRefused(dir, "", "v5.png");
}

TEST(CliRun, AMissingFrameIsRefused) {
  ScratchDir dir;
  WriteDataset(dir.path());
  fs::remove(dir / "images/v3.png");
  ExpectRefused(dir, "", "no image for: v3.png");
}

TEST(CliRun, AnUnreadableImageIsRefused) {
  ScratchDir dir;
  WriteDataset(dir.path());
  WriteFileBytes(dir / "images/v3.png", "not a PNG");
  ExpectRefused(dir, "", "v3.png: cannot decode");
}

TEST(CliRun, MorePosesThanFramesIsRefused) {
  ScratchDir dir;
  WriteDataset(dir.path());
  fs::remove(dir / "images/v5.png");
  for (int i = 1; i <= 4; ++i) fs::rename(dir / ("images/v" + std::to_string(i) + ".png"), dir / ("images/f" + std::to_string(i) + ".png"));
  ExpectRefused(dir, "", "cannot pair 5 poses with 4 images");
}

TEST(CliRun, AnEmptyImageFolderIsRefused) {
  ScratchDir dir;
  WriteDataset(dir.path());
  fs::remove_all(dir / "images");
  fs::create_directories(dir / "images");
  ExpectRefused(dir, "", "no images");
}

TEST(CliRun, AGroundTruthThatIsNotAFolderIsRefused) {
  ScratchDir dir;
  WriteDataset(dir.path());
  ExpectRefused(dir, "--gt " + (dir / "no-such-dataset").string(), "no-such-dataset");
}

TEST(CliRun, AWorkspaceOfAnotherRunIsRefusedUnlessForced) {
  ScratchDir dir;
  WriteDataset(dir.path());
  int status = -1;
  std::string out = RunCli(dir, "--out " + (dir / "work").string(), &status);
  ASSERT_EQ(status, 0) << out;
  fs::rename(dir / "images", dir / "other");  // the same frames under another path: other inputs
  const std::string other = CliPath().string() + " run --images " + (dir / "other").string() +
                            " --min-parallax 5 --until frames --out " + (dir / "work").string();
  status = RunCommand(other + " 2>&1", &out);
  EXPECT_EQ(status, 2) << out;
  EXPECT_NE(out.find("holds another run"), std::string::npos) << out;
  EXPECT_NE(out.find("manifest.json"), std::string::npos) << out;
  status = RunCommand(other + " --force 2>&1", &out);
  EXPECT_EQ(status, 0) << out;
}

}  // namespace
