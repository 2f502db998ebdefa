#include "v2m/texture/visibility.h"

#include "v2m/core/error.h"
#include "v2m/texture/test_scene.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::texture {
namespace {

using testing::MakeView;

// Camera at the origin looking along +z, 200×200, f = 100.
Camera Front() {
  Camera c;
  c.intrinsics.width = c.intrinsics.height = 200;
  c.intrinsics.fx = c.intrinsics.fy = 100;
  c.intrinsics.cx = c.intrinsics.cy = 99.5;
  c.pose.R = Mat3d::Identity();
  c.pose.t = Vec3d::Zero();
  return c;
}

struct Fixture {
  TriangleMesh mesh;
  std::vector<TextureView> views;
  std::unique_ptr<RayCaster> caster;
  VisibilityOptions options;
  FaceViewTester::Result Test(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    if (!caster) caster = std::make_unique<RayCaster>(mesh);
    FaceViewTester tester(views, *caster, options, 100);
    FaceViewTester::Result r;
    tester.Test(a, b, c, 0, &r);
    return r;
  }
  void Add(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    const auto n = static_cast<std::uint32_t>(mesh.vertices.size());
    for (const Vec3d* p : {&a, &b, &c}) mesh.vertices.push_back(p->cast<float>());
    mesh.faces.push_back({n, n + 1, n + 2});
  }
};

// Facing the camera (normal −z): a, c, b of the triangle below.
const Vec3d kA(-1, -1, 10), kB(1, -1, 10), kC(0, 1, 10);

TEST(Visibility, FrontFacingTriangleHasTheAnalyticScore) {
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  f.Add(kA, kC, kB);
  const auto r = f.Test(kA, kC, kB);
  ASSERT_EQ(r.candidates.size(), 1u);
  // Projected area = world area · (f / z)² = 2 · 10².
  EXPECT_NEAR(r.candidates[0].area_px, 200.0, 1e-3);
  // c1 = |G C| (1 − cos α), G = (0, −1/3, 10), cos α = 10 / |G C|.
  const double dist = std::sqrt(100.0 + 1.0 / 9.0);
  EXPECT_NEAR(r.candidates[0].c1, dist - 10.0, 1e-5);
  EXPECT_TRUE(r.partly_seen);
}

TEST(Visibility, BackFacingOnlyWhenTwoSided) {
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  f.Add(kA, kB, kC);
  EXPECT_TRUE(f.Test(kA, kB, kC).candidates.empty());
  f.options.two_sided = true;
  EXPECT_EQ(f.Test(kA, kB, kC).candidates.size(), 1u);
}

TEST(Visibility, BehindTheCameraIsUnseen) {
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  const Vec3d a(-1, -1, -10), b(0, 1, -10), c(1, -1, -10);
  f.Add(a, b, c);
  const auto r = f.Test(a, b, c);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_FALSE(r.partly_seen);
}

TEST(Visibility, PartlyOutsideTheImageIsNotWhole) {
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  // x up to 15 at z = 10 projects to u = 99.5 + 150: outside.
  const Vec3d a(-1, -1, 10), b(0, 1, 10), c(15, -1, 10);
  f.Add(a, b, c);
  const auto r = f.Test(a, b, c);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_TRUE(r.partly_seen);
  EXPECT_GT(r.max_partial_extent_px, 100);
}

TEST(Visibility, OccluderRejectsTheView) {
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  f.Add(kA, kC, kB);
  // A small plate at z = 5 in front of one vertex only (kA's ray crosses z = 5 at (−0.5, −0.5)).
  f.Add({-0.6, -0.6, 5}, {-0.4, -0.6, 5}, {-0.5, -0.4, 5});
  const auto r = f.Test(kA, kC, kB);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(r.rejected_occluded, 1u);
  EXPECT_TRUE(r.partly_seen);  // the rest of the face is visible
}

TEST(Visibility, NearCopyWithinTheMarginDoesNotOcclude) {
  // A second, larger copy of the face 0.1 % of the depth in front of it (a
  // fused mesh's duplicate within the depth uncertainty): the same surface.
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  f.Add(kA, kC, kB);
  const double z = 10 - 0.001 * 10;
  f.Add({-3, -3, z}, {0, 3, z}, {3, -3, z});
  auto r = f.Test(kA, kC, kB);
  EXPECT_EQ(r.candidates.size(), 1u);
  EXPECT_EQ(r.rejected_occluded, 0u);
  // Without the margin (the old 1e-4 of the ray length) the copy hides it.
  f.options.occlusion_margin = 0;
  r = f.Test(kA, kC, kB);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(r.rejected_occluded, 1u);
}

TEST(Visibility, OccluderBeyondTheMarginStillOccludes) {
  // The same plate 2 % of the depth in front (4× the default margin): a
  // real occluder (a roof edge above a facade).
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  f.Add(kA, kC, kB);
  const double z = 10 - 0.02 * 10;
  f.Add({-3, -3, z}, {0, 3, z}, {3, -3, z});
  const auto r = f.Test(kA, kC, kB);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(r.rejected_occluded, 1u);
}

// A face tilted so that cos α ≈ 0.1 in Front(): normal (0, −0.995, −0.0995) roughly.
struct GrazingFace {
  Vec3d a{-1, 0, 10}, b{1, 0, 10}, c{0, 0.1, 9};  // spans x and a slope of dz/dy = −10
  double Cos() const {
    const Vec3d n = (c - a).cross(b - a).normalized();
    const Vec3d g = (a + b + c) / 3;
    return n.dot(-g) / g.norm();
  }
};

TEST(Visibility, GrazingAngleIsRejectedWithoutTheFallback) {
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  const GrazingFace t;
  const double cos_a = t.Cos();
  ASSERT_GT(cos_a, 0.05);
  ASSERT_LT(cos_a, 0.2);
  f.Add(t.a, t.c, t.b);
  f.options.fallback_min_cos = f.options.min_cos_angle;  // off
  EXPECT_TRUE(f.Test(t.a, t.c, t.b).candidates.empty());
  f.options.fallback_min_cos = 1.5 * cos_a;  // on, but the face is more grazing still
  EXPECT_TRUE(f.Test(t.a, t.c, t.b).candidates.empty());
  f.options.min_cos_angle = 0.5 * cos_a;
  EXPECT_EQ(f.Test(t.a, t.c, t.b).candidates.size(), 1u);
}

TEST(Visibility, AFaceSeenOnlyAtAGrazingAngleTakesThatView) {
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  const GrazingFace t;
  f.Add(t.a, t.c, t.b);
  auto r = f.Test(t.a, t.c, t.b);  // default fallback_min_cos 0.05 < cos α < min_cos_angle 0.2
  ASSERT_EQ(r.candidates.size(), 1u);
  EXPECT_EQ(r.grazing, 1u);
  EXPECT_EQ(r.rejected_occluded, 0u);
  // A view from below that sees it squarely (cos ≈ 1, 20 units along its
  // normal from the centroid) is the only candidate: the grazing one is a fallback.
  const Vec3d n = (t.c - t.a).cross(t.b - t.a).normalized();
  const Vec3d g = (t.a + t.b + t.c) / 3;
  f.views.push_back(MakeView("below", testing::LookAt(g + 20 * n, g, 200, 200, 100), cv::Scalar(90, 90, 90)));
  r = f.Test(t.a, t.c, t.b);
  ASSERT_EQ(r.candidates.size(), 1u);
  EXPECT_EQ(r.candidates[0].view, 1u);
  EXPECT_EQ(r.grazing, 0u);
}

TEST(Visibility, DepthTestUsesTwoEps) {
  Fixture f;
  TextureView v = MakeView("front", Front(), cv::Scalar(90, 90, 90));
  v.depth = DepthMap(200, 200);
  std::fill(v.depth.depth().begin(), v.depth.depth().end(), 10.5f);  // |10.5 − 10| < 2·0.05·10.5
  f.views.push_back(v);
  f.Add(kA, kC, kB);
  EXPECT_EQ(f.Test(kA, kC, kB).candidates.size(), 1u);
  std::fill(f.views[0].depth.depth().begin(), f.views[0].depth.depth().end(), 8.0f);  // |8 − 10| > 2·0.05·8
  const auto r = f.Test(kA, kC, kB);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(r.rejected_depth, 1u);
}

// Front() moved by dx along x (still looking along +z).
Camera FrontAt(double dx) {
  Camera c = Front();
  c.pose.t = Vec3d(-dx, 0, 0);
  return c;
}

TEST(Visibility, NoDepthUnderTheFaceLeavesTheDecisionToTheRays) {
  // The depth map has no depth anywhere (0: filtered, or no texture to
  // match): no evidence against the view, and the rays see the face.
  Fixture f;
  TextureView v = MakeView("front", Front(), cv::Scalar(90, 90, 90));
  v.depth = DepthMap(200, 200);
  f.views.push_back(v);
  f.Add(kA, kC, kB);
  auto r = f.Test(kA, kC, kB);
  ASSERT_EQ(r.candidates.size(), 1u);
  EXPECT_EQ(r.rejected_depth, 0u);
  EXPECT_EQ(r.without_depth, 1u);
  // An occluder still hides it: the rays decide.
  f.Add({-3, -3, 5}, {0, 3, 5}, {3, -3, 5});
  f.caster.reset();
  r = f.Test(kA, kC, kB);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(r.rejected_occluded, 1u);
}

TEST(Visibility, DepthMissingAtTheCentroidIsJudgedAtTheVertices) {
  // No depth in an 11 × 11 block around the centroid's pixel, the right depth
  // elsewhere: the vertices' depths confirm the face.
  Fixture f;
  TextureView v = MakeView("front", Front(), cv::Scalar(90, 90, 90));
  v.depth = DepthMap(200, 200);
  std::fill(v.depth.depth().begin(), v.depth.depth().end(), 10.0f);
  const Vec2d g = Front().intrinsics.Project((kA + kB + kC) / 3);
  for (int y = -5; y <= 5; ++y)
    for (int x = -5; x <= 5; ++x) v.depth.at(static_cast<int>(g.x()) + x, static_cast<int>(g.y()) + y) = 0;
  f.views.push_back(v);
  f.Add(kA, kC, kB);
  auto r = f.Test(kA, kC, kB);
  ASSERT_EQ(r.candidates.size(), 1u);
  EXPECT_EQ(r.without_depth, 0u);
  // A wrong depth at the vertices (8 against 10) rejects it there.
  for (float& d : f.views[0].depth.depth())
    if (d > 0) d = 8.0f;
  r = f.Test(kA, kC, kB);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(r.rejected_depth, 1u);
}

TEST(Visibility, ViewsWithoutDepthYieldToAViewWhoseDepthConfirmsTheFace) {
  Fixture f;
  TextureView confirmed = MakeView("confirmed", FrontAt(0.5), cv::Scalar(90, 90, 90));
  confirmed.depth = DepthMap(200, 200);
  std::fill(confirmed.depth.depth().begin(), confirmed.depth.depth().end(), 10.0f);
  TextureView unknown = MakeView("unknown", FrontAt(-0.5), cv::Scalar(90, 90, 90));
  unknown.depth = DepthMap(200, 200);
  f.views = {confirmed, unknown};
  f.Add(kA, kC, kB);
  auto r = f.Test(kA, kC, kB);
  ASSERT_EQ(r.candidates.size(), 1u);
  EXPECT_EQ(r.candidates[0].view, 0u);
  EXPECT_EQ(r.rejected_unconfirmed, 1u);
  // Without the confirming view's depth both are candidates again.
  std::fill(f.views[0].depth.depth().begin(), f.views[0].depth.depth().end(), 0.0f);
  r = f.Test(kA, kC, kB);
  EXPECT_EQ(r.candidates.size(), 2u);
  EXPECT_EQ(r.without_depth, 2u);
}

TEST(Visibility, RefinementSplitsFacesSeenOnlyInPart) {
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  const Vec3d a(-5, -5, 10), b(-5, 5, 10), c(30, 0, 10);  // normal −z, far beyond the right border
  f.Add(a, b, c);
  RayCaster caster(f.mesh);
  RefineOptions refine;
  const VisibleMesh out = ComputeVisibility(f.mesh, f.views, caster, f.options, refine);
  EXPECT_GT(out.mesh.faces.size(), 1u);
  EXPECT_GT(out.stats.wholly_seen, 0u);
  EXPECT_NEAR(out.mesh.SurfaceArea(), f.mesh.SurfaceArea(), 1e-3 * f.mesh.SurfaceArea());
  for (std::uint32_t s : out.source_face) EXPECT_EQ(s, 0u);
  // Every piece with a candidate projects inside the image.
  for (std::size_t i = 0; i < out.mesh.faces.size(); ++i)
    if (!out.candidates.of(i).empty()) {
      for (std::uint32_t v : out.mesh.faces[i])
        EXPECT_TRUE(Front().intrinsics.InImage(Front().Project(out.mesh.vertices[v].cast<double>())));
    }
  RefineOptions off;
  off.enabled = false;
  EXPECT_EQ(ComputeVisibility(f.mesh, f.views, caster, f.options, off).stats.wholly_seen, 0u);
}

// A grid of faces that all cross the image border: every one wants splits,
// so only the absolute budget stops the refinement, and it is never exceeded.
TEST(Visibility, RefinementNeverExceedsTheFaceBudget) {
  Fixture f;
  f.views.push_back(MakeView("front", Front(), cv::Scalar(90, 90, 90)));
  for (int i = 0; i < 20; ++i) {
    const double y = -10 + i;
    f.Add({-5, y, 10}, {-5, y + 1, 10}, {30, y + 0.5, 10});
  }
  RayCaster caster(f.mesh);
  RefineOptions unbounded;
  const std::size_t free_faces = ComputeVisibility(f.mesh, f.views, caster, f.options, unbounded).mesh.faces.size();
  for (const std::int64_t budget : {20, 21, 57, 200}) {
    RefineOptions refine;
    refine.max_faces = budget;
    const VisibleMesh out = ComputeVisibility(f.mesh, f.views, caster, f.options, refine);
    EXPECT_LE(out.mesh.faces.size(), static_cast<std::size_t>(budget)) << budget;
    EXPECT_TRUE(out.stats.budget_reached) << budget;
    EXPECT_NEAR(out.mesh.SurfaceArea(), f.mesh.SurfaceArea(), 1e-3 * f.mesh.SurfaceArea());
  }
  ASSERT_GT(free_faces, 200u);  // the budgets above did bind
  TextureOptions bad;
  bad.refine.max_faces = -1;
  EXPECT_THROW(bad.Check(), InvalidArgument);
}

}  // namespace
}  // namespace v2m::texture
