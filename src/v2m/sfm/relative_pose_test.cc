#include "v2m/sfm/relative_pose.h"

#include "v2m/core/error.h"
#include "v2m/eval/pose_alignment.h"
#include "v2m/sfm/bearing_vectors.h"
#include "v2m/synth/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace v2m::sfm {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFocal = 500;  // the noise σ_px / kFocal is the angular noise

Vec3d Perturb(const Vec3d& bearing, double sigma, synth::Rng& rng) {
  const Vec3d e1 = bearing.unitOrthogonal(), e2 = bearing.cross(e1);
  return (bearing + sigma * (rng.Normal() * e1 + rng.Normal() * e2)).normalized();
}

Vec3d RandomDirection(synth::Rng& rng) {
  return Vec3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
}

struct TwoViews {
  Pose pose2;  // frame 1 = identity
  std::vector<Vec3d> b1, b2;
  std::vector<bool> outlier;
};

// Points in a 90° × 74° field in front of camera 1 at 4–20 m, seen by a second
// camera at `centre2` rotated by `R2`; a fraction of the second bearings
// replaced by random directions in front.
TwoViews MakeTwoViews(int n, const Mat3d& R2, const Vec3d& centre2, double sigma_px, double outliers,
                      std::uint64_t seed) {
  synth::Rng rng(seed);
  TwoViews v;
  v.pose2 = Pose::FromCenter(R2, centre2);
  const double sigma = sigma_px / kFocal;
  while (static_cast<int>(v.b1.size()) < n) {
    const Vec3d x(rng.Uniform(-1, 1), rng.Uniform(-0.75, 0.75), 1);
    const Vec3d X = x.normalized() * rng.Uniform(4, 20);
    const Vec3d X2 = v.pose2.Transform(X);
    if (X2.z() <= 0.3 * X2.norm()) continue;  // outside the second camera's view
    v.b1.push_back(Perturb(X.normalized(), sigma, rng));
    const bool bad = rng.Bernoulli(outliers);
    Vec3d f2 = X2.normalized();
    if (bad) {
      f2 = RandomDirection(rng);
      f2.z() = std::abs(f2.z()) + 0.5;
      f2.normalize();
    }
    v.b2.push_back(Perturb(f2, sigma, rng));
    v.outlier.push_back(bad);
  }
  return v;
}

RelativePoseOptions Options(double sigma_px, std::uint64_t seed = 7) {
  RelativePoseOptions o;
  o.ransac.noise_angle_rad = sigma_px / kFocal;
  o.ransac.seed = seed;
  return o;
}

double RotationErrorDeg(const Mat3d& a, const Mat3d& b) {
  return eval::RotationAngle(a * b.transpose()) * 180 / kPi;
}

Mat3d Rotation(double angle_deg, const Vec3d& axis) {
  return Eigen::AngleAxisd(angle_deg * kPi / 180, axis.normalized()).toRotationMatrix();
}

void ExpectAccurate(const TwoViews& v, const RelativePose& r, double max_rot_deg, double max_dir_deg) {
  ASSERT_TRUE(r.ok()) << ToString(r.status) << ": " << r.message;
  EXPECT_LT(RotationErrorDeg(r.pose.R, v.pose2.R), max_rot_deg);
  const double dir_err = AngleBetween(r.pose.Center(), v.pose2.Center()) * 180 / kPi;
  EXPECT_LT(dir_err, max_dir_deg);
  EXPECT_NEAR(r.pose.t.norm(), 1, 1e-9);
  // The inliers are the true inliers: few outliers among them, few missed.
  int true_in = 0, found_in = 0, found_out = 0;
  for (std::size_t i = 0; i < v.outlier.size(); ++i) true_in += !v.outlier[i];
  for (int i : r.inliers) (v.outlier[i] ? found_out : found_in)++;
  EXPECT_GT(found_in, 0.95 * true_in);
  EXPECT_LT(found_out, 0.02 * static_cast<double>(r.inliers.size()) + 2);
}

TEST(RelativePose, NoiseAndThirtyPercentOutliers) {
  const TwoViews v = MakeTwoViews(400, Rotation(8, Vec3d(0.2, 1, 0.1)), Vec3d(1, 0.2, 0.1), 0.5, 0.3, 1);
  ExpectAccurate(v, EstimateRelativePose(v.b1, v.b2, Options(0.5)), 0.2, 1.5);
}

TEST(RelativePose, NisterSolverAgrees) {
  const TwoViews v = MakeTwoViews(300, Rotation(-5, Vec3d(1, 0.3, 0)), Vec3d(-0.8, 0, 0.4), 0.5, 0.3, 2);
  RelativePoseOptions o = Options(0.5);
  o.solver = FivePointSolver::kNister;
  ExpectAccurate(v, EstimateRelativePose(v.b1, v.b2, o), 0.2, 1.5);
}

