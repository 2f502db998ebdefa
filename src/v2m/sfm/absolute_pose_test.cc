#include "v2m/sfm/absolute_pose.h"

#include "v2m/core/error.h"
#include "v2m/eval/pose_alignment.h"
#include "v2m/synth/random.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::sfm {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3d Perturb(const Vec3d& bearing, double sigma, synth::Rng& rng) {
  const Vec3d e1 = bearing.unitOrthogonal(), e2 = bearing.cross(e1);
  return (bearing + sigma * (rng.Normal() * e1 + rng.Normal() * e2)).normalized();
}

struct Correspondences {
  Pose pose;
  std::vector<Vec3d> bearings, points;
  std::vector<bool> outlier;
};

// A camera at (3, −2, 1) turned 20°; points 4–20 m in front in a 90° field;
// a fraction of the points replaced by wrong ones.
Correspondences Make(int n, double sigma, double outliers, std::uint64_t seed) {
  synth::Rng rng(seed);
  Correspondences c;
  c.pose = Pose::FromCenter(Eigen::AngleAxisd(20 * kPi / 180, Vec3d(0.3, 1, 0.2).normalized()).toRotationMatrix(),
                            Vec3d(3, -2, 1));
  const Pose to_world = c.pose.Inverse();
  for (int i = 0; i < n; ++i) {
    const Vec3d dir = Vec3d(rng.Uniform(-1, 1), rng.Uniform(-0.75, 0.75), 1).normalized();
    const Vec3d Xc = dir * rng.Uniform(4, 20);
    const bool bad = rng.Bernoulli(outliers);
    Vec3d X = to_world.Transform(Xc);
    if (bad) X += Vec3d(rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(-3, 3));
    c.bearings.push_back(Perturb(dir, sigma, rng));
    c.points.push_back(X);
    c.outlier.push_back(bad);
  }
  return c;
}

AbsolutePoseOptions Options(double sigma, std::uint64_t seed = 3) {
  AbsolutePoseOptions o;
  o.ransac.noise_angle_rad = sigma;
  o.ransac.seed = seed;
  return o;
}

void ExpectAccurate(const Correspondences& c, const AbsolutePose& r, double max_rot_deg, double max_centre) {
  ASSERT_TRUE(r.ok()) << ToString(r.status) << ": " << r.message;
  EXPECT_LT(eval::RotationAngle(r.pose.R * c.pose.R.transpose()) * 180 / kPi, max_rot_deg);
  EXPECT_LT((r.pose.Center() - c.pose.Center()).norm(), max_centre);
  int true_in = 0, found_in = 0, found_out = 0;
  for (bool o : c.outlier) true_in += !o;
  for (int i : r.inliers) (c.outlier[i] ? found_out : found_in)++;
  EXPECT_GT(found_in, 0.95 * true_in);
  EXPECT_LE(found_out, 2);
}

TEST(AbsolutePose, NoiseAndThirtyPercentOutliersKneip) {
  const Correspondences c = Make(300, 1e-3, 0.3, 1);
  ExpectAccurate(c, EstimateAbsolutePose(c.bearings, c.points, Options(1e-3)), 0.1, 0.05);
}

TEST(AbsolutePose, GaoSolverAgrees) {
  const Correspondences c = Make(300, 1e-3, 0.3, 2);
  AbsolutePoseOptions o = Options(1e-3);
  o.solver = P3PSolver::kGao;
  ExpectAccurate(c, EstimateAbsolutePose(c.bearings, c.points, o), 0.1, 0.05);
}

TEST(AbsolutePose, ExactDataIsRecoveredExactly) {
  const Correspondences c = Make(50, 0, 0, 3);
  const AbsolutePose r = EstimateAbsolutePose(c.bearings, c.points, Options(1e-3));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(eval::RotationAngle(r.pose.R * c.pose.R.transpose()), 1e-8);
  EXPECT_LT((r.pose.Center() - c.pose.Center()).norm(), 1e-7);
  EXPECT_EQ(r.inliers.size(), 50u);
}

TEST(AbsolutePose, RefinementFromAPerturbedPose) {
  const Correspondences c = Make(100, 0, 0, 4);
  Pose start = c.pose;
  start.R = Eigen::AngleAxisd(0.02, Vec3d::UnitX()).toRotationMatrix() * start.R;
  start.t += Vec3d(0.1, -0.05, 0.02);
  const Pose refined = RefineAbsolutePose(c.bearings, c.points, start);
  EXPECT_LT(eval::RotationAngle(refined.R * c.pose.R.transpose()), 1e-6);
  EXPECT_LT((refined.Center() - c.pose.Center()).norm(), 1e-5);
}

TEST(AbsolutePose, SameSeedSameResult) {
  const Correspondences c = Make(200, 1e-3, 0.3, 5);
  const AbsolutePose a = EstimateAbsolutePose(c.bearings, c.points, Options(1e-3, 9));
  const AbsolutePose b = EstimateAbsolutePose(c.bearings, c.points, Options(1e-3, 9));
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.pose.R, b.pose.R);
  EXPECT_EQ(a.pose.t, b.pose.t);
}

TEST(AbsolutePose, TooFewCorrespondencesOrInliersAreReported) {
  const Correspondences few = Make(10, 1e-3, 0, 6);
  EXPECT_EQ(EstimateAbsolutePose(few.bearings, few.points, Options(1e-3)).status,
            AbsolutePoseStatus::kTooFewCorrespondences);
  // All wrong: no pose explains 15 of them.
  Correspondences wrong = Make(60, 1e-3, 0, 7);
  synth::Rng rng(8);
  for (Vec3d& X : wrong.points) X = Vec3d(rng.Uniform(-50, 50), rng.Uniform(-50, 50), rng.Uniform(-50, 50));
  const AbsolutePose r = EstimateAbsolutePose(wrong.bearings, wrong.points, Options(1e-3));
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.status == AbsolutePoseStatus::kTooFewInliers || r.status == AbsolutePoseStatus::kNoModel)
      << ToString(r.status);
}

TEST(AbsolutePose, BadInputThrows) {
  const Correspondences c = Make(30, 1e-3, 0, 9);
  std::vector<Vec3d> fewer(c.points.begin(), c.points.end() - 1);
  EXPECT_THROW(EstimateAbsolutePose(c.bearings, fewer, Options(1e-3)), InvalidArgument);
  AbsolutePoseOptions o = Options(1e-3);
  o.ransac.probability = 1;
  EXPECT_THROW(EstimateAbsolutePose(c.bearings, c.points, o), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
