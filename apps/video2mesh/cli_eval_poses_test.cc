// `video2mesh eval --poses A --reference-poses B` (eval_pose_sources.h): a
// copy of a flight's exact cameras moved by a known similarity, with one frame
// dropped, one frame's rotation perturbed by a known angle and the focal
// length scaled, scores as exactly that; and bad input.
#include "v2m/io/colmap.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <cmath>

namespace v2m {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

std::string Cli() { return testing::CliPath().string() + " --progress none --log-level warn"; }

TEST(EvalPosesCli, ScoresAPoseSourceAgainstAnother) {
  testing::ScratchDir dir;
  const fs::path data = dir.path() / "flight";
  std::string log;
  ASSERT_EQ(RunCommand(Cli() + " synth --frames 8 --size 160x120 --gt-points 200 --out " + data.string(), &log), 0)
      << log;
  SparseModel model = io::ReadColmapModel(data / "sparse");
  ASSERT_EQ(model.images.size(), 8u);
  // X' = s R X + t: centres c' = s R c + t, world→camera rotations R_i Rᵀ.
  const double s = 2.5;
  const Mat3d R = Eigen::AngleAxisd(0.7, Vec3d(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3d t(4, -1, 2);
  const double perturbation_deg = 1.5;
  for (auto& [id, image] : model.images) {
    const Pose p = image.pose();
    Mat3d Ri = p.R * R.transpose();
    if (id == model.images.begin()->first)
      Ri = Eigen::AngleAxisd(perturbation_deg * M_PI / 180, Vec3d::UnitY()).toRotationMatrix() * Ri;
    image.set_pose(Pose::FromCenter(Ri, s * (R * p.Center()) + t));
  }
  model.images.erase(std::prev(model.images.end())->first);
  for (auto& [id, point] : model.points) point.xyz = s * (R * point.xyz) + t;
  for (auto& [id, camera] : model.cameras) {
    camera.intrinsics.fx *= 1.02;
    camera.intrinsics.fy *= 1.02;
  }
  // Points observed only by the dropped image would dangle: keep none.
  model.points.clear();
  for (auto& [id, image] : model.images) image.points2d.clear(), image.point3d_ids.clear();
  io::WriteColmapModel(model, dir.path() / "moved", io::ColmapFormat::kText);

  const fs::path json_path = dir.path() / "eval.json";
  ASSERT_EQ(RunCommand(Cli() + " eval --poses colmap:" + (dir.path() / "moved").string() + " --reference-poses colmap:" +
                           (data / "sparse").string() + " --json " + json_path.string(),
                       &log),
            0)
      << log;
  const auto j = nlohmann::json::parse(testing::ReadFileBytes(json_path))["poses"];
  EXPECT_EQ(j["registered"], 7);
  EXPECT_EQ(j["reference_frames"], 8);
  EXPECT_NEAR(j["rotation_deg"]["max"].get<double>(), perturbation_deg, 1e-6);
  EXPECT_NEAR(j["rotation_deg"]["median"].get<double>(), 0, 1e-6);
  EXPECT_NEAR(j["centre_percent"]["max"].get<double>(), 0, 1e-6);
  EXPECT_NEAR(j["focal_error"].get<double>(), 0.02, 1e-9);
  EXPECT_TRUE(j["reprojection_error_mean_px"].is_null());
}

TEST(EvalPosesCli, RefusesReferencePosesWithoutPoses) {
  std::string log;
  EXPECT_EQ(RunCommand(Cli() + " eval --reference-poses colmap:/nonexistent 2>&1", &log), 2) << log;
  EXPECT_NE(log.find("--reference-poses needs --poses"), std::string::npos) << log;
}

}  // namespace
}  // namespace v2m
