#include "v2m/sfm/model_growth.h"

#include "v2m/core/error.h"
#include "v2m/sfm/ba_test_scene.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

using testing::BaTestScene;
using testing::BaTestSceneOptions;
using testing::CompareToTruth;
using testing::MakeBaTestScene;

// The scene's noisy observations as tracks (track id = point id).
TrackSet TracksOf(const Reconstruction& truth, int frames) {
  TrackSet t;
  t.width = truth.intrinsics.width;
  t.height = truth.intrinsics.height;
  for (int f = 0; f < frames; ++f) t.frame_names.push_back(fmt::format("f{}", f));
  t.tracks.resize(truth.points.rbegin()->first + 1);
  for (const auto& [id, p] : truth.points) t.tracks[id].observations = p.observations;
  return t;
}

// The first `frames` frames of the truth with their points: the seed model.
Reconstruction Seed(const Reconstruction& truth, int frames) {
  Reconstruction r = testing::SubReconstruction(truth, 0, frames - 1);
  return r;
}

TEST(ModelGrowth, ResectsEveryFrameOfASequenceFromASeedModel) {
  BaTestSceneOptions so;
  so.frames = 30;
  const BaTestScene scene = MakeBaTestScene(so);
  TrackSet tracks = TracksOf(scene.truth, so.frames);
  Reconstruction model = Seed(scene.truth, 4);
  ASSERT_EQ(model.poses.size(), 4u);
  const ModelGrowthSummary s = GrowByResection(model, tracks, ModelGrowthOptions{});
  EXPECT_EQ(s.added, 26);
  EXPECT_GT(s.new_points, 0);
  ASSERT_EQ(model.poses.size(), 30u);
  // 0.5 px noise, no global BA: the local BAs keep the drift small.
  const auto c = CompareToTruth(model, scene.truth, scene.trajectory_length);
  std::printf("rotation median %.4f° max %.4f°, centre median %.2e\n", c.median_rotation_deg, c.max_rotation_deg,
              c.median_centre_fraction);
  EXPECT_LT(c.median_rotation_deg, 0.1);
  EXPECT_LT(c.max_rotation_deg, 0.3);
  EXPECT_LT(c.median_centre_fraction, 2e-3);
  // The grown points' observations are observations of their tracks.
  for (const auto& [id, p] : model.points)
    for (const Observation& o : p.observations) {
      const auto& obs = tracks.tracks[id].observations;
      EXPECT_TRUE(std::any_of(obs.begin(), obs.end(), [&](const Observation& x) {
        return x.frame == o.frame && x.pixel == o.pixel;
      }));
    }
}

TEST(ModelGrowth, GrowsBackwardsAsWellAsForwards) {
  BaTestSceneOptions so;
  so.frames = 30;  // a shorter, nearly straight path leaves the rotation of the centres' alignment loose
  const BaTestScene scene = MakeBaTestScene(so);
  TrackSet tracks = TracksOf(scene.truth, so.frames);
  Reconstruction model = testing::SubReconstruction(scene.truth, 20, 23);
  GrowByResection(model, tracks, ModelGrowthOptions{});
  ASSERT_EQ(model.poses.size(), 30u);
  const auto c = CompareToTruth(model, scene.truth, scene.trajectory_length);
  std::printf("rotation median %.4f° max %.4f°, centre median %.2e\n", c.median_rotation_deg, c.max_rotation_deg,
              c.median_centre_fraction);
  EXPECT_LT(c.median_rotation_deg, 0.1);
}

