#include "v2m/tessellate/lift.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/tessellate/sequence.h"
#include "v2m/tessellate/test_scenes.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::tessellate {
namespace {

constexpr int kW = 320, kH = 240;
constexpr double kF = 300, kHeight = 10;

Camera Nadir(double x, double y = 0) { return test::MakeCamera(kW, kH, kF, {x, y, kHeight}, true); }
DepthMap Ground(const Camera& c) { return test::PlaneDepth(c, Vec3d::UnitZ(), 0); }

// Whether all three vertices of triangle `t` project into `other` at least
// `margin` pixels inside (then, by convexity, all of its pixels do), or all
// outside it on the right.
bool InsideOf(const Tessellation& tess, const TessTriangle& t, const FrameGeometry& other, double margin) {
  for (std::int32_t v : t.v) {
    double u, w;
    other.Project(tess.vertices[v].point, &u, &w);
    if (u < margin || w < margin || u > other.width() - 1 - margin || w > other.height() - 1 - margin) return false;
  }
  return true;
}
bool RightOf(const Tessellation& tess, const TessTriangle& t, const FrameGeometry& other) {
  for (std::int32_t v : t.v) {
    double u, w;
    other.Project(tess.vertices[v].point, &u, &w);
    if (u < other.width() + 1) return false;
  }
  return true;
}

TEST(Lift, TheSecondViewOfASurfaceIsRemovedAsRedundant) {
  LiftFuser lift(LiftOptions{});
  const Camera c1 = Nadir(0), c2 = Nadir(5);  // footprints 10.6 m wide: half overlap
  const FrameGeometry g1(c1), g2(c2);
  Tessellation t1 = Tessellate(Ground(c1), g1, RtdqtOptions{});
  Tessellation t2 = Tessellate(Ground(c2), g2, RtdqtOptions{});
  const LiftResult r1 = lift.AddFrame(t1, g1);
  EXPECT_EQ(r1.kept, static_cast<std::int64_t>(t1.triangles.size()));  // nothing to test against yet
  const LiftResult r2 = lift.AddFrame(t2, g2);
  int inside = 0, outside = 0;
  for (std::size_t i = 0; i < t2.triangles.size(); ++i) {
    if (InsideOf(t2, t2.triangles[i], g1, 1)) {
      ++inside;
      EXPECT_EQ(r2.fate[i], TriangleFate::kRedundant) << i;
      EXPECT_EQ(r2.counts[i].redundant, r2.counts[i].area);
    } else if (RightOf(t2, t2.triangles[i], g1)) {
      ++outside;
      EXPECT_EQ(r2.fate[i], TriangleFate::kKept) << i;
      EXPECT_EQ(r2.counts[i].redundant, 0);
    }
  }
  EXPECT_GT(inside, 10);
  EXPECT_GT(outside, 10);
  EXPECT_EQ(r2.kept + r2.redundant + r2.occluded, static_cast<std::int64_t>(t2.triangles.size()));
  EXPECT_EQ(r2.occluded, 0);
}

TEST(Lift, ASurfaceInFrontOfAnOlderOneIsDeletedAsInconsistent) {
  LiftFuser lift(LiftOptions{});
  const Camera c1 = Nadir(0), c2 = Nadir(1);
  const FrameGeometry g1(c1), g2(c2);
  Tessellation t1 = Tessellate(Ground(c1), g1, RtdqtOptions{});
  DepthMap d2 = Ground(c2);
  for (int y = 40; y <= 80; ++y)
    for (int x = 60; x <= 100; ++x) d2.at(x, y) = 7;  // a floating patch 3 m above the ground frame 1 saw
  Tessellation t2 = Tessellate(d2, g2, RtdqtOptions{});
  lift.AddFrame(t1, g1);
  const LiftResult r2 = lift.AddFrame(t2, g2);
  int patch = 0;
  for (std::size_t i = 0; i < t2.triangles.size(); ++i) {
    const TessTriangle& t = t2.triangles[i];
    if (!t.surface()) continue;
    bool on_patch = true;
    for (std::int32_t v : t.v) on_patch = on_patch && t2.vertices[v].depth == 7.f;
    if (on_patch) {
      ++patch;
      EXPECT_EQ(r2.fate[i], TriangleFate::kOccluded) << i;
      EXPECT_GT(r2.counts[i].occluded, 0.1 * r2.counts[i].area);
    }
  }
  EXPECT_GT(patch, 4);
  EXPECT_GT(r2.redundant, 0);  // the ground around it was seen before
}

TEST(Lift, OnlyTheLastWindowFramesAreTestedAgainst) {
  for (int window : {1, 2}) {
    SCOPED_TRACE(window);
    LiftOptions o;
    o.window = window;
    LiftFuser lift(o);
    const Camera a = Nadir(0), far = Nadir(100);
    const FrameGeometry ga(a), gf(far);
    Tessellation t1 = Tessellate(Ground(a), ga, RtdqtOptions{});
    Tessellation t2 = Tessellate(Ground(far), gf, RtdqtOptions{});
    Tessellation t3 = Tessellate(Ground(a), ga, RtdqtOptions{});
    lift.AddFrame(t1, ga);
    lift.AddFrame(t2, gf);
    const LiftResult r3 = lift.AddFrame(t3, ga);
    EXPECT_EQ(lift.window_size(), static_cast<std::size_t>(window));
    if (window == 1) EXPECT_EQ(r3.kept, static_cast<std::int64_t>(t3.triangles.size()));
    else EXPECT_EQ(r3.redundant, static_cast<std::int64_t>(t3.triangles.size()));
  }
}

TEST(Lift, DominantPlanesMoveNoisyVerticesOntoThePlane) {
  const Camera c = Nadir(0);
  const FrameGeometry g(c);
  DepthMap d = Ground(c);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) d.at(x, y) *= static_cast<float>(1 + 0.0005 * std::sin(0.7 * x + 1.3 * y));
  Tessellation t = Tessellate(d, g, RtdqtOptions{});
  int planes = 0;
  std::int64_t moved = 0;
  const std::vector<std::uint8_t> in_plane = ApplyDominantPlanes(t, g, PlaneOptions{}, 7, &planes, &moved);
  EXPECT_EQ(planes, 1);
  EXPECT_EQ(moved, static_cast<std::int64_t>(t.vertices.size()));
  // All vertices now on one plane, close to z = 0.
  const Vec3d n = (t.vertices[1].point - t.vertices[0].point).cross(t.vertices[2].point - t.vertices[0].point).normalized();
  for (const TessVertex& v : t.vertices) {
    EXPECT_NEAR(n.dot(v.point - t.vertices[0].point), 0, 1e-4);
    EXPECT_NEAR(v.point.z(), 0, 0.02);
  }
  for (std::uint8_t p : in_plane) EXPECT_EQ(p, 1);
}

