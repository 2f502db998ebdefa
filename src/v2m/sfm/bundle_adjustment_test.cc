#include "v2m/sfm/bundle_adjustment.h"

#include "v2m/core/error.h"
#include "v2m/sfm/ba_test_scene.h"
#include "v2m/sfm/feature_budget.h"

#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

using testing::BaTestScene;
using testing::BaTestSceneOptions;
using testing::CompareToTruth;
using testing::MakeBaTestScene;
using testing::Perturb;

BaTestScene Scene(int frames, std::uint64_t seed = 1) {
  BaTestSceneOptions o;
  o.frames = frames;
  o.seed = seed;
  return MakeBaTestScene(o);
}

TEST(BundleAdjustment, NoiseFreeConvergesToTheExactTruth) {
  BaTestSceneOptions so;
  so.frames = 20;
  so.noise_px = 0;
  const BaTestScene scene = MakeBaTestScene(so);
  Reconstruction rec = scene.truth;
  Perturb(rec, 0.5, 0.2, 0.2, 3);
  BundleAdjustmentOptions o;
  o.function_tolerance = 1e-12;
  const BundleAdjustmentSummary s = BundleAdjust(rec, o);
  SCOPED_TRACE(s.ToString());
  EXPECT_LT(s.final_rms_px, 1e-6);
  const auto c = CompareToTruth(rec, scene.truth, scene.trajectory_length);
  EXPECT_LT(c.max_rotation_deg, 1e-5);  // acos resolves ~1e-6° near 0
  EXPECT_LT(c.max_centre_fraction, 1e-9);
}

TEST(BundleAdjustment, ConvergesToTruthFromPerturbedPosesAndPoints) {
  const BaTestScene scene = Scene(30);
  Reconstruction rec = scene.truth;
  Perturb(rec, 0.5, 0.2, 0.2, 3);
  BundleAdjustmentOptions o;
  const BundleAdjustmentSummary s = BundleAdjust(rec, o);
  SCOPED_TRACE(s.ToString());
  EXPECT_TRUE(s.usable);
  EXPECT_GT(s.initial_rms_px, 5.0);
  // 0.5 px noise per coordinate: the RMS of the 2-D error is about 0.5·√2.
  EXPECT_LT(s.final_rms_px, 0.72);
  EXPECT_GT(s.final_rms_px, 0.55);
  // 0.5 px noise, about 1000 observations per image: the errors the noise
  // allows (measured 0.022° and 5.6e-5), not zero.
  const auto c = CompareToTruth(rec, scene.truth, scene.trajectory_length);
  EXPECT_EQ(c.frames, 30);
  EXPECT_LT(c.median_rotation_deg, 0.05);
  EXPECT_LT(c.median_centre_fraction, 2e-4);
}

TEST(BundleAdjustment, GaugeHoldsTheFirstFrameAndConstantFrames) {
  const BaTestScene scene = Scene(20);
  Reconstruction rec = scene.truth;
  Perturb(rec, 0.3, 0.1, 0.1, 4);
  const Pose first = rec.poses.at(0), held = rec.poses.at(7);
  BundleAdjustmentOptions o;
  o.constant_frames = {7};
  BundleAdjust(rec, o);
  // Frame 7 is the anchor (the first constant frame); frame 0 moves.
  EXPECT_EQ(rec.poses.at(7).R, held.R);
  EXPECT_EQ(rec.poses.at(7).t, held.t);
  EXPECT_NE(rec.poses.at(0).t, first.t);

  Reconstruction rec2 = scene.truth;
  Perturb(rec2, 0.3, 0.1, 0.1, 4);
  const Pose first2 = rec2.poses.at(0);
  BundleAdjust(rec2, BundleAdjustmentOptions{});
  EXPECT_EQ(rec2.poses.at(0).R, first2.R);
  EXPECT_EQ(rec2.poses.at(0).t, first2.t);
}

TEST(BundleAdjustment, RecoversAFocalLengthFivePercentOff) {
  const BaTestScene scene = Scene(40, 2);
  Reconstruction rec = scene.truth;
  rec.intrinsics.fx = rec.intrinsics.fy = 1.05 * scene.truth.intrinsics.fx;
  rec.intrinsics.distortion = Distortion{};
  Perturb(rec, 0.3, 0.1, 0.1, 5);
  BundleAdjustmentOptions o;
  o.refine_intrinsics = true;
  o.compute_intrinsics_covariance = true;
  o.max_iterations = 200;
  const BundleAdjustmentSummary s = BundleAdjust(rec, o);
  SCOPED_TRACE(s.ToString());
  const double f = rec.intrinsics.fx, f_true = scene.truth.intrinsics.fx;
  EXPECT_LT(std::abs(f / f_true - 1), 0.005);
  EXPECT_NEAR(rec.intrinsics.distortion.k1, scene.truth.intrinsics.distortion.k1, 0.01);
  EXPECT_LT(s.final_rms_px, 0.72);
  // The reported σ of f is positive and the truth lies within 4σ of the estimate.
  ASSERT_EQ(s.intrinsic_stddev.size(), 5u);
  EXPECT_EQ(s.intrinsic_names[0], "f");
  EXPECT_GT(s.intrinsic_stddev[0], 0);
  EXPECT_LT(std::abs(f - f_true), 4 * s.intrinsic_stddev[0]);
  const auto c = CompareToTruth(rec, scene.truth, scene.trajectory_length);
  EXPECT_LT(c.median_rotation_deg, 0.1);
  EXPECT_LT(c.median_centre_fraction, 3e-4);
}

