#include "v2m/sfm/similarity_merge.h"

#include "v2m/core/error.h"
#include "v2m/sfm/ba_test_scene.h"

#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

using testing::BaTestScene;
using testing::BaTestSceneOptions;
using testing::CompareToTruth;
using testing::MakeBaTestScene;
using testing::SubReconstruction;

Similarity FromTest(const testing::TestSimilarity& t) { return {t.s, t.R, t.t}; }

BaTestScene Scene(int frames, double noise_px = 0.5) {
  BaTestSceneOptions o;
  o.frames = frames;
  o.noise_px = noise_px;
  return MakeBaTestScene(o);
}

TEST(TransformReconstruction, KeepsEveryProjection) {
  const BaTestScene scene = Scene(8, 0);
  Reconstruction rec = scene.truth;
  synth::Rng rng(3);
  const Similarity sim = FromTest(testing::RandomSimilarity(rng));
  TransformReconstruction(sim, rec);
  for (const auto& [id, p] : scene.truth.points) {
    EXPECT_LT((rec.points.at(id).xyz - sim.Apply(p.xyz)).norm(), 1e-9 * sim.scale * 100);
    for (const Observation& o : p.observations) {
      const Vec2d before = scene.truth.intrinsics.Project(scene.truth.poses.at(o.frame).Transform(p.xyz));
      const Vec2d after = rec.intrinsics.Project(rec.poses.at(o.frame).Transform(rec.points.at(id).xyz));
      ASSERT_LT((before - after).norm(), 1e-8);
    }
  }
}

// B = a copy of A's frames in another similarity: the estimate inverts it.
TEST(EstimateSimilarity, RecoversTheSimilarityFromOneOrTwoCommonFrames) {
  const BaTestScene scene = Scene(12, 0);
  for (int overlap : {1, 2}) {
    const Reconstruction a = SubReconstruction(scene.truth, 0, 5);
    Reconstruction b = SubReconstruction(scene.truth, 6 - overlap, 11);
    synth::Rng rng(10 + overlap);
    const testing::TestSimilarity to_b = testing::RandomSimilarity(rng);
    testing::ApplyTestSimilarity(to_b, b);
    const SimilarityEstimate e = EstimateSimilarity(a, b);
    EXPECT_EQ(e.common_frames, overlap);
    EXPECT_GT(e.scale_samples, 50);
    // b_to_a ∘ to_b = identity.
    EXPECT_NEAR(e.b_to_a.scale * to_b.s, 1.0, 1e-9);
    EXPECT_LT((e.b_to_a.R * to_b.R - Mat3d::Identity()).norm(), 1e-9);
    const Vec3d x(3, -2, 5);
    EXPECT_LT((e.b_to_a.Apply(to_b.s * (to_b.R * x) + to_b.t) - x).norm(), 1e-8);
  }
}

TEST(EstimateSimilarity, RejectsReconstructionsWithoutACommonFrame) {
  const BaTestScene scene = Scene(10, 0);
  EXPECT_THROW(EstimateSimilarity(SubReconstruction(scene.truth, 0, 4), SubReconstruction(scene.truth, 5, 9)),
               GeometryError);
}

// Two halves, each in its own random similarity with noise on poses and
// points: the merge (similarity + union + BA) recovers the whole sequence.
TEST(MergeReconstructions, TwoHalvesInDifferentSimilaritiesGiveTheWhole) {
  const BaTestScene scene = Scene(30);
  Reconstruction a = SubReconstruction(scene.truth, 0, 16);
  Reconstruction b = SubReconstruction(scene.truth, 15, 29);
  synth::Rng rng(21);
  const testing::TestSimilarity sa = testing::RandomSimilarity(rng), sb = testing::RandomSimilarity(rng);
  testing::ApplyTestSimilarity(sa, a);
  testing::ApplyTestSimilarity(sb, b);
  testing::Perturb(a, 0.2, 0.02 * sa.s, 0.05 * sa.s, 1);
  testing::Perturb(b, 0.2, 0.02 * sb.s, 0.05 * sb.s, 2);
  MergeOptions o;
  o.ba.feature_budget = 500;
  MergeSummary s;
  const Reconstruction m = MergeReconstructions(a, b, o, &s);
  SCOPED_TRACE(s.ba.ToString());
  EXPECT_EQ(s.similarity.common_frames, 2);
  EXPECT_GT(s.common_points, 100);
  EXPECT_EQ(m.poses.size(), 30u);
  // Every track of the truth seen twice or more is in the merge (a few may be filtered).
  EXPECT_GT(m.points.size(), 0.97 * scene.truth.points.size());
  EXPECT_LT(s.ba.final_rms_px, 0.72);
  EXPECT_LT(s.ba.points_in_budget, s.ba.points);  // the budget was applied
  const auto c = CompareToTruth(m, scene.truth, scene.trajectory_length);
  EXPECT_EQ(c.frames, 30);
  EXPECT_LT(c.median_rotation_deg, 0.1);
  EXPECT_LT(c.median_centre_fraction, 5e-4);
}

}  // namespace
}  // namespace v2m::sfm

namespace v2m::sfm {
namespace {

// With a window, frames far from the junction keep A's (or B's mapped) pose
// exactly and the points only they see are not touched.
TEST(MergeReconstructions, WindowHoldsTheFramesFarFromTheJunction) {
  BaTestSceneOptions so;
  so.frames = 30;
  const BaTestScene scene = MakeBaTestScene(so);
  Reconstruction a = SubReconstruction(scene.truth, 0, 16);
  Reconstruction b = SubReconstruction(scene.truth, 15, 29);
  testing::Perturb(a, 0.2, 0.05, 0.05, 1);
  testing::Perturb(b, 0.2, 0.05, 0.05, 2);
  // As in the hierarchy, each input is adjusted before it is merged.
  BundleAdjust(a, BundleAdjustmentOptions{});
  BundleAdjust(b, BundleAdjustmentOptions{});
  MergeOptions o;
  o.window = 3;
  MergeSummary s;
  const Reconstruction m = MergeReconstructions(a, b, o, &s);
  // Frames 12..19 move; the joint solve has the points seen by them only.
  EXPECT_LT(s.ba.points_in_budget, 0.6 * m.points.size());
  for (int f = 0; f < 12; ++f) {
    EXPECT_EQ(m.poses.at(f).R, a.poses.at(f).R) << f;
    EXPECT_EQ(m.poses.at(f).t, a.poses.at(f).t) << f;
  }
  for (int f : {13, 18}) EXPECT_NE(m.poses.at(f).t, f < 15 ? a.poses.at(f).t : b.poses.at(f).t) << f;
  const auto c = CompareToTruth(m, scene.truth, scene.trajectory_length);
  EXPECT_EQ(c.frames, 30);
  EXPECT_LT(c.median_rotation_deg, 0.1);
}

}  // namespace
}  // namespace v2m::sfm