TEST(Lift, FusedSequenceHoldsASurfaceSeenTwiceOnce) {
  const Camera c = Nadir(0);
  const double footprint = (kW - 1) / kF * kHeight * ((kH - 1) / kF * kHeight);
  for (FusionMode mode : {FusionMode::kNone, FusionMode::kLift}) {
    SCOPED_TRACE(ToString(mode));
    SequenceOptions o;
    o.fusion = mode;
    SequenceFuser fuser(o);
    for (int i = 0; i < 2; ++i) fuser.AddFrame({v2m::testing::Numbered("f", i), c, Ground(c), {}, i});
    const FusedModel m = fuser.Finish();
    EXPECT_NEAR(m.mesh.SurfaceArea(), (mode == FusionMode::kNone ? 2 : 1) * footprint, 1e-3 * footprint);
    EXPECT_EQ(m.face_frame.size(), m.mesh.faces.size());
    EXPECT_EQ(m.totals.kept + m.totals.redundant, m.totals.triangles_in);
  }
}

TEST(Lift, VertexFusionWeldsCoincidentVertices) {
  const Camera c = Nadir(0);
  SequenceOptions o;
  o.fusion = FusionMode::kLift;
  o.lift.tau_redundant = 1;  // keep the duplicate, to see its vertices weld
  o.vertex_fusion.enabled = true;
  SequenceFuser fuser(o);
  const FrameReport r0 = fuser.AddFrame({"a", c, Ground(c), {}, 0});
  const FrameReport r1 = fuser.AddFrame({"b", c, Ground(c), {}, 1});
  EXPECT_EQ(r0.fused_vertices, 0);
  EXPECT_EQ(r1.fused_vertices, r1.vertices);
  const FusedModel m = fuser.Finish();
  EXPECT_EQ(static_cast<std::int64_t>(m.mesh.vertices.size()), r0.vertices);
}

TEST(Lift, BadOptionsAreRejected) {
  LiftOptions o;
  o.window = 0;
  EXPECT_THROW(LiftFuser{o}, InvalidArgument);
  o = {};
  o.eps = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  EXPECT_THROW(ParseFusionMode("fuse"), InvalidArgument);
}

}  // namespace
}  // namespace v2m::tessellate

namespace v2m::tessellate {
namespace {

// Three frames of a ground with boxes on it (depth from the nadir geometry:
// boxes are raised patches), fused in every mode with 1 and 2 threads.
TEST(Sequence, SameMeshForAnyThreadCount) {
  std::vector<Camera> cams;
  for (int i = 0; i < 3; ++i) cams.push_back(Nadir(1.5 * i));
  auto depth_of = [](const Camera& c) {
    DepthMap d = Ground(c);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const Vec3d X = FrameGeometry(c).BackProject(x, y, d.at(x, y));
        if (std::fmod(std::abs(X.x()), 3.0) < 1.2 && std::fmod(std::abs(X.y()), 2.5) < 1.0)
          d.at(x, y) = static_cast<float>(kHeight - 2);  // a 2 m high block
      }
    return d;
  };
  for (FusionMode mode : {FusionMode::kNone, FusionMode::kLift, FusionMode::kFilter}) {
    SCOPED_TRACE(ToString(mode));
    std::vector<TriangleMesh> meshes;
    for (int threads : {1, 2}) {
      SetThreadCount(threads);
      SequenceOptions o;
      o.fusion = mode;
      o.lift.dominant_planes = true;
      o.vertex_fusion.enabled = true;
      SequenceFuser fuser(o, cams);
      for (int i = 0; i < 3; ++i) fuser.AddFrame({v2m::testing::Numbered("f", i), cams[i], depth_of(cams[i]), {}, i});
      meshes.push_back(fuser.Finish().mesh);
    }
    SetThreadCount(0);
    ASSERT_EQ(meshes[0].faces, meshes[1].faces);
    ASSERT_EQ(meshes[0].vertices.size(), meshes[1].vertices.size());
    for (std::size_t v = 0; v < meshes[0].vertices.size(); ++v) EXPECT_EQ(meshes[0].vertices[v], meshes[1].vertices[v]);
    EXPECT_GT(meshes[0].faces.size(), 0u);
  }
}

}  // namespace
}  // namespace v2m::tessellate
