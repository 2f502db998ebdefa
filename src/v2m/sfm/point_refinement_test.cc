#include "v2m/sfm/point_refinement.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/sfm/ba_test_scene.h"

#include <ceres/loss_function.h>
#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

using testing::BaTestScene;
using testing::BaTestSceneOptions;
using testing::MakeBaTestScene;

BaTestScene Scene(double noise_px) {
  BaTestSceneOptions o;
  o.frames = 12;
  o.noise_px = noise_px;
  return MakeBaTestScene(o);
}

std::vector<int> AllIds(const Reconstruction& r) {
  std::vector<int> ids;
  for (const auto& [id, p] : r.points) ids.push_back(id);
  return ids;
}

// Moves every point by `sigma` metres along a fixed direction pattern.
void MovePoints(Reconstruction& r, double sigma) {
  double k = 0;
  for (auto& [id, p] : r.points) {
    p.xyz += sigma * Vec3d(std::sin(k), std::cos(3 * k), std::sin(7 * k));
    k += 1;
  }
}

TEST(PointRefinement, NoiseFreePointsReturnToTheTruth) {
  const BaTestScene scene = Scene(0);
  Reconstruction rec = scene.truth;
  MovePoints(rec, 0.3);
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  PointRefinementOptions o;
  o.function_tolerance = 1e-14;
  o.max_iterations = 50;
  EXPECT_EQ(RefinePointsWithPosesHeld(rec, AllIds(rec), *model, o), static_cast<int>(rec.points.size()));
  double worst = 0;
  for (const auto& [id, p] : rec.points) worst = std::max(worst, (p.xyz - scene.truth.points.at(id).xyz).norm());
  EXPECT_LT(worst, 1e-6);
}

TEST(PointRefinement, HuberLossIgnoresAGrossOutlier) {
  const BaTestScene scene = Scene(0);
  Reconstruction rec = scene.truth;
  // One observation of the point with the most observations 30 px off.
  int id = -1;
  std::size_t most = 0;
  for (const auto& [i, p] : rec.points)
    if (p.observations.size() > most) most = p.observations.size(), id = i;
  ASSERT_GE(most, 4u);
  rec.points.at(id).observations.front().pixel += Vec2d(30, -20);
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  Reconstruction plain = rec;
  ceres::HuberLoss huber(1.0);
  PointRefinementOptions o;
  o.function_tolerance = 1e-12;
  RefinePointsWithPosesHeld(plain, {id}, *model, o);
  o.loss = &huber;
  RefinePointsWithPosesHeld(rec, {id}, *model, o);
  const Vec3d truth = scene.truth.points.at(id).xyz;
  // Least squares spreads the 36 px over the point; Huber nearly ignores it.
  EXPECT_LT((rec.points.at(id).xyz - truth).norm(), 0.5 * (plain.points.at(id).xyz - truth).norm());
}

TEST(PointRefinement, SameBitsForAnyThreadCount) {
  const BaTestScene scene = Scene(0.5);
  Reconstruction a = scene.truth;
  MovePoints(a, 0.2);
  Reconstruction b = a;
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  const int before = ThreadCount();
  SetThreadCount(1);
  RefinePointsWithPosesHeld(a, AllIds(a), *model, {});
  SetThreadCount(2);
  RefinePointsWithPosesHeld(b, AllIds(b), *model, {});
  SetThreadCount(before);
  for (const auto& [id, p] : a.points) ASSERT_EQ(p.xyz, b.points.at(id).xyz) << id;
}

TEST(PointRefinement, SkipsPointsWithFewerThanTwoObservationsInFront) {
  const BaTestScene scene = Scene(0);
  Reconstruction rec = scene.truth;
  auto& point = rec.points.begin()->second;
  point.observations.resize(1);
  const Vec3d before = point.xyz + Vec3d(0.1, 0, 0);
  point.xyz = before;
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  EXPECT_EQ(RefinePointsWithPosesHeld(rec, {rec.points.begin()->first}, *model, {}), 0);
  EXPECT_EQ(rec.points.begin()->second.xyz, before);
}

TEST(PointRefinement, RejectsBadInput) {
  const BaTestScene scene = Scene(0);
  Reconstruction rec = scene.truth;
  const auto model = MakeCameraModel(CameraModelId::kPerspectiveRadial);
  EXPECT_THROW(RefinePointsWithPosesHeld(rec, {-12345}, *model, {}), GeometryError);
  PointRefinementOptions o;
  o.function_tolerance = 0;
  EXPECT_THROW(RefinePointsWithPosesHeld(rec, AllIds(rec), *model, o), InvalidArgument);
  rec.poses.erase(rec.points.begin()->second.observations.front().frame);
  EXPECT_THROW(RefinePointsWithPosesHeld(rec, {rec.points.begin()->first}, *model, {}), GeometryError);
}

}  // namespace
}  // namespace v2m::sfm
