#include "v2m/pipeline/sparse_stage.h"

#include "v2m/core/error.h"
#include "v2m/io/colmap.h"
#include "v2m/io/image_io.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/pipeline/test_views.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

namespace v2m::pipeline {
namespace {

namespace fs = std::filesystem;
using testing::Texture;
using testing::View;
using v2m::testing::ScratchDir;
using v2m::testing::WriteFileBytes;

// Views 0, 0.4 px (duplicate), 12 px, 12 px blurred, 24 px → keyframes v1, v3, v5;
// camera i sits at x = i (t = (-i, 0, 0)) with K = [500 0 160; 0 500 120; 0 0 1].
void WriteDataset(const fs::path& dir) {
  const cv::Mat t = Texture();
  const std::vector<cv::Mat> frames = {View(t, 0), View(t, 0.4), View(t, 12), View(t, 12, 0, 3),
                                       View(t, 24)};
  std::string par = "5\n";
  for (int i = 0; i < 5; ++i) {
    // (appended, not "v" + string: GCC 12 warns falsely on the latter once this is inlined)
    const std::string name = std::string("v").append(std::to_string(i + 1)).append(".png");
    io::WriteImage(dir / "images" / name, frames[i]);
    par += name + " 500 0 160 0 500 120 0 0 1 1 0 0 0 1 0 0 0 1 " + std::to_string(-i) + " 0 0\n";
  }
  WriteFileBytes(dir / "poses_par.txt", par);
}

TEST(SparseStage, WritesThePosesOfTheKeyframesAsColmapText) {
  ScratchDir dir;
  WriteDataset(dir.path());
  const auto poses = io::PoseSource::Parse("par:" + (dir / "poses_par.txt").string());
  StageRunner runner(Workspace::Open(dir / "work"), {{"images", (dir / "images").string()}}, {});
  KeyframeOptions o;
  o.min_parallax_px = 5;
  runner.Add(MakeFramesStage({dir / "images", {}, {}}, o));
  runner.Add(MakeSparseStage(poses, dir / "images"));
  runner.Run();

  const SparseModel model = io::ReadColmapText(dir / "work/sparse");
  ASSERT_EQ(model.images.size(), 3u);
  std::map<std::string, double> x;
  for (const auto& [id, image] : model.images) x[image.name] = image.tvec.x();
  EXPECT_EQ(x, (std::map<std::string, double>{{"v1.png", 0}, {"v3.png", -2}, {"v5.png", -4}}));
  const SparseCamera& camera = model.cameras.begin()->second;
  EXPECT_EQ(camera.intrinsics.fx, 500);

  // New poses: only the sparse stage reruns.
  std::string par = v2m::testing::ReadFileBytes(dir / "poses_par.txt");
  par.replace(par.rfind(" -4 0 0"), 7, " -5 0 0");
  WriteFileBytes(dir / "poses_par.txt", par);
  const auto outcomes = runner.Run();
  EXPECT_EQ(outcomes[0].action, StageAction::kSkipped);
  EXPECT_EQ(outcomes[1].action, StageAction::kRan);
  EXPECT_EQ(outcomes[1].reason, "inputs changed");
}

std::map<std::string, double> CentresX(const fs::path& dir) {
  std::map<std::string, double> x;
  for (const auto& [id, image] : io::ReadColmapText(dir).images) x[image.name] = image.tvec.x();
  return x;
}

// --holdout K: the j-th keyframe with j % K == K − 1 goes to frames/holdout
// and sparse/holdout, never to frames/ and sparse/ which the later stages
// read; K is in the manifest, and a changed K reruns both stages.
TEST(SparseStage, HeldOutKeyframesAndTheirPosesArePutAside) {
  ScratchDir dir;
  WriteDataset(dir.path());
  const auto poses = io::PoseSource::Parse("par:" + (dir / "poses_par.txt").string());
  KeyframeOptions o;
  o.min_parallax_px = 5;  // keyframes v1, v3, v5
  const auto run = [&](int every) {
    StageRunner runner(Workspace::Open(dir / "work"), {{"images", (dir / "images").string()}}, {});
    runner.Add(MakeFramesStage({dir / "images", {}, {}}, o, every));
    runner.Add(MakeSparseStage(poses, dir / "images"));
    return runner.Run();
  };
  run(2);
  EXPECT_TRUE(fs::exists(dir / "work/frames/v1.png"));
  EXPECT_FALSE(fs::exists(dir / "work/frames/v3.png"));
  EXPECT_TRUE(fs::exists(dir / "work/frames/holdout/v3.png"));
  EXPECT_EQ(CentresX(dir / "work/sparse"), (std::map<std::string, double>{{"v1.png", 0}, {"v5.png", -4}}));
  EXPECT_EQ(CentresX(dir / "work/sparse/holdout"), (std::map<std::string, double>{{"v3.png", -2}}));
  const Manifest manifest = ReadManifest(dir / "work/manifest.json");
  ASSERT_NE(manifest.Find("frames"), nullptr);
  EXPECT_EQ(manifest.Find("frames")->options["holdout_every"], 2);

  const auto again = run(3);  // now v5 (j = 2) is held out
  EXPECT_EQ(again[0].action, StageAction::kRan);
  EXPECT_EQ(again[1].action, StageAction::kRan);
  EXPECT_TRUE(fs::exists(dir / "work/frames/v3.png"));
  EXPECT_FALSE(fs::exists(dir / "work/frames/holdout/v3.png"));
  EXPECT_EQ(CentresX(dir / "work/sparse"), (std::map<std::string, double>{{"v1.png", 0}, {"v3.png", -2}}));
  EXPECT_EQ(CentresX(dir / "work/sparse/holdout"), (std::map<std::string, double>{{"v5.png", -4}}));
  EXPECT_EQ(run(3)[0].action, StageAction::kSkipped);

  run(0);  // none: no holdout folders remain
  EXPECT_FALSE(fs::exists(dir / "work/frames/holdout"));
  EXPECT_FALSE(fs::exists(dir / "work/sparse/holdout"));
  EXPECT_EQ(CentresX(dir / "work/sparse").size(), 3u);
  EXPECT_THROW(MakeFramesStage({dir / "images", {}, {}}, o, 1), InvalidArgument);
  EXPECT_THROW(MakeFramesStage({dir / "images", {}, {}}, o, -2), InvalidArgument);
}

TEST(SparseStage, KeepImagesFiltersTracksAndNamesMissingPoses) {
  SparseModel model;
  model.cameras[1].id = 1;
  model.cameras[1].intrinsics.fx = model.cameras[1].intrinsics.fy = 100;
  model.cameras[1].intrinsics.width = model.cameras[1].intrinsics.height = 100;
  model.cameras[1].intrinsics.cx = model.cameras[1].intrinsics.cy = 50;
  for (std::uint32_t id = 1; id <= 3; ++id) {
    SparseImage& image = model.images[id];
    image.id = id;
    image.camera_id = 1;
    image.name = "i" + std::to_string(id) + ".jpg";
    image.points2d = {Vec2d(10, 10), Vec2d(20, 20)};
    image.point3d_ids = {7, id == 3 ? 8u : kInvalidPoint3DId};
  }
  model.points[7] = {7, Vec3d(0, 0, 1), Rgb8::Zero(), 0.5, {{1, 0}, {2, 0}, {3, 0}}};
  model.points[8] = {8, Vec3d(0, 0, 2), Rgb8::Zero(), 0.5, {{3, 1}}};
  model.points[8].track.push_back({1, 1});
  model.images[1].point3d_ids[1] = 8;
  model.Validate("fixture");

  const SparseModel kept = KeepImages(model, {{"i1.jpg", "i1.png"}, {"i2.jpg", "i2.png"}}, "test");
  ASSERT_EQ(kept.images.size(), 2u);
  EXPECT_EQ(kept.images.at(1).name, "i1.png");
  ASSERT_EQ(kept.points.size(), 1u);  // point 8 keeps one observation only: gone
  EXPECT_EQ(kept.points.at(7).track.size(), 2u);
  EXPECT_EQ(kept.images.at(1).point3d_ids[1], kInvalidPoint3DId);
  EXPECT_THROW(KeepImages(model, {{"i9.jpg", "i9.png"}}, "test"), Error);
}

}  // namespace
}  // namespace v2m::pipeline