// The Schur-complement σ of the camera against ceres::Covariance on a small
// problem, with a held parameter.
TEST(BundleAdjustment, IntrinsicsStddevEqualsCeresCovariance) {
  BaTestSceneOptions so;
  so.frames = 8;
  so.points_per_m2 = 0.5;
  const BaTestScene scene = MakeBaTestScene(so);
  BundleAdjustmentOptions o;
  o.refine_intrinsics = true;
  o.constant_intrinsics = {"k2"};
  o.compute_intrinsics_covariance = true;
  Reconstruction a = scene.truth, b = scene.truth;
  const BundleAdjustmentSummary sa = BundleAdjust(a, o);
  o.covariance_method = BundleAdjustmentOptions::CovarianceMethod::kCeres;
  const BundleAdjustmentSummary sb = BundleAdjust(b, o);
  ASSERT_TRUE(sa.covariance_error.empty()) << sa.covariance_error;
  ASSERT_TRUE(sb.covariance_error.empty()) << sb.covariance_error;
  for (int i = 0; i < 5; ++i) {
    if (i == 4) {
      EXPECT_EQ(sa.intrinsic_stddev[i], 0);
      continue;
    }
    EXPECT_GT(sa.intrinsic_stddev[i], 0);
    EXPECT_NEAR(sa.intrinsic_stddev[i], sb.intrinsic_stddev[i], 1e-6 * sb.intrinsic_stddev[i]) << i;
  }
}

TEST(BundleAdjustment, ConstantIntrinsicParametersStayConstant) {
  const BaTestScene scene = Scene(20);
  Reconstruction rec = scene.truth;
  rec.intrinsics.fx = rec.intrinsics.fy = 510;
  rec.intrinsics.cx = 322;
  BundleAdjustmentOptions o;
  o.refine_intrinsics = true;
  o.constant_intrinsics = {"cx", "k2"};
  BundleAdjust(rec, o);
  EXPECT_EQ(rec.intrinsics.cx, 322);
  EXPECT_EQ(rec.intrinsics.distortion.k2, scene.truth.intrinsics.distortion.k2);
  EXPECT_NE(rec.intrinsics.fx, 510);
  EXPECT_NE(rec.intrinsics.cy, scene.truth.intrinsics.cy);
}

TEST(BundleAdjustment, RemovesOutlierObservations) {
  const BaTestScene scene = Scene(30);
  Reconstruction rec = scene.truth;
  // Corrupt every 25th observation by 15–40 px.
  synth::Rng rng(9);
  std::set<std::pair<int, int>> corrupted;  // (point, frame)
  int n = 0;
  for (auto& [id, p] : rec.points)
    for (Observation& ob : p.observations)
      if (++n % 25 == 0) {
        const double a = rng.Uniform(0, 2 * M_PI), r = rng.Uniform(15, 40);
        ob.pixel += r * Vec2d(std::cos(a), std::sin(a));
        corrupted.insert({id, ob.frame});
      }
  Perturb(rec, 0.2, 0.05, 0.05, 6);
  BundleAdjustmentOptions o;
  o.loss = RobustLoss::kCauchy;
  const BundleAdjustmentSummary s = BundleAdjust(rec, o);
  SCOPED_TRACE(s.ToString());
  int left = 0, kept_good = 0, good_total = 0;
  for (const auto& [id, p] : scene.truth.points)
    for (const Observation& ob : p.observations)
      if (!corrupted.count({id, ob.frame})) ++good_total;
  for (const auto& [id, p] : rec.points)
    for (const Observation& ob : p.observations)
      (corrupted.count({id, ob.frame}) ? left : kept_good)++;
  // An outlier along the epipolar line of a short track cannot be told from
  // the point's position, so a few may stay (measured: 5 of 1170).
  EXPECT_LT(left, 0.01 * corrupted.size());
  EXPECT_GT(kept_good, 0.97 * good_total);
  EXPECT_LT(s.final_rms_px, 0.72);
  const auto c = CompareToTruth(rec, scene.truth, scene.trajectory_length);
  EXPECT_LT(c.median_rotation_deg, 0.05);
}

TEST(BundleAdjustment, DropsPointsWithTooSmallATriangulationAngle) {
  const BaTestScene scene = Scene(10);
  Reconstruction rec = scene.truth;
  // A point 10 km away seen by two frames: its rays are nearly parallel.
  ReconstructedPoint far;
  const Pose& p0 = rec.poses.at(0);
  far.xyz = p0.Center() + 1e4 * p0.R.row(2).transpose();
  for (int f : {0, 1}) far.observations.push_back({f, rec.intrinsics.Project(rec.poses.at(f).Transform(far.xyz))});
  rec.points[-1] = far;
  BundleAdjust(rec, BundleAdjustmentOptions{});
  EXPECT_EQ(rec.points.count(-1), 0u);
  EXPECT_GT(rec.points.size(), 0.9 * scene.truth.points.size());
}

