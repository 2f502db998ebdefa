#include "v2m/dense/triangulation_prior.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace v2m::dense {
namespace {

constexpr int kW = 120, kH = 90;

// Sparse points on the plane n·X = 1 seen by K [I | 0]: 1/d is affine in the
// pixel, 1/d(x, y) = n · K⁻¹ (x, y, 1).
struct PlaneScene {
  Mat3d Kinv = Mat3d::Identity();
  Vec3d n{0.01, -0.02, 0.1};
  double Depth(double x, double y) const { return 1 / n.dot(Kinv * Vec3d(x, y, 1)); }
};

std::vector<Vec2d> RandomPixels(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, kW - 1), uy(0, kH - 1);
  std::vector<Vec2d> p = {{0, 0}, {kW - 1, 0}, {0, kH - 1}, {kW - 1, kH - 1}};  // hull = image
  for (int i = 0; i < count; ++i) p.emplace_back(ux(rng), uy(rng));
  return p;
}

TEST(TriangulationPrior, InverseDepthInterpolationIsExactOnAPlane) {
  PlaneScene scene;
  Mat3d K;
  K << 100, 0, 60, 0, 100, 45, 0, 0, 1;
  scene.Kinv = K.inverse();
  const std::vector<Vec2d> pixels = RandomPixels(40, 7);
  std::vector<double> depths;
  for (const Vec2d& p : pixels) depths.push_back(scene.Depth(p.x(), p.y()));
  const Triangulation tri = TriangulateInImage(pixels, depths, kW, kH, /*inverse_depth=*/true);
  ASSERT_GT(tri.triangles.size(), 40u);
  double worst = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      ASSERT_GE(tri.Triangle(x, y), 0) << x << "," << y;  // the hull is the whole image
      const double truth = scene.Depth(x, y);
      worst = std::max(worst, std::abs(tri.depth[y * kW + x] - truth) / truth);
    }
  EXPECT_LT(worst, 1e-6);  // float storage
}

TEST(TriangulationPrior, DepthInterpolationIsExactWhereDepthIsAffine) {
  // (4.9) interpolates d itself: exact when d is affine in the image.
  const std::vector<Vec2d> pixels = RandomPixels(30, 3);
  std::vector<double> depths;
  for (const Vec2d& p : pixels) depths.push_back(20 + 0.1 * p.x() - 0.05 * p.y());
  const Triangulation tri = TriangulateInImage(pixels, depths, kW, kH, false);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) EXPECT_NEAR(tri.depth[y * kW + x], 20 + 0.1 * x - 0.05 * y, 1e-4);
}

TEST(TriangulationPrior, EveryHullPixelBelongsToExactlyOneTriangle) {
  // Vertices on integer pixels put many pixels exactly on shared edges.
  std::vector<Vec2d> pixels;
  std::vector<double> depths;
  for (int y = 0; y < kH; y += 15)
    for (int x = 0; x < kW; x += 20) pixels.emplace_back(x, y), depths.push_back(5);
  const Triangulation tri = TriangulateInImage(pixels, depths, kW, kH, false);
  long long area = 0;
  for (int t = 0; t < static_cast<int>(tri.triangles.size()); ++t) area += std::lround(tri.Area(t));
  // The hull [0, 100] × [0, 75]: every pixel of it labelled, none outside.
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) EXPECT_EQ(tri.Triangle(x, y) >= 0, x <= 100 && y <= 75) << x << "," << y;
  EXPECT_EQ(area, 100 * 75);
  // g(x, T) is 0 at a vertex.
  EXPECT_FLOAT_EQ(tri.vertex_distance[15 * kW + 20], 0.f);
}

TEST(TriangulationPrior, TooFewPointsGiveNoPrior) {
  const Triangulation tri = TriangulateInImage({{1, 1}, {50, 50}, {50.2, 50.1}}, {3, 3, 3}, kW, kH, false);
  EXPECT_TRUE(tri.triangles.empty());  // the third point is a duplicate of the second (half-pixel cell)
  EXPECT_EQ(tri.Triangle(10, 10), -1);
}

TEST(TriangulationPrior, TermFollowsEquation422) {
  PriorOptions o;
  o.amplitude = 50, o.sigma = 10, o.j0 = 2;
  EXPECT_DOUBLE_EQ(PriorTerm(o, 0, 5, 5), -50);
  EXPECT_DOUBLE_EQ(PriorTerm(o, 0, 6, 5), -25);
  EXPECT_DOUBLE_EQ(PriorTerm(o, 0, 8, 5), 0);
  EXPECT_NEAR(PriorTerm(o, 10, 5, 5), -50 * std::exp(-1.0), 1e-12);
  o.sigma = 0;  // only the vertices themselves
  EXPECT_DOUBLE_EQ(PriorTerm(o, 0.5, 5, 5), -50);
  EXPECT_DOUBLE_EQ(PriorTerm(o, 1.5, 5, 5), 0);
}

TEST(TriangulationPrior, ConsistentTrianglesSnapToTheInterpolatedDepth) {
  const std::vector<Vec2d> pixels = RandomPixels(20, 11);
  std::vector<double> depths;
  for (const Vec2d& p : pixels) depths.push_back(10 + 0.02 * p.x());
  const Triangulation tri = TriangulateInImage(pixels, depths, kW, kH, false);
  const InverseDepthLabels labels(8, 14, 40);
  // Labels = ⌊j_T⌋ everywhere except in the left half, where they are far off.
  std::vector<std::int16_t> chosen(kW * kH);
  std::vector<float> depth(kW * kH, 1.f);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double jt = labels.Label(tri.depth[y * kW + x]);
      chosen[y * kW + x] = static_cast<std::int16_t>(x < kW / 2 ? 0 : std::floor(jt));
    }
  PriorOptions o;
  o.gamma = 0.75;
  o.snap = false;  // counted, not snapped
  std::vector<float> unchanged = depth;
  const ConsistencyResult counted = ApplyTriangleConsistency(tri, o, chosen, nullptr, labels, cv::Mat(), unchanged);
  EXPECT_GT(counted.consistent_triangles, 0);
  EXPECT_EQ(counted.snapped_pixels, 0);
  EXPECT_EQ(unchanged, depth);
  o.snap = true;
  const ConsistencyResult r = ApplyTriangleConsistency(tri, o, chosen, nullptr, labels, cv::Mat(), depth);
  EXPECT_EQ(r.consistent, counted.consistent);
  EXPECT_GT(r.consistent_triangles, 0);
  EXPECT_LT(r.consistent_triangles, static_cast<int>(tri.triangles.size()));
  for (std::size_t t = 0; t < tri.triangles.size(); ++t) {
    double xmin = kW;
    for (int v : tri.triangles[t]) xmin = std::min(xmin, tri.vertices[v].x());
    if (xmin >= kW / 2) {
      EXPECT_TRUE(r.consistent[t]) << t;  // wholly in the right half
    }
  }
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const int t = tri.Triangle(x, y);
      if (r.consistent[t]) {
        EXPECT_FLOAT_EQ(depth[y * kW + x], tri.depth[y * kW + x]);
      } else {
        EXPECT_FLOAT_EQ(depth[y * kW + x], 1.f);
      }
    }
}

}  // namespace
}  // namespace v2m::dense
