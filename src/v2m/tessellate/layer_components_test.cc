#include "v2m/tessellate/layer_components.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

namespace v2m::tessellate {
namespace {

// The square [x0, x0 + side] × [0, side] at z = 0 as two faces of `layer`.
void AddSquare(TriangleMesh* m, std::vector<std::int32_t>* layers, std::int32_t layer, double x0, double side) {
  const auto b = static_cast<std::uint32_t>(m->vertices.size());
  for (Vec3d v : {Vec3d(x0, 0, 0), Vec3d(x0 + side, 0, 0), Vec3d(x0 + side, side, 0), Vec3d(x0, side, 0)})
    m->vertices.push_back(v.cast<float>());
  m->faces.push_back({b, b + 1, b + 2});
  m->faces.push_back({b, b + 2, b + 3});
  layers->insert(layers->end(), {layer, layer});
}

TEST(LayerComponents, PiecesOfLayersThatMeetWithinTheirReachAreOneComponent) {
  TriangleMesh m;
  std::vector<std::int32_t> layers;
  AddSquare(&m, &layers, 0, 0, 1);
  AddSquare(&m, &layers, 1, 1.01, 1);  // a 0.01 crack to layer 0
  AddSquare(&m, &layers, 0, 2.5, 1);   // 0.49 beyond layer 1
  const std::vector<double> reach(m.faces.size(), 0.05);
  const std::vector<std::int64_t> c = LayeredComponents(m, layers, reach);
  EXPECT_EQ(c[0], 0);
  EXPECT_EQ(c[1], 0);
  EXPECT_EQ(c[2], 0);  // across the crack
  EXPECT_EQ(c[3], 0);
  EXPECT_EQ(c[4], 4);  // too far
  EXPECT_EQ(c[5], 4);
  // Within one layer only shared vertices join: the same crack splits.
  const std::vector<std::int32_t> one(m.faces.size(), 0);
  EXPECT_EQ(LayeredComponents(m, one, reach)[2], 2);
}

TEST(LayerComponents, SmallFragmentsGoPiecesThatMeetStay) {
  TriangleMesh m;
  std::vector<std::int32_t> layers;
  for (int i = 0; i < 10; ++i) AddSquare(&m, &layers, i, 1.001 * i, 1);  // a strip of ten layers' pieces
  AddSquare(&m, &layers, 10, 20, 0.2);                                    // a lone fragment of 0.04 m²
  std::vector<double> reach(m.faces.size(), 0.01);
  LayerComponentStats stats;
  RemoveSmallLayeredComponents(&m, &layers, &reach, 0.01, &stats);  // below 0.1 m² goes
  EXPECT_EQ(stats.components_in, 2);
  EXPECT_EQ(stats.components_removed, 1);
  EXPECT_EQ(m.faces.size(), 20u);
  EXPECT_EQ(layers.size(), 20u);
  EXPECT_EQ(m.vertices.size(), 40u);
  EXPECT_NEAR(stats.area_removed, 0.04, 1e-6);
  EXPECT_THROW(LayeredComponents(m, {0}, reach), InvalidArgument);
}

}  // namespace
}  // namespace v2m::tessellate
