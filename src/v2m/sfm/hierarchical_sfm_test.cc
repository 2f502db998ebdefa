#include "v2m/sfm/hierarchical_sfm.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/sfm/ba_test_scene.h"

#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

using testing::BaTestScene;
using testing::BaTestSceneOptions;
using testing::CompareToTruth;
using testing::MakeBaTestScene;
using testing::SubReconstruction;

// Chunks of `size` frames overlapping by `overlap`, each in its own random
// similarity with noise on poses and points and the same wrong focal length
// (the sub-reconstructions share the initial guess).
std::vector<Reconstruction> Parts(const BaTestScene& scene, int size, int overlap, double focal_factor,
                                  std::uint64_t seed) {
  const int frames = static_cast<int>(scene.truth.poses.size());
  std::vector<Reconstruction> parts;
  synth::Rng rng(seed);
  for (int first = 0; first + overlap < frames; first += size - overlap) {
    Reconstruction part = SubReconstruction(scene.truth, first, std::min(frames - 1, first + size - 1));
    part.intrinsics.fx = part.intrinsics.fy = focal_factor * scene.truth.intrinsics.fx;
    const testing::TestSimilarity sim = testing::RandomSimilarity(rng);
    testing::ApplyTestSimilarity(sim, part);
    testing::Perturb(part, 0.2, 0.01 * sim.s, 0.03 * sim.s, seed + first);
    parts.push_back(std::move(part));
  }
  return parts;
}

TEST(HierarchicalSfm, MergesSubReconstructionsInTheirOwnSimilaritiesIntoTheTruth) {
  BaTestSceneOptions so;
  so.frames = 60;
  const BaTestScene scene = MakeBaTestScene(so);
  std::vector<Reconstruction> parts = Parts(scene, 6, 2, 1.03, 5);
  ASSERT_EQ(parts.size(), 15u);
  HierarchicalSfmOptions o;
  o.feature_budget = 300;
  std::vector<double> progress;
  o.progress = [&](double f) { progress.push_back(f); };
  HierarchicalSfmSummary s;
  const Reconstruction rec = HierarchicalSfm(std::move(parts), o, &s);
  std::printf("%s\n", s.ToString().c_str());
  EXPECT_EQ(s.merges.size(), 14u);
  EXPECT_EQ(s.levels, 4);  // 15 → 8 → 4 → 2 → 1
  EXPECT_EQ(rec.poses.size(), 60u);
  EXPECT_GT(rec.points.size(), 0.95 * scene.truth.points.size());
  // Against the truth: the errors 0.5 px noise leaves (measured 0.058°).
  const auto c = CompareToTruth(rec, scene.truth, scene.trajectory_length);
  EXPECT_LT(c.median_rotation_deg, 0.1);
  EXPECT_LT(c.median_centre_fraction, 3e-4);
  // Against one global BA of all frames from the perturbed truth (the optimum
  // of the same cost): the hierarchy reaches it.
  Reconstruction global = scene.truth;
  global.intrinsics.fx = global.intrinsics.fy = 1.03 * scene.truth.intrinsics.fx;
  testing::Perturb(global, 0.2, 0.05, 0.05, 9);
  BundleAdjustmentOptions go;
  go.refine_intrinsics = true;
  BundleAdjust(global, go);
  const auto g = CompareToTruth(rec, global, scene.trajectory_length);
  std::printf("vs truth: rotation median %.4f°, centre median %.2e, focal %.5f; vs global BA: rotation median "
              "%.4f° max %.4f°, centre median %.2e, focal %.5f\n",
              c.median_rotation_deg, c.median_centre_fraction, c.focal_ratio, g.median_rotation_deg,
              g.max_rotation_deg, g.median_centre_fraction, g.focal_ratio);
  EXPECT_LT(g.median_rotation_deg, 0.5 * c.median_rotation_deg);
  EXPECT_LT(g.median_centre_fraction, 0.5 * c.median_centre_fraction);
  EXPECT_NEAR(g.focal_ratio, 1, 5e-4);
  EXPECT_LT(std::abs(c.focal_ratio - 1), 0.005);
  EXPECT_LT(s.refine_all.final_rms_px, 0.72);
  EXPECT_TRUE(s.calibration.focal_well_determined) << s.calibration.note;
  EXPECT_LT(std::abs(rec.intrinsics.fx - scene.truth.intrinsics.fx), 4 * s.calibration.focal_stddev);
  // Every merge BA and step 3 ran on the budgeted points; step 4 on all.
  for (const MergeRecord& m : s.merges) EXPECT_LT(m.merge.ba.points_in_budget, m.merge.ba.points);
  EXPECT_LT(s.refine_with_budget.points_in_budget, s.refine_with_budget.points);
  EXPECT_EQ(s.refine_all.points_in_budget, s.refine_all.points);
  // Progress: increasing, ending at 1.
  ASSERT_EQ(progress.size(), 16u);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
}

