#include "v2m/tessellate/marching_cubes.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <vector>

namespace v2m::tessellate {
namespace {

// A small marching-cubes mesher over a dense n³ grid of samples f(i, j, k),
// welding vertices on shared grid edges — the same assembly TsdfVolume does.
struct GridMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> faces;
};

GridMesh MeshGrid(int n, const std::function<float(int, int, int)>& f) {
  GridMesh m;
  std::map<std::array<int, 4>, int> vertex_of;  // (lower grid point, axis) → vertex
  for (int z = 0; z + 1 < n; ++z)
    for (int y = 0; y + 1 < n; ++y)
      for (int x = 0; x + 1 < n; ++x) {
        std::array<float, 8> v;
        for (int c = 0; c < 8; ++c) v[c] = f(x + (c & 1), y + ((c >> 1) & 1), z + (c >> 2));
        const CubeSurface surface = CubeTriangles(v);
        auto crossing = [&](int e) {
          const auto [c0, c1] = CubeEdgeCorners(e);
          Eigen::Vector3d p(x + (c0 & 1), y + ((c0 >> 1) & 1), z + (c0 >> 2));
          p[e / 4] += EdgeCrossing(v[c0], v[c1]);
          return p;
        };
        for (const CubeTriangle& t : surface.triangles) {
          std::array<int, 3> face;
          for (int j = 0; j < 3; ++j) {
            std::array<int, 4> key = {x, y, z, 3};  // the cube's centre vertex
            if (t[j] != kCubeCentre) {
              const int c0 = CubeEdgeCorners(t[j])[0];
              key = {x + (c0 & 1), y + ((c0 >> 1) & 1), z + (c0 >> 2), t[j] / 4};
            }
            auto [it, added] = vertex_of.try_emplace(key, static_cast<int>(m.vertices.size()));
            if (added) {
              Eigen::Vector3d p = Eigen::Vector3d::Zero();
              if (t[j] != kCubeCentre) p = crossing(t[j]);
              else {
                for (int e : surface.centre_edges) p += crossing(e);
                p /= static_cast<double>(surface.centre_edges.size());
              }
              m.vertices.push_back(p);
            }
            face[j] = it->second;
          }
          m.faces.push_back(face);
        }
      }
  return m;
}

// Directed edge → count; a closed, consistently oriented surface has every
// directed edge once and its reverse once.
std::map<std::pair<int, int>, int> DirectedEdges(const GridMesh& m) {
  std::map<std::pair<int, int>, int> e;
  for (const auto& f : m.faces)
    for (int j = 0; j < 3; ++j) ++e[{f[j], f[(j + 1) % 3]}];
  return e;
}

TEST(MarchingCubes, EdgeCornersDifferInTheEdgesAxisOnly) {
  for (int e = 0; e < 12; ++e) {
    const auto [a, b] = CubeEdgeCorners(e);
    EXPECT_EQ(a ^ b, 1 << (e / 4)) << e;
    EXPECT_LT(a, b);
  }
  std::set<std::pair<int, int>> all;
  for (int e = 0; e < 12; ++e) all.insert({CubeEdgeCorners(e)[0], CubeEdgeCorners(e)[1]});
  EXPECT_EQ(all.size(), 12u);
}

TEST(MarchingCubes, EveryCaseUsesExactlyTheCrossingEdges) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> mag(0.1f, 1.f);
  for (int c = 0; c < 256; ++c)
    for (int trial = 0; trial < 8; ++trial) {
      std::array<float, 8> v;
      for (int k = 0; k < 8; ++k) v[k] = ((c >> k) & 1 ? -1.f : 1.f) * mag(rng);
      std::set<int> used;
      const CubeSurface surface = CubeTriangles(v);
      for (const CubeTriangle& t : surface.triangles) {
        EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
        for (int e : t)
          if (e != kCubeCentre) used.insert(e);
          else EXPECT_FALSE(surface.centre_edges.empty());
      }
      for (int e = 0; e < 12; ++e) {
        const auto [a, b] = CubeEdgeCorners(e);
        EXPECT_EQ(used.count(e) == 1, (v[a] < 0) != (v[b] < 0)) << "case " << c << " edge " << e;
      }
    }
}

