#include "v2m/sfm/triangulation.h"

#include "v2m/core/error.h"
#include "v2m/sfm/bearing_vectors.h"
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

// Cameras on a line along x, looking along +z (identity rotation, slightly
// turned), spaced `step` apart.
std::vector<Pose> LineOfCameras(int n, double step) {
  std::vector<Pose> poses;
  for (int i = 0; i < n; ++i) {
    const Mat3d R = Eigen::AngleAxisd(0.02 * i, Vec3d::UnitY()).toRotationMatrix();
    poses.push_back(Pose::FromCenter(R, Vec3d(step * i, 0, 0)));
  }
  return poses;
}

std::vector<ViewRay> Rays(const std::vector<Pose>& poses, const Vec3d& X, double sigma, synth::Rng& rng) {
  std::vector<ViewRay> rays;
  for (const Pose& p : poses) rays.push_back(MakeRay(p, Perturb(p.Transform(X).normalized(), sigma, rng)));
  return rays;
}

TriangulationOptions Options(double max_error = 3e-3, double min_angle = 1.5) {
  TriangulationOptions o;
  o.max_error_rad = max_error;
  o.min_angle_deg = min_angle;
  return o;
}

double SquaredAngularErrors(const std::vector<ViewRay>& rays, const Vec3d& x) {
  double sum = 0;
  for (const ViewRay& r : rays) sum += std::pow(AngularError(r, x), 2);
  return sum;
}

TEST(Triangulation, ExactRaysGiveTheExactPoint) {
  synth::Rng rng(1);
  const Vec3d X(0.7, -0.3, 8);
  const TriangulatedPoint p = TriangulatePoint(Rays(LineOfCameras(3, 0.5), X, 0, rng), Options());
  ASSERT_TRUE(p.ok()) << ToString(p.status);
  EXPECT_LT((p.xyz - X).norm(), 1e-9);
  EXPECT_EQ(p.inlier_views.size(), 3u);
  // Angle at the point between the outer centres (0 and 1 m away along x).
  EXPECT_NEAR(p.angle_deg, AngleBetween(X - Vec3d(0, 0, 0), X - Vec3d(1, 0, 0)) * 180 / kPi, 1e-9);
}

TEST(Triangulation, NoisyRaysAccuracyAndRefinement) {
  synth::Rng rng(2);
  const std::vector<Pose> poses = LineOfCameras(4, 0.6);
  const double sigma = 1e-3;
  double sum_rel = 0;
  int n = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3d X(rng.Uniform(-3, 3), rng.Uniform(-2, 2), rng.Uniform(6, 12));
    const std::vector<ViewRay> rays = Rays(poses, X, sigma, rng);
    Vec3d mid;
    ASSERT_TRUE(MidpointTriangulation(rays, mid));
    const TriangulatedPoint p = TriangulatePoint(rays, Options(5 * sigma));
    ASSERT_TRUE(p.ok()) << ToString(p.status);
    // Gauss–Newton lowers the angular cost it minimises.
    EXPECT_LE(SquaredAngularErrors(rays, p.xyz), SquaredAngularErrors(rays, mid) * (1 + 1e-9));
    sum_rel += (p.xyz - X).norm() / X.z();
    ++n;
  }
  // Depth error ≈ σ · depth / (baseline-to-depth ratio ~ 0.2): about 0.5 % of the depth.
  EXPECT_LT(sum_rel / n, 0.01);
}

TEST(Triangulation, AngleTestRejectsNearParallelRays) {
  synth::Rng rng(3);
  const Vec3d X(0.2, 0.1, 10);
  // 5 cm baseline at 10 m: 0.29°.
  const TriangulatedPoint narrow = TriangulatePoint(Rays(LineOfCameras(2, 0.05), X, 0, rng), Options());
  EXPECT_EQ(narrow.status, TriangulationStatus::kSmallAngle);
  EXPECT_NEAR(narrow.angle_deg, 0.286, 0.01);
  // The same rays pass with a lower minimum angle.
  EXPECT_TRUE(TriangulatePoint(Rays(LineOfCameras(2, 0.05), X, 0, rng), Options(3e-3, 0.2)).ok());
  // 50 cm: 2.9°.
  EXPECT_TRUE(TriangulatePoint(Rays(LineOfCameras(2, 0.5), X, 0, rng), Options()).ok());
  // Exactly parallel rays.
  const std::vector<ViewRay> parallel = {{Vec3d(0, 0, 0), Vec3d::UnitZ()}, {Vec3d(1, 0, 0), Vec3d::UnitZ()}};
  EXPECT_EQ(TriangulatePoint(parallel, Options()).status, TriangulationStatus::kSmallAngle);
}

TEST(Triangulation, OutlierViewIsDropped) {
  synth::Rng rng(4);
  const std::vector<Pose> poses = LineOfCameras(4, 0.5);
  const Vec3d X(0.5, 0.5, 9);
  std::vector<ViewRay> rays = Rays(poses, X, 5e-4, rng);
  rays[2].direction = (Eigen::AngleAxisd(0.02, Vec3d::UnitX()) * rays[2].direction).normalized();  // 1.1° off
  const TriangulatedPoint p = TriangulatePoint(rays, Options(2e-3));
  ASSERT_TRUE(p.ok()) << ToString(p.status);
  EXPECT_EQ(p.inlier_views, (std::vector<int>{0, 1, 3}));
  EXPECT_LT((p.xyz - X).norm(), 0.05);
  EXPECT_LE(p.max_error_rad, 2e-3);
}

TEST(Triangulation, TwoViewsThatDisagreeFail) {
  synth::Rng rng(5);
  std::vector<ViewRay> rays = Rays(LineOfCameras(2, 0.5), Vec3d(0, 0, 9), 0, rng);
  rays[1].direction = (Eigen::AngleAxisd(0.02, Vec3d::UnitX()) * rays[1].direction).normalized();
  EXPECT_EQ(TriangulatePoint(rays, Options(2e-3)).status, TriangulationStatus::kLargeError);
}

TEST(Triangulation, PointBehindTheCamerasFails) {
  // Rays that diverge: their nearest point lies behind both centres.
  const std::vector<ViewRay> rays = {{Vec3d(0, 0, 0), Vec3d(-0.05, 0, 1).normalized()},
                                     {Vec3d(1, 0, 0), Vec3d(0.05, 0, 1).normalized()}};
  EXPECT_EQ(TriangulatePoint(rays, Options()).status, TriangulationStatus::kBehindCamera);
}

TEST(Triangulation, TooFewViewsAndBadOptions) {
  EXPECT_EQ(TriangulatePoint({}, Options()).status, TriangulationStatus::kTooFewViews);
  EXPECT_EQ(TriangulatePoint({{Vec3d::Zero(), Vec3d::UnitZ()}}, Options()).status, TriangulationStatus::kTooFewViews);
  TriangulationOptions bad = Options();
  bad.max_error_rad = -1;
  EXPECT_THROW(bad.Check(), InvalidArgument);
  bad = Options();
  bad.min_angle_deg = 200;
  EXPECT_THROW(bad.Check(), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
