#include "v2m/tessellate/layer_consolidation.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/tessellate/duplication.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::tessellate {
namespace {

// A horizontal rectangle [x0, x1] × [y0, y1] at height z as a grid of n × n
// squares, two faces each, appended to `m` with layer id `layer`.
void AddGrid(TriangleMesh* m, std::vector<std::int32_t>* layers, std::int32_t layer, double x0, double x1, double y0,
             double y1, double z, int n) {
  const auto base = static_cast<std::uint32_t>(m->vertices.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      m->vertices.push_back(Vec3d(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * j / n, z).cast<float>());
      m->colors.push_back(Rgb8(static_cast<std::uint8_t>(10 * layer), 100, 200));
    }
  auto id = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m->faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m->faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      layers->push_back(layer);
      layers->push_back(layer);
    }
}

double MeanLayers(const TriangleMesh& m, const std::vector<std::int32_t>& layers, double tau) {
  DuplicationOptions d;
  d.tolerance = tau;
  d.samples = 50000;
  return MeasureDuplicatedSurface(m, layers, d).mean_layers;
}

// Share of a regular grid of points of [x0, x1] × [y0, y1] (seen from above)
// that lie on some face of `m`.
double CoveredShare(const TriangleMesh& m, double x0, double x1, double y0, double y1) {
  int covered = 0, total = 0;
  for (int j = 0; j < 60; ++j)
    for (int i = 0; i < 60; ++i) {
      const double x = x0 + (x1 - x0) * (i + 0.5) / 60, y = y0 + (y1 - y0) * (j + 0.5) / 60;
      ++total;
      for (const auto& f : m.faces) {
        const Vec3f a = m.vertices[f[0]], b = m.vertices[f[1]], c = m.vertices[f[2]];
        auto side = [&](const Vec3f& p, const Vec3f& q) { return (q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x()); };
        const double s0 = side(a, b), s1 = side(b, c), s2 = side(c, a);
        if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) {
          ++covered;
          break;
        }
      }
    }
  return static_cast<double>(covered) / total;
}

// Cameras straight above the scene; σ = 1 % of the distance: 0.05–0.1 here.
const std::vector<Vec3d> kCentres = {Vec3d(1, 1, 10), Vec3d(1, 1, 5)};

TEST(LayerConsolidation, TwoCopiesOfAPlaneWithinTheUncertaintyBecomeOneLayerOfTheMoreAccurateFrame) {
  TriangleMesh m;
  std::vector<std::int32_t> layers;
  AddGrid(&m, &layers, 0, 0, 2, 0, 2, 0.0, 8);   // seen from 10 m
  AddGrid(&m, &layers, 1, 0, 2, 0, 2, 0.05, 8);  // from 5 m: the more accurate copy, though it comes second
  EXPECT_NEAR(MeanLayers(m, layers, 0.1), 2, 1e-9);
  std::vector<std::int32_t> out_layers;
  LayerConsolidationStats stats;
  const TriangleMesh out = ConsolidateLayers(m, layers, kCentres, {}, &out_layers, &stats);
  EXPECT_NEAR(out.SurfaceArea(), 4, 1e-5);
  EXPECT_NEAR(MeanLayers(out, out_layers, 0.1), 1, 1e-9);
  for (const Vec3f& v : out.vertices) EXPECT_NEAR(v.z(), 0.05, 1e-6);  // the copy seen from 5 m
  for (std::int32_t l : out_layers) EXPECT_EQ(l, 1);
  EXPECT_EQ(stats.old_dropped, 128);
  EXPECT_EQ(stats.faces_out, 128);
  EXPECT_EQ(out.colors.size(), out.vertices.size());
}

TEST(LayerConsolidation, OnATieTheEarlierLayerStays) {
  TriangleMesh m;
  std::vector<std::int32_t> layers;
  AddGrid(&m, &layers, 0, 0, 2, 0, 2, 0.0, 8);
  AddGrid(&m, &layers, 1, 0, 2, 0, 2, 0.0625, 8);
  const std::vector<Vec3d> same = {Vec3d(1, 1, 8), Vec3d(1, 1, 8.0625)};  // the same view of each copy (exact in float)
  std::vector<std::int32_t> out_layers;
  const TriangleMesh out = ConsolidateLayers(m, layers, same, {}, &out_layers, nullptr);
  EXPECT_NEAR(out.SurfaceArea(), 4, 1e-5);
  for (std::int32_t l : out_layers) EXPECT_EQ(l, 0);
}

