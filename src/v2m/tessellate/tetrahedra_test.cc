#include "v2m/tessellate/tetrahedra.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

namespace v2m::tessellate {
namespace {

std::vector<Vec3d> RandomPoints(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3d> p(n);
  for (Vec3d& x : p) x = Vec3d(u(rng), u(rng), u(rng));
  return p;
}

// The parameter interval [t0, t1] of the half-line o + t d (t > 0) inside
// tetrahedron c, by clipping with its four facet planes; empty when t1 <= t0.
std::pair<double, double> Clip(const Tetrahedra& m, std::int32_t c, const Vec3d& o, const Vec3d& d) {
  double t0 = 0, t1 = 1e30;
  const auto& v = m.cells[c].vertex;
  for (int k = 0; k < 4; ++k) {
    std::array<Vec3d, 3> f;
    for (int j = 0, n = 0; j < 4; ++j)
      if (j != k) f[n++] = m.points[v[j]];
    Vec3d normal = (f[1] - f[0]).cross(f[2] - f[0]);
    if (normal.dot(m.points[v[k]] - f[0]) < 0) normal = -normal;  // towards the inside
    const double a = normal.dot(o - f[0]), b = normal.dot(d);     // inside: a + t b >= 0
    if (b > 0) t0 = std::max(t0, -a / b);
    else if (b < 0) t1 = std::min(t1, -a / b);
    else if (a < 0) return {1, 0};
  }
  return {t0, t1};
}

TEST(Tetrahedralise, EveryCellIsPositiveAndNeighboursShareTheirFacet) {
  const Tetrahedra m = Tetrahedralise(RandomPoints(300, 1));
  ASSERT_GT(m.size(), 300);
  int hull = 0;
  for (std::int32_t c = 0; c < m.size(); ++c)
    for (int k = 0; k < 4; ++k) {
      const std::int32_t n = m.neighbor(c, k);
      if (n < 0) {
        ++hull;
        continue;
      }
      ASSERT_EQ(m.neighbor(n, m.mirror(c, k)), c);
      // The two cells share the three vertices other than c's vertex k.
      for (int j = 0; j < 4; ++j) {
        if (j == k) continue;
        const auto& nv = m.cells[n].vertex;
        EXPECT_NE(std::find(nv.begin(), nv.end(), m.cells[c].vertex[j]), nv.end());
      }
    }
  EXPECT_GT(hull, 0);
  for (std::size_t v = 0; v < m.points.size(); ++v)
    for (std::int32_t i = m.star_begin[v]; i < m.star_begin[v + 1]; ++i) {
      const auto& cv = m.cells[m.star[i]].vertex;
      EXPECT_NE(std::find(cv.begin(), cv.end(), static_cast<std::int32_t>(v)), cv.end());
    }
}

TEST(Tetrahedralise, CoplanarPointsAreAClearError) {
  std::vector<Vec3d> p;
  for (int i = 0; i < 20; ++i) p.emplace_back(i % 5, i / 5, 2.0);
  EXPECT_THROW(Tetrahedralise(p), GeometryError);
}

// The walk meets exactly the cells that the half-line passes through, in
// order, and leaves each where the clipping says.
TEST(RayWalk, CrossesTheCellsTheHalfLineMeetsInOrder) {
  const Tetrahedra m = Tetrahedralise(RandomPoints(400, 2));
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  int walks = 0, steps = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const auto p = static_cast<std::int32_t>(rng() % m.points.size());
    const Vec3d d = Vec3d(g(rng), g(rng), g(rng)).normalized();
    RayWalk forward, backward;
    RayWalk::Start(m, p, d, &forward, &backward);
    for (const auto& [walk, dir] : {std::pair{&forward, d}, std::pair{&backward, Vec3d(-d)}}) {
      std::vector<std::pair<double, std::int32_t>> expected;  // (exit t, cell)
      for (std::int32_t c = 0; c < m.size(); ++c) {
        const auto [t0, t1] = Clip(m, c, m.points[p], dir);
        if (t1 > t0 + 1e-9) expected.emplace_back(t1, c);
      }
      std::sort(expected.begin(), expected.end());
      std::size_t i = 0;
      for (; !walk->outside(); ++i) {
        ASSERT_LT(i, expected.size()) << "trial " << trial;
        EXPECT_EQ(walk->cell(), expected[i].second) << "trial " << trial << " step " << i;
        EXPECT_NEAR(walk->exit_t(), expected[i].first, 1e-9) << "trial " << trial << " step " << i;
        // The exit facet is the one whose plane the line leaves by.
        const auto& v = m.cells[walk->cell()].vertex;
        std::array<Vec3d, 3> f;
        for (int j = 0, n = 0; j < 4; ++j)
          if (j != walk->exit_facet()) f[n++] = m.points[v[j]];
        const Vec3d x = m.points[p] + walk->exit_t() * dir, normal = (f[1] - f[0]).cross(f[2] - f[0]).normalized();
        EXPECT_NEAR(normal.dot(x - f[0]), 0, 1e-9);
        walk->Advance();
        ++steps;
      }
      EXPECT_FALSE(walk->lost());
      EXPECT_EQ(i, expected.size()) << "trial " << trial;
      ++walks;
    }
  }
  EXPECT_EQ(walks, 120);
  EXPECT_GT(steps, 120 * 3);
}

}  // namespace
}  // namespace v2m::tessellate
