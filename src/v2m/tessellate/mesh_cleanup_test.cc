#include "v2m/tessellate/mesh_cleanup.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

namespace v2m::tessellate {
namespace {

// A UV sphere (closed, outward), `rings` × `segments`, with a colour per vertex.
TriangleMesh Sphere(const Vec3f& centre, float r, int rings, int segments, Rgb8 color = Rgb8(200, 100, 50)) {
  TriangleMesh m;
  m.vertices.push_back(centre + Vec3f(0, 0, r));
  for (int i = 1; i < rings; ++i) {
    const double th = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * std::numbers::pi * j / segments;
      m.vertices.push_back(centre + r * Vec3f(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  }
  m.vertices.push_back(centre + Vec3f(0, 0, -r));
  const std::uint32_t south = static_cast<std::uint32_t>(m.vertices.size() - 1);
  auto at = [&](int ring, int seg) { return static_cast<std::uint32_t>(1 + (ring - 1) * segments + (seg % segments)); };
  for (int j = 0; j < segments; ++j) m.faces.push_back({0, at(1, j), at(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      m.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  for (int j = 0; j < segments; ++j) m.faces.push_back({at(rings - 1, j), south, at(rings - 1, j + 1)});
  m.colors.assign(m.vertices.size(), color);
  return m;
}

TriangleMesh Join(TriangleMesh a, const TriangleMesh& b) {
  const std::uint32_t off = static_cast<std::uint32_t>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  a.colors.insert(a.colors.end(), b.colors.begin(), b.colors.end());
  for (auto f : b.faces) a.faces.push_back({f[0] + off, f[1] + off, f[2] + off});
  return a;
}

// Edges used by exactly one face (boundary) — zero for a closed surface.
int BoundaryEdges(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> count;
  for (const auto& f : m.faces)
    for (int j = 0; j < 3; ++j) ++count[std::minmax(f[j], f[(j + 1) % 3])];
  int n = 0;
  for (const auto& [e, c] : count) n += c == 1;
  return n;
}

double SignedVolume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& f : m.faces)
    v += m.vertices[f[0]].cast<double>().dot(m.vertices[f[1]].cast<double>().cross(m.vertices[f[2]].cast<double>())) / 6;
  return v;
}

TEST(MeshCleanup, SmallComponentsGoLargeOnesStay) {
  TriangleMesh m = Join(Sphere(Vec3f(0, 0, 0), 10, 20, 40), Sphere(Vec3f(30, 0, 0), 0.2f, 6, 8));
  m = Join(m, Sphere(Vec3f(-30, 0, 0), 3, 10, 20));  // 9 % of the big one's area
  EXPECT_EQ(MeasureComponents(m).count, 3);
  TriangleMesh cleaned = m;
  CleanupStats s;
  EXPECT_EQ(RemoveSmallComponents(cleaned, 0.001, &s), 1);  // the tiny one (0.03 %)
  EXPECT_EQ(MeasureComponents(cleaned).count, 2);
  EXPECT_NEAR(cleaned.SurfaceArea(), m.SurfaceArea() - s.area_removed, 1e-6 * m.SurfaceArea());
  EXPECT_EQ(RemoveSmallComponents(cleaned, 0.1), 1);  // now the middle one too
  const ComponentStats c = MeasureComponents(cleaned);
  EXPECT_EQ(c.count, 1);
  EXPECT_NEAR(c.largest_area, 4 * std::numbers::pi * 100, 0.02 * 4 * std::numbers::pi * 100);
  for (const Vec3f& v : cleaned.vertices) EXPECT_NEAR(v.norm(), 10, 1e-4);  // the big sphere's vertices only
  EXPECT_EQ(cleaned.colors.size(), cleaned.vertices.size());
}

// A large triangle pair far from the surface: 4 % of the area, so the area
// test keeps it, but two faces rest on four points — a fragment.
TEST(MeshCleanup, ComponentsOfAFewFacesGoWhateverTheirArea) {
  TriangleMesh m = Sphere(Vec3f(0, 0, 0), 10, 20, 40);  // 760 faces
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (const Vec3f& v : {Vec3f(30, 0, 0), Vec3f(40, 0, 0), Vec3f(40, 10, 0), Vec3f(30, 10, 0)}) {
    m.vertices.push_back(v);
    m.colors.push_back(Rgb8(1, 2, 3));
  }
  m.faces.push_back({base, base + 1, base + 2});
  m.faces.push_back({base, base + 2, base + 3});
  const double sphere_faces = static_cast<double>(m.faces.size() - 2);
  TriangleMesh by_area = m;
  EXPECT_EQ(RemoveSmallComponents(by_area, 0.001), 0);
  CleanupStats s;
  EXPECT_EQ(RemoveSmallComponents(m, 0.001, &s, 3), 1);
  EXPECT_NEAR(s.area_removed, 100, 1e-3);
  EXPECT_EQ(static_cast<double>(m.faces.size()), sphere_faces);
  for (const Vec3f& v : m.vertices) EXPECT_NEAR(v.norm(), 10, 1e-4);
  // The sphere itself has more faces than any sensible limit: it stays.
  EXPECT_EQ(RemoveSmallComponents(m, 0.001, nullptr, 50), 0);
}

TEST(MeshCleanup, SmallHolesAreFilledLargeBoundariesAreNot) {
  TriangleMesh m = Sphere(Vec3f(0, 0, 0), 5, 16, 32);
  const double volume = SignedVolume(m);
  // Punch a small hole (two adjacent faces of the middle band) ...
  m.faces.erase(m.faces.begin() + 32 + 2 * 32 * 7, m.faces.begin() + 32 + 2 * 32 * 7 + 2);
  EXPECT_EQ(BoundaryEdges(m), 4);
  // ... and cut off the northern cap, whose rim is a loop of 32 edges.
  m.faces.erase(m.faces.begin(), m.faces.begin() + 32);
  CleanupStats s;
  FillSmallHoles(m, 8, &s);
  EXPECT_EQ(s.holes, 2);
  EXPECT_EQ(s.holes_filled, 1);
  EXPECT_EQ(BoundaryEdges(m), 32);  // the cap's rim stays open
  FillSmallHoles(m, 64, &s);
  EXPECT_EQ(BoundaryEdges(m), 0);
  EXPECT_NEAR(SignedVolume(m), volume, 0.05 * volume);  // filled, and oriented as the rest
  EXPECT_EQ(m.colors.size(), m.vertices.size());
}

// A flat square's rim is short but it is no hole: filling it would lay a
// second layer over the whole square.
TEST(MeshCleanup, TheRimOfASmallPatchIsNotAHole) {
  TriangleMesh m;
  const int n = 4;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) m.vertices.emplace_back(x, y, 0);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const std::uint32_t a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
      m.faces.push_back({a, b, d});
      m.faces.push_back({a, d, c});
    }
  m.colors.assign(m.vertices.size(), Rgb8(1, 2, 3));
  CleanupStats s;
  FillSmallHoles(m, 64, &s);
  EXPECT_EQ(s.holes, 1);
  EXPECT_EQ(s.holes_filled, 0);
  EXPECT_EQ(m.faces.size(), 32u);
}

TEST(MeshCleanup, DecimationMeetsTheBudgetAndStaysOnTheSurface) {
  const TriangleMesh m = Sphere(Vec3f(0, 0, 0), 10, 60, 120);
  ASSERT_GT(m.faces.size(), 14000u);
  TriangleMesh d = m;
  Decimate(d, 2000, 0);
  EXPECT_LE(d.faces.size(), 2000u);
  EXPECT_GT(d.faces.size(), 1900u);
  EXPECT_EQ(BoundaryEdges(d), 0);
  EXPECT_GT(SignedVolume(d), 0.97 * SignedVolume(m));  // not turned over, not shrunk
  for (const Vec3f& v : d.vertices) EXPECT_NEAR(v.norm(), 10, 0.1);
  ASSERT_EQ(d.colors.size(), d.vertices.size());
  for (const Rgb8& c : d.colors) EXPECT_EQ(c, Rgb8(200, 100, 50));
}

TEST(MeshCleanup, AnErrorBoundStopsDecimationEarly) {
  const TriangleMesh m = Sphere(Vec3f(0, 0, 0), 10, 60, 120);
  TriangleMesh loose = m, tight = m;
  Decimate(loose, 0, 0.05);
  Decimate(tight, 0, 0.001);
  EXPECT_LT(loose.faces.size(), m.faces.size() / 2);
  EXPECT_GT(tight.faces.size(), loose.faces.size());
  for (const Vec3f& v : loose.vertices) EXPECT_NEAR(v.norm(), 10, 0.1);
}

TEST(MeshCleanup, CleanMeshReportsWhatItDid) {
  TriangleMesh m = Join(Sphere(Vec3f(0, 0, 0), 10, 40, 80), Sphere(Vec3f(30, 0, 0), 0.2f, 6, 8));
  m.faces.push_back({0, 0, 1});  // degenerate
  CleanupOptions o;
  o.max_faces = 1000;
  CleanupStats s;
  const TriangleMesh out = CleanMesh(m, o, &s);
  EXPECT_EQ(s.faces_in, static_cast<std::int64_t>(m.faces.size()));
  EXPECT_EQ(s.faces_out, static_cast<std::int64_t>(out.faces.size()));
  EXPECT_LE(out.faces.size(), 1000u);
  EXPECT_EQ(s.components_in, 2);
  EXPECT_EQ(s.components_out, 1);
  EXPECT_GE(s.degenerate_removed, 1);
  o.max_faces = 2;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o.max_faces = 1000;
  o.min_component_faces = -1;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace v2m::tessellate
