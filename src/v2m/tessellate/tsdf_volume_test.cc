#include "v2m/tessellate/tsdf_volume.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/tessellate/test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace v2m::tessellate {
namespace {

// The ground z = 0 with a sphere of radius 2 standing on it, centre (0, 0, 0)
// (its upper half above the ground).
constexpr double kRadius = 2;

double SceneDepth(const FrameGeometry& g, int x, int y) {
  const Vec3d r = g.Ray(x, y), C = g.center();
  double best = r.z() < 0 ? -C.z() / r.z() : INFINITY;  // the ground
  const double a = r.squaredNorm(), b = 2 * C.dot(r), c = C.squaredNorm() - kRadius * kRadius;
  const double disc = b * b - 4 * a * c;
  if (disc >= 0) {
    const double d = (-b - std::sqrt(disc)) / (2 * a);
    if (d > 0 && d < best) best = d;
  }
  return std::isfinite(best) ? best : 0;
}

// Distance of X to the visible scene (ground outside the sphere, the sphere's
// upper half).
double DistanceToScene(const Vec3d& X) {
  const double ground = std::abs(X.z()) + (X.head<2>().norm() < kRadius ? 1e9 : 0);
  const double sphere = X.z() >= -0.2 ? std::abs(X.norm() - kRadius) : 1e9;
  return std::min(ground, sphere);
}

std::vector<Camera> Cameras() {
  std::vector<Camera> cams;
  for (const Vec3d& c : {Vec3d(0, 0, 10), Vec3d(3, 0, 10), Vec3d(-3, 0, 10.5), Vec3d(0, 3, 9.5), Vec3d(0, -3, 10),
                         Vec3d(2, 2, 11)})
    cams.push_back(test::MakeCamera(160, 120, 100, c, true));
  return cams;
}

DepthMap Depth(const FrameGeometry& g) {
  return test::DepthFrom(g.width(), g.height(), [&](int x, int y) { return SceneDepth(g, x, y); });
}

TriangleMesh Fuse(const TsdfOptions& o, const std::function<void(int, DepthMap&)>& edit = {}) {
  const std::vector<Camera> cams = Cameras();
  const FrameGeometry g0(cams[0]);
  TsdfVolume volume(o, AutomaticVoxelSize(g0, Depth(g0), o.voxel_px));
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const FrameGeometry g(cams[i]);
    DepthMap d = Depth(g);
    if (edit) edit(static_cast<int>(i), d);
    volume.Integrate(g, d, cv::Mat(g.height(), g.width(), CV_8UC3, cv::Scalar(10, 20, 30)));
  }
  return volume.ExtractMesh();
}

// Number of mesh faces a vertical line through (x, y) crosses.
int VerticalCrossings(const TriangleMesh& m, double x, double y) {
  int n = 0;
  for (const auto& f : m.faces) {
    const Vec3f& a = m.vertices[f[0]];
    const Vec3f& b = m.vertices[f[1]];
    const Vec3f& c = m.vertices[f[2]];
    auto edge = [&](const Vec3f& p, const Vec3f& q) { return (q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x()); };
    const double e0 = edge(a, b), e1 = edge(b, c), e2 = edge(c, a);
    n += (e0 > 0 && e1 > 0 && e2 > 0) || (e0 < 0 && e1 < 0 && e2 < 0);
  }
  return n;
}

TEST(TsdfVolume, AutomaticVoxelIsPixelsAtTheMedianDepth) {
  const FrameGeometry g(test::MakeCamera(40, 30, 100, Vec3d(0, 0, 10), true));
  const DepthMap d = test::DepthFrom(40, 30, [](int, int) { return 10.0; });
  EXPECT_DOUBLE_EQ(AutomaticVoxelSize(g, d, 2), 0.2);
  EXPECT_THROW(AutomaticVoxelSize(g, DepthMap(40, 30), 2), GeometryError);
}