TEST(MarchingCubes, SphereIsClosedOrientedOutwardsWithTheRightAreaAndVolume) {
  const int n = 40;
  const double r = 13.3, c = 19.7;
  const GridMesh m = MeshGrid(n, [&](int x, int y, int z) {
    return static_cast<float>(std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c)) - r);
  });
  const auto edges = DirectedEdges(m);
  for (const auto& [e, count] : edges) {
    EXPECT_EQ(count, 1);
    EXPECT_EQ(edges.count({e.second, e.first}), 1u);
  }
  const long long V = static_cast<long long>(m.vertices.size()), F = static_cast<long long>(m.faces.size());
  EXPECT_EQ(V - static_cast<long long>(edges.size()) / 2 + F, 2);  // a sphere's Euler characteristic
  double area = 0, volume = 0;
  for (const auto& f : m.faces) {
    const Eigen::Vector3d a = m.vertices[f[0]] - Eigen::Vector3d::Constant(c), b = m.vertices[f[1]] - Eigen::Vector3d::Constant(c),
                          d = m.vertices[f[2]] - Eigen::Vector3d::Constant(c);
    area += 0.5 * (b - a).cross(d - a).norm();
    volume += a.dot(b.cross(d)) / 6;  // positive for outward triangles
  }
  EXPECT_NEAR(area, 4 * std::numbers::pi * r * r, 0.02 * 4 * std::numbers::pi * r * r);
  EXPECT_NEAR(volume, 4.0 / 3 * std::numbers::pi * r * r * r, 0.02 * 4.0 / 3 * std::numbers::pi * r * r * r);
  for (const auto& v : m.vertices) EXPECT_NEAR((v - Eigen::Vector3d::Constant(c)).norm(), r, 0.1);
}

// Noise makes every ambiguous face configuration appear; the surface must
// stay crack-free and consistently oriented inside the grid: a directed edge
// is used at most once, and an edge used once in one direction is used in
// the other unless it lies on the grid's boundary.
TEST(MarchingCubes, RandomFieldsGiveCrackFreeConsistentlyOrientedSurfaces) {
  const int n = 16;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> field(n * n * n);
  for (float& f : field) f = u(rng);
  const GridMesh m = MeshGrid(n, [&](int x, int y, int z) { return field[(z * n + y) * n + x]; });
  ASSERT_GT(m.faces.size(), 1000u);
  const auto edges = DirectedEdges(m);
  auto on_boundary = [&](int v) {
    const Eigen::Vector3d& p = m.vertices[v];
    for (int a = 0; a < 3; ++a)
      if (p[a] < 1e-9 || p[a] > n - 1 - 1e-9) return true;
    return false;
  };
  for (const auto& [e, count] : edges) {
    EXPECT_EQ(count, 1);
    if (!(on_boundary(e.first) && on_boundary(e.second))) {
      EXPECT_EQ(edges.count({e.second, e.first}), 1u);
    }
  }
}

// Some choices on the ambiguous faces leave a loop running around a tunnel
// through the cube, with every triangulation drawing inside an ambiguous
// face; those loops get a centre vertex. Random corner values reach them.
TEST(MarchingCubes, ATunnelThroughTheCubeGetsACentreVertex) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  int centres = 0, surfaces = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    std::array<float, 8> v;
    for (float& x : v) x = u(rng);
    const CubeSurface s = CubeTriangles(v);
    surfaces += !s.triangles.empty();
    if (s.centre_edges.empty()) continue;
    ++centres;
    int uses = 0;
    for (const CubeTriangle& t : s.triangles) uses += t[0] == kCubeCentre;
    EXPECT_EQ(uses, static_cast<int>(s.centre_edges.size()));  // a fan all around the loop
  }
  EXPECT_GT(centres, 0);
  EXPECT_LT(centres, surfaces / 10);  // the exception, even in white noise (3 %)
}

TEST(MarchingCubes, CrossingIsLinearAndClampedAwayFromTheCorners) {
  EXPECT_FLOAT_EQ(EdgeCrossing(-1.f, 1.f), 0.5f);
  EXPECT_FLOAT_EQ(EdgeCrossing(-1.f, 3.f), 0.25f);
  EXPECT_FLOAT_EQ(EdgeCrossing(0.f, 1.f), 0.001f);
  EXPECT_FLOAT_EQ(EdgeCrossing(-1.f, 0.f), 0.999f);
}

}  // namespace
}  // namespace v2m::tessellate