TEST(HierarchicalSfm, DeterministicForTheSameInput) {
  BaTestSceneOptions so;
  so.frames = 20;
  const BaTestScene scene = MakeBaTestScene(so);
  HierarchicalSfmOptions o;
  o.feature_budget = 200;
  const Reconstruction a = HierarchicalSfm(Parts(scene, 6, 2, 1.0, 3), o);
  const Reconstruction b = HierarchicalSfm(Parts(scene, 6, 2, 1.0, 3), o);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (const auto& [f, pose] : a.poses) {
    EXPECT_EQ(pose.R, b.poses.at(f).R);
    EXPECT_EQ(pose.t, b.poses.at(f).t);
  }
  EXPECT_EQ(a.intrinsics.fx, b.intrinsics.fx);
}

// The merges of a level run in parallel: the result is bit-identical for 1
// and 2 threads (each merge BA is single-threaded and seeded by its index).
TEST(HierarchicalSfm, IndependentOfTheThreadCount) {
  BaTestSceneOptions so;
  so.frames = 30;
  const BaTestScene scene = MakeBaTestScene(so);
  HierarchicalSfmOptions o;
  o.feature_budget = 200;
  const int threads = ThreadCount();
  SetThreadCount(1);
  const Reconstruction a = HierarchicalSfm(Parts(scene, 6, 2, 1.03, 3), o);
  SetThreadCount(2);
  const Reconstruction b = HierarchicalSfm(Parts(scene, 6, 2, 1.03, 3), o);
  SetThreadCount(threads);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (const auto& [f, pose] : a.poses) {
    EXPECT_EQ(pose.R, b.poses.at(f).R) << "frame " << f;
    EXPECT_EQ(pose.t, b.poses.at(f).t) << "frame " << f;
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (const auto& [id, p] : a.points) EXPECT_EQ(p.xyz, b.points.at(id).xyz) << "point " << id;
  EXPECT_EQ(a.intrinsics.fx, b.intrinsics.fx);
}

TEST(HierarchicalSfm, OnePartIsRefinedAlone) {
  BaTestSceneOptions so;
  so.frames = 12;
  const BaTestScene scene = MakeBaTestScene(so);
  HierarchicalSfmSummary s;
  const Reconstruction rec = HierarchicalSfm(Parts(scene, 12, 0, 1.0, 4), {}, &s);
  EXPECT_EQ(s.merges.size(), 0u);
  EXPECT_EQ(rec.poses.size(), 12u);
}

TEST(HierarchicalSfm, RejectsNoPartsAndNeighboursWithoutACommonFrame) {
  EXPECT_THROW(HierarchicalSfm({}, {}), InvalidArgument);
  BaTestSceneOptions so;
  so.frames = 12;
  const BaTestScene scene = MakeBaTestScene(so);
  std::vector<Reconstruction> parts = {SubReconstruction(scene.truth, 0, 5), SubReconstruction(scene.truth, 6, 11)};
  EXPECT_THROW(HierarchicalSfm(parts, {}), GeometryError);
}

}  // namespace
}  // namespace v2m::sfm