TEST(LayerConsolidation, SurfacesFartherApartThanTheUncertaintyAreBothKept) {
  TriangleMesh m;
  std::vector<std::int32_t> layers;
  AddGrid(&m, &layers, 0, 0, 2, 0, 2, 0.0, 8);
  AddGrid(&m, &layers, 1, 0, 2, 0, 2, 0.5, 8);  // σ_f + σ_g ≈ 0.15 < 0.5
  std::vector<std::int32_t> out_layers;
  const TriangleMesh out = ConsolidateLayers(m, layers, kCentres, {}, &out_layers, nullptr);
  EXPECT_EQ(out.faces.size(), m.faces.size());
  EXPECT_NEAR(out.SurfaceArea(), 8, 1e-5);
}

TEST(LayerConsolidation, AWallThroughTheFloorIsKept) {
  TriangleMesh m;
  std::vector<std::int32_t> layers;
  AddGrid(&m, &layers, 0, 0, 2, 0, 2, 0.0, 4);
  const auto base = static_cast<std::uint32_t>(m.vertices.size());  // the plane x = 1, z in [-1, 1]
  for (Vec3d v : {Vec3d(1, 0, -1), Vec3d(1, 2, -1), Vec3d(1, 2, 1), Vec3d(1, 0, 1)}) {
    m.vertices.push_back(v.cast<float>());
    m.colors.push_back(Rgb8(0, 0, 0));
  }
  m.faces.push_back({base, base + 1, base + 2});
  m.faces.push_back({base, base + 2, base + 3});
  layers.push_back(1);
  layers.push_back(1);
  std::vector<std::int32_t> out_layers;
  const TriangleMesh out = ConsolidateLayers(m, layers, {Vec3d(1, 1, 5), Vec3d(5, 1, 0)}, {}, &out_layers, nullptr);
  EXPECT_EQ(out.faces.size(), m.faces.size());
}

// Half-overlapping copies whose border cuts through the other's squares:
// the partly covered faces are split, the union stays covered, one layer.
TEST(LayerConsolidation, PartlyOverlappingCopiesKeepTheUnionInOneLayer) {
  TriangleMesh m;
  std::vector<std::int32_t> layers;
  AddGrid(&m, &layers, 0, 0, 2, 0, 2, 0.0, 8);
  AddGrid(&m, &layers, 1, 1.1, 3.1, 0, 2, 0.02, 8);
  std::vector<std::int32_t> out_layers;
  LayerConsolidationStats stats;
  const TriangleMesh out = ConsolidateLayers(m, layers, kCentres, {}, &out_layers, &stats);
  EXPECT_GT(stats.old_split + stats.new_split, 0);
  // Union 6.2 m²; what is left stacked or open lies in the finest pieces
  // (legs 0.25 / 2² = 0.0625 m) along the 2 m of the border.
  EXPECT_NEAR(out.SurfaceArea(), 6.2, 2 * 0.0625);
  EXPECT_LE(MeanLayers(out, out_layers, 0.1), 1.02);
  EXPECT_GE(CoveredShare(out, 0, 3.1, 0, 2), 0.995);
}

TEST(LayerConsolidation, TheResultDoesNotDependOnTheThreadCount) {
  TriangleMesh m;
  std::vector<std::int32_t> layers;
  AddGrid(&m, &layers, 0, 0, 2, 0, 2, 0.0, 16);
  AddGrid(&m, &layers, 1, 0.73, 2.73, 0.31, 2.31, 0.03, 13);
  const int threads = ThreadCount();
  std::vector<std::int32_t> l1, l4;
  SetThreadCount(1);
  const TriangleMesh one = ConsolidateLayers(m, layers, kCentres, {}, &l1, nullptr);
  SetThreadCount(4);
  const TriangleMesh four = ConsolidateLayers(m, layers, kCentres, {}, &l4, nullptr);
  SetThreadCount(threads);
  ASSERT_EQ(one.faces, four.faces);
  EXPECT_EQ(one.vertices, four.vertices);
  EXPECT_EQ(l1, l4);
}

TEST(LayerConsolidation, BadInputIsAnError) {
  TriangleMesh m;
  std::vector<std::int32_t> layers;
  AddGrid(&m, &layers, 0, 0, 1, 0, 1, 0, 1);
  EXPECT_THROW(ConsolidateLayers(m, {0}, kCentres, {}, nullptr, nullptr), InvalidArgument);     // 1 id, 2 faces
  EXPECT_THROW(ConsolidateLayers(m, {0, 5}, kCentres, {}, nullptr, nullptr), InvalidArgument);  // no centre 5
  LayerConsolidator c({});
  c.AddLayer(m, 3, Vec3d(0, 0, 5));
  EXPECT_THROW(c.AddLayer(m, 3, Vec3d(0, 0, 5)), InvalidArgument);  // ids must increase
  LayerConsolidationOptions o;
  o.keep = 0.95;  // above cover
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = {};
  o.depth_uncertainty = 0;
  EXPECT_THROW(LayerConsolidator{o}, InvalidArgument);
}

}  // namespace
}  // namespace v2m::tessellate