TEST(ModelGrowth, StopsAtAFrameWhoseTracksAreWrongInsteadOfAddingAWrongPose) {
  BaTestSceneOptions so;
  so.frames = 20;
  const BaTestScene scene = MakeBaTestScene(so);
  TrackSet tracks = TracksOf(scene.truth, so.frames);
  // Frame 10's observations are mirrored: no pose explains them.
  for (Track& t : tracks.tracks)
    for (Observation& o : t.observations)
      if (o.frame == 10) o.pixel.x() = tracks.width - 1 - o.pixel.x();
  Reconstruction model = Seed(scene.truth, 4);
  const ModelGrowthSummary s = GrowByResection(model, tracks, ModelGrowthOptions{});
  EXPECT_EQ(model.poses.size(), 10u);  // frames 0–9
  EXPECT_FALSE(model.poses.count(10));
  ASSERT_FALSE(s.frames.empty());
  EXPECT_EQ(s.frames.back().frame, 10);
  EXPECT_FALSE(s.frames.back().registered);
  EXPECT_NE(s.frames.back().failure.find("resection"), std::string::npos) << s.frames.back().failure;
}

// Frame 10 keeps 15 of its observations: too few for a resection alone, enough
// with the pose predicted from frames 8 and 9 to confirm it.
TrackSet ThinFrame10(const Reconstruction& truth, int frames) {
  TrackSet tracks = TracksOf(truth, frames);
  int kept = 0;
  for (Track& t : tracks.tracks) {
    auto& obs = t.observations;
    const auto it = std::find_if(obs.begin(), obs.end(), [](const Observation& o) { return o.frame == 10; });
    if (it == obs.end()) continue;
    if (kept < 15) ++kept;
    else obs.erase(it);
  }
  return tracks;
}

TEST(ModelGrowth, AcceptsAFrameWithFewInliersWhenThePredictedPoseConfirmsIt) {
  BaTestSceneOptions so;
  so.frames = 20;
  so.jitter_deg = 0.5;  // smooth, as a video: the motion of frames 8–9 predicts frame 10
  const BaTestScene scene = MakeBaTestScene(so);
  TrackSet tracks = ThinFrame10(scene.truth, so.frames);
  Reconstruction model = Seed(scene.truth, 4);
  const ModelGrowthSummary s = GrowByResection(model, tracks, ModelGrowthOptions{});
  for (const GrownFrame& g : s.frames) EXPECT_TRUE(g.registered) << g.frame << ": " << g.failure;
  ASSERT_TRUE(model.poses.count(10));
  EXPECT_EQ(model.poses.size(), 20u);
  EXPECT_LT(CompareToTruth(model, scene.truth, scene.trajectory_length).max_rotation_deg, 0.3);
}

TEST(ModelGrowth, RefusesAFrameWithFewInliersThatThePredictionContradicts) {
  BaTestSceneOptions so;
  so.frames = 20;
  const BaTestScene scene = MakeBaTestScene(so);
  TrackSet tracks = ThinFrame10(scene.truth, so.frames);
  Reconstruction model = Seed(scene.truth, 4);
  ModelGrowthOptions o;
  o.max_prediction_rotation_deg = 1e-4;  // no prediction is that good: it "disagrees"
  const ModelGrowthSummary s = GrowByResection(model, tracks, o);
  EXPECT_FALSE(model.poses.count(10));
  EXPECT_EQ(model.poses.size(), 10u);
  EXPECT_NE(s.frames.back().failure.find("predicted"), std::string::npos) << s.frames.back().failure;
}

TEST(ModelGrowth, RejectsBadOptionsAndATooSmallModel) {
  BaTestSceneOptions so;
  so.frames = 6;
  const BaTestScene scene = MakeBaTestScene(so);
  TrackSet tracks = TracksOf(scene.truth, so.frames);
  Reconstruction one = testing::SubReconstruction(scene.truth, 0, 0);
  EXPECT_THROW(GrowByResection(one, tracks, ModelGrowthOptions{}), InvalidArgument);
  Reconstruction model = Seed(scene.truth, 3);
  ModelGrowthOptions o;
  o.min_inlier_ratio = 1.5;
  try {
    GrowByResection(model, tracks, o);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("min_inlier_ratio"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace v2m::sfm