TEST(BundleAdjustment, FeatureBudgetLimitsTheJointSolveAndKeepsEveryPoint) {
  BaTestSceneOptions so;
  so.frames = 20;
  so.points_per_m2 = 4;
  const BaTestScene scene = MakeBaTestScene(so);
  Reconstruction rec = scene.truth;
  Perturb(rec, 0.3, 0.1, 0.1, 7);
  std::vector<int> all;
  for (const auto& [id, p] : rec.points) all.push_back(id);
  const std::map<int, int> original = ObservationsPerFrame(rec, all);
  BundleAdjustmentOptions o;
  o.feature_budget = 150;
  const BundleAdjustmentSummary s = BundleAdjust(rec, o);
  SCOPED_TRACE(s.ToString());
  EXPECT_LT(s.points_in_budget, static_cast<int>(scene.truth.points.size()) / 2);
  for (const auto& [frame, count] : s.observations_per_frame) {
    EXPECT_GE(count, std::min(150, original.at(frame)) - 5) << "frame " << frame;  // a few may be behind/filtered
    EXPECT_LT(count, original.at(frame)) << "frame " << frame;
  }
  // The points outside the budget were refined against the new poses too.
  EXPECT_GT(rec.points.size(), 0.95 * scene.truth.points.size());
  EXPECT_LT(RmsReprojectionError(rec, CameraModelId::kPerspectiveRadial), 0.72);
  // 150 observations per image instead of ~1500: less accurate (measured 0.145°).
  const auto c = CompareToTruth(rec, scene.truth, scene.trajectory_length);
  EXPECT_LT(c.median_rotation_deg, 0.3);
}

TEST(BundleAdjustment, IterativeSchurReachesTheSameSolution) {
  const BaTestScene scene = Scene(25);
  Reconstruction a = scene.truth, b;
  Perturb(a, 0.3, 0.1, 0.1, 8);
  b = a;
  BundleAdjustmentOptions o;
  o.function_tolerance = 1e-10;
  BundleAdjust(a, o);
  o.linear_solver = BaLinearSolver::kIterativeSchur;
  BundleAdjust(b, o);
  for (const auto& [f, pose] : a.poses) EXPECT_LT((pose.Center() - b.poses.at(f).Center()).norm(), 1e-4) << f;
}

// Same input and options → the same bits; 1 vs 2 threads: Ceres' threaded
// Schur elimination adds blocks in a run-dependent order, so the results agree
// only to rounding (measured: 5e-14 m on the centres, trajectory 37 m).
TEST(BundleAdjustment, DeterministicAndNearlyIndependentOfThreads) {
  const BaTestScene scene = Scene(25);
  Reconstruction base = scene.truth;
  Perturb(base, 0.3, 0.1, 0.1, 10);
  BundleAdjustmentOptions o;
  o.refine_intrinsics = true;
  Reconstruction a = base, b = base, c = base;
  BundleAdjust(a, o);
  BundleAdjust(b, o);
  o.num_threads = 2;
  BundleAdjust(c, o);
  double max_thread_diff = 0;
  for (const auto& [f, pose] : a.poses) {
    EXPECT_EQ(pose.t, b.poses.at(f).t);
    EXPECT_EQ(pose.R, b.poses.at(f).R);
    max_thread_diff = std::max(max_thread_diff, (pose.Center() - c.poses.at(f).Center()).norm());
  }
  EXPECT_EQ(a.intrinsics.fx, b.intrinsics.fx);
  EXPECT_EQ(a.points.size(), b.points.size());
  RecordProperty("max_centre_difference_1_vs_2_threads", std::to_string(max_thread_diff));
  std::printf("max centre difference 1 vs 2 threads: %.3g (trajectory %.1f)\n", max_thread_diff,
              scene.trajectory_length);
  EXPECT_LT(max_thread_diff, 1e-8 * scene.trajectory_length);
  EXPECT_NEAR(a.intrinsics.fx, c.intrinsics.fx, 1e-8 * a.intrinsics.fx);
}

TEST(BundleAdjustment, RejectsBadInput) {
  const BaTestScene scene = Scene(5);
  Reconstruction rec = scene.truth;
  rec.poses.erase(3);
  EXPECT_THROW(BundleAdjust(rec, BundleAdjustmentOptions{}), GeometryError);
  Reconstruction one;
  one.intrinsics = scene.truth.intrinsics;
  one.poses[0] = Pose{};
  EXPECT_THROW(BundleAdjust(one, BundleAdjustmentOptions{}), GeometryError);
  BundleAdjustmentOptions o;
  o.constant_intrinsics = {"fy"};
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = {};
  o.num_threads = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