TEST(TsdfVolume, ManyViewsOfOneSurfaceGiveOneLayerOnTheSurface) {
  const TsdfOptions o;
  const TriangleMesh m = Fuse(o);
  ASSERT_GT(m.faces.size(), 1000u);
  const double voxel = o.voxel_px * 0.1;  // the pixel footprint at the first camera's depth 10 is 0.1
  for (const Vec3f& v : m.vertices) ASSERT_LT(DistanceToScene(v.cast<double>()), 0.6 * voxel) << v.transpose();
  // One layer: a vertical line crosses the surface once, on the sphere's top
  // and on the ground away from its rim (the rim's foot is hidden).
  // (Off the voxel grid's planes: a line through a mesh edge would count 0.)
  for (double x = -4.97; x <= 5; x += 0.73)
    for (double y = -3.97; y <= 4; y += 0.61) {
      const double r = std::hypot(x, y);
      if (r > 1.5 && r < 3.2) continue;
      EXPECT_EQ(VerticalCrossings(m, x, y), 1) << x << " " << y;
    }
  // Oriented towards the cameras: the ground's faces turn up.
  int up = 0, ground = 0;
  for (const auto& f : m.faces) {
    const Vec3f a = m.vertices[f[0]], b = m.vertices[f[1]], c = m.vertices[f[2]];
    if (std::abs(a.z()) > 0.05 || a.head<2>().norm() < 3.2) continue;
    ++ground;
    up += (b - a).cross(c - a).z() > 0;
  }
  EXPECT_GT(ground, 100);
  EXPECT_EQ(up, ground);
  // The frames' colour (BGR 10, 20, 30) as RGB.
  ASSERT_EQ(m.colors.size(), m.vertices.size());
  for (const Rgb8& c : m.colors) ASSERT_EQ(c, Rgb8(30, 20, 10));
}

// One frame sees a false surface 3 units in front of the ground; the others
// look through that place.
void AddFloater(int frame, DepthMap& d) {
  if (frame != 1) return;
  for (int y = 20; y < 50; ++y)
    for (int x = 100; x < 140; ++x)
      if (d.at(x, y) > 0) d.at(x, y) -= 3;
}

double HighestVertexAwayFromTheSphere(const TriangleMesh& m) {
  double top = -1e9;
  for (const Vec3f& v : m.vertices)
    if (v.head<2>().norm() > kRadius + 0.5) top = std::max(top, static_cast<double>(v.z()));
  return top;
}

TEST(TsdfVolume, CarvingErasesASurfaceThatOtherViewsLookThrough) {
  TsdfOptions o;
  o.min_weight = 1;  // a single frame's surface would survive on its weight alone
  o.carve = false;
  EXPECT_GT(HighestVertexAwayFromTheSphere(Fuse(o, AddFloater)), 2.0);  // the floater is there
  o.carve = true;
  EXPECT_LT(HighestVertexAwayFromTheSphere(Fuse(o, AddFloater)), 0.2);
}

TEST(TsdfVolume, MinimumWeightDropsWhatOnlyOneFrameSaw) {
  TsdfOptions o;
  o.carve = false;
  o.min_weight = 2;
  EXPECT_LT(HighestVertexAwayFromTheSphere(Fuse(o, AddFloater)), 0.2);
}

TEST(TsdfVolume, ResultDoesNotDependOnTheThreadCount) {
  const TsdfOptions o;
  SetThreadCount(1);
  const TriangleMesh a = Fuse(o);
  SetThreadCount(2);
  const TriangleMesh b = Fuse(o);
  SetThreadCount(0);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.faces, b.faces);
  for (std::size_t i = 0; i < a.vertices.size(); ++i) ASSERT_EQ(a.vertices[i], b.vertices[i]);
}

TEST(TsdfVolume, RefusesBadOptionsAndMismatchedInput) {
  TsdfOptions o;
  o.truncation_voxels = 0.5;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = TsdfOptions();
  o.max_weight = 1;
  EXPECT_THROW(o.Check(), InvalidArgument);
  EXPECT_THROW(TsdfVolume(TsdfOptions(), 0), InvalidArgument);
  TsdfVolume v(TsdfOptions(), 0.1);
  const FrameGeometry g(test::MakeCamera(40, 30, 100));
  EXPECT_THROW(v.Integrate(g, DepthMap(30, 30), cv::Mat()), InvalidArgument);
  EXPECT_TRUE(v.ExtractMesh().empty());
}

}  // namespace
}  // namespace v2m::tessellate