TEST(RelativePose, ExactDataIsRecoveredExactly) {
  const TwoViews v = MakeTwoViews(100, Rotation(10, Vec3d(0, 0, 1)), Vec3d(0.5, -0.5, 0), 0, 0, 3);
  RelativePoseOptions o = Options(0.5);
  const RelativePose r = EstimateRelativePose(v.b1, v.b2, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(RotationErrorDeg(r.pose.R, v.pose2.R), 1e-5);
  EXPECT_LT(AngleBetween(r.pose.Center(), v.pose2.Center()), 1e-7);
  EXPECT_EQ(r.inliers.size(), 100u);
}

TEST(RelativePose, RefinementConvergesFromAPerturbedPose) {
  const TwoViews v = MakeTwoViews(100, Rotation(10, Vec3d(0, 0, 1)), Vec3d(0.5, -0.5, 0.2), 0, 0, 10);
  Pose start = v.pose2;
  start.R = Rotation(1, Vec3d(1, 1, 0)) * start.R;
  start.t = (start.t.normalized() + Vec3d(0.05, 0.03, -0.04)).normalized();
  std::vector<int> all(100);
  for (int i = 0; i < 100; ++i) all[i] = i;
  const Pose refined = RefineRelativePose(v.b1, v.b2, all, start);
  EXPECT_LT(RotationErrorDeg(refined.R, v.pose2.R), 1e-6);
  EXPECT_LT(AngleBetween(refined.t, v.pose2.t), 1e-7);
  EXPECT_NEAR(refined.t.norm(), 1, 1e-12);
}

TEST(RelativePose, PureRotationIsDegenerate) {
  const TwoViews v = MakeTwoViews(300, Rotation(6, Vec3d(0.3, 1, 0)), Vec3d::Zero(), 0.5, 0.1, 4);
  const RelativePose r = EstimateRelativePose(v.b1, v.b2, Options(0.5));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status, RelativePoseStatus::kPureRotation) << r.message;
  EXPECT_GT(r.rotation_inliers, 200);
}

TEST(RelativePose, TinyBaselineIsDegenerate) {
  // 2 mm at 4–20 m: parallax far below a pixel.
  const TwoViews v = MakeTwoViews(300, Rotation(3, Vec3d(1, 0, 0)), Vec3d(0.002, 0, 0), 0.5, 0.1, 5);
  const RelativePose r = EstimateRelativePose(v.b1, v.b2, Options(0.5));
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.status == RelativePoseStatus::kPureRotation || r.status == RelativePoseStatus::kSmallBaseline)
      << ToString(r.status);
}

TEST(RelativePose, SmallButSufficientBaselineIsAPose) {
  // 0.3 m at 4–20 m: a median parallax of about 2°.
  const TwoViews v = MakeTwoViews(300, Rotation(3, Vec3d(1, 0, 0)), Vec3d(0.3, 0, 0), 0.5, 0.1, 6);
  const RelativePose r = EstimateRelativePose(v.b1, v.b2, Options(0.5));
  ExpectAccurate(v, r, 0.2, 3.0);
  EXPECT_GT(r.median_parallax_deg, 1.0);
}

TEST(RelativePose, SameSeedSameResult) {
  const TwoViews v = MakeTwoViews(300, Rotation(8, Vec3d(0, 1, 0)), Vec3d(1, 0, 0), 0.5, 0.3, 7);
  const RelativePose a = EstimateRelativePose(v.b1, v.b2, Options(0.5, 11));
  const RelativePose b = EstimateRelativePose(v.b1, v.b2, Options(0.5, 11));
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.pose.R, b.pose.R);
  EXPECT_EQ(a.pose.t, b.pose.t);
  // Another seed: another sample sequence, the same answer within the noise.
  ExpectAccurate(v, EstimateRelativePose(v.b1, v.b2, Options(0.5, 12)), 0.2, 1.5);
}

TEST(RelativePose, TooFewCorrespondencesIsReported) {
  const TwoViews v = MakeTwoViews(7, Rotation(8, Vec3d(0, 1, 0)), Vec3d(1, 0, 0), 0.5, 0, 8);
  const RelativePose r = EstimateRelativePose(v.b1, v.b2, Options(0.5));
  EXPECT_EQ(r.status, RelativePoseStatus::kTooFewCorrespondences);
  EXPECT_NE(r.message.find("7 correspondences"), std::string::npos) << r.message;
  EXPECT_EQ(EstimateRelativePose({}, {}, Options(0.5)).status, RelativePoseStatus::kTooFewCorrespondences);
}

TEST(RelativePose, BadInputThrows) {
  const TwoViews v = MakeTwoViews(40, Rotation(8, Vec3d(0, 1, 0)), Vec3d(1, 0, 0), 0.5, 0, 9);
  std::vector<Vec3d> shorter(v.b2.begin(), v.b2.end() - 1);
  EXPECT_THROW(EstimateRelativePose(v.b1, shorter, Options(0.5)), InvalidArgument);
  RelativePoseOptions o = Options(0.5);
  o.ransac.noise_angle_rad = 0;
  EXPECT_THROW(EstimateRelativePose(v.b1, v.b2, o), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
