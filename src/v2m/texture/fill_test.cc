#include "v2m/texture/fill.h"

#include "v2m/texture/test_scene.h"
#include "v2m/texture/textured_renderer.h"
#include "v2m/texture/texturing.h"

#include <gtest/gtest.h>

namespace v2m::texture {
namespace {

TEST(Fill, PushGivesUncolouredVerticesTheirNeighboursColour) {
  TriangleMesh mesh;
  testing::AddGrid(mesh, 0, 0, 0, 4, 1);  // 5×5 vertices
  const auto V = mesh.vertices.size();
  mesh.vertices.push_back({10, 10, 0});  // an isolated triangle: no colour to push from
  mesh.vertices.push_back({11, 10, 0});
  mesh.vertices.push_back({10, 11, 0});
  mesh.faces.push_back({static_cast<std::uint32_t>(V), static_cast<std::uint32_t>(V + 1), static_cast<std::uint32_t>(V + 2)});
  std::vector<Rgb8> colors(mesh.vertices.size(), Rgb8(128, 128, 128));
  std::vector<std::uint8_t> known(mesh.vertices.size(), 0);
  for (std::size_t v = 0; v < V; ++v)
    if (mesh.vertices[v].x() < 0.5f) colors[v] = Rgb8(200, 10, 40), known[v] = 1;  // the left column
  const int rings = PushVertexColors(mesh, colors, known);
  EXPECT_EQ(rings, 4);  // column by column
  for (std::size_t v = 0; v < V; ++v) {
    EXPECT_TRUE(known[v]);
    EXPECT_EQ(colors[v], Rgb8(200, 10, 40)) << v;
  }
  for (std::size_t v = V; v < V + 3; ++v) {
    EXPECT_FALSE(known[v]);
    EXPECT_EQ(colors[v], Rgb8(128, 128, 128));
  }
}

TEST(Fill, PageBlocksReproduceTheVertexColours) {
  TriangleMesh mesh;
  testing::AddGrid(mesh, 0, 0, 0, 3, 1);
  mesh.colors.assign(mesh.vertices.size(), Rgb8(0, 0, 0));
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    mesh.colors[v] = Rgb8(static_cast<std::uint8_t>(20 * v), 100, static_cast<std::uint8_t>(250 - 10 * v));
  mesh.face_texture.assign(mesh.faces.size(), -1);
  mesh.face_texture[0] = 0;  // already textured: keeps its page
  mesh.wedge_uvs.assign(3 * mesh.faces.size(), Vec2f(0.25f, 0.25f));
  std::vector<cv::Mat> pages{cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3))};
  EXPECT_EQ(AddFillPage(mesh, pages, 8), mesh.faces.size() - 1);
  ASSERT_EQ(pages.size(), 2u);
  EXPECT_EQ(mesh.face_texture[0], 0);
  EXPECT_EQ(mesh.wedge_uvs[0], Vec2f(0.25f, 0.25f));
  for (std::size_t f = 1; f < mesh.faces.size(); ++f) {
    ASSERT_EQ(mesh.face_texture[f], 1);
    const cv::Mat& p = pages[1];
    for (int c = 0; c < 3; ++c) {
      const Vec2f uv = mesh.wedge_uvs[3 * f + c];
      const cv::Vec3b t = p.at<cv::Vec3b>(static_cast<int>((1 - uv.y()) * p.rows), static_cast<int>(uv.x() * p.cols));
      const Rgb8& rgb = mesh.colors[mesh.faces[f][c]];
      EXPECT_EQ(t, cv::Vec3b(rgb[2], rgb[1], rgb[0])) << "face " << f << " corner " << c;
    }
  }
}

// A ground plane much larger than the one camera's footprint: the faces
// outside the image are seen by no view. By default they are textured from
// the fill page with the colour of their seen neighbourhood; with
// UntexturedMode::kGrey they stay untextured.
TEST(Fill, TexelsNoViewSawGetTheirNeighboursColour) {
  TriangleMesh mesh;
  testing::AddGrid(mesh, -20, -20, 0, 20, 2);
  const Camera cam = testing::LookAt({0, 0, 10}, {0, 0, 0});
  const cv::Scalar bgr(200, 60, 30);
  const std::vector<TextureView> views{testing::MakeView("top", cam, bgr)};
  TextureOptions o;
  const TexturedModel model = TextureMesh(mesh, views, o);
  EXPECT_GT(model.stats.textured_faces, 0u);
  EXPECT_GT(model.stats.filled_faces, 0u);
  EXPECT_EQ(model.stats.untextured_faces, 0u);
  for (std::int32_t t : model.mesh.face_texture) EXPECT_GE(t, 0);
  // Seen from high above, the whole plane has the view's colour.
  const RayCaster caster(model.mesh);
  const TexturedRender r = RenderTextured(caster, model.mesh, model.pages, testing::LookAt({0, 0, 60}, {0, 0, 0}));
  std::size_t filled = 0, hit = 0;
  for (int y = 0; y < r.image.rows; ++y)
    for (int x = 0; x < r.image.cols; ++x) {
      const int f = r.face.at<int>(y, x);
      if (f < 0) continue;
      ++hit;
      EXPECT_EQ(r.coverage.at<std::uint8_t>(y, x), 255);
      if (model.face_view[static_cast<std::size_t>(f)] < 0) ++filled;
      const cv::Vec3b c = r.image.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(c[k], bgr[k], 1) << x << "," << y;
    }
  EXPECT_GT(filled, hit / 4);  // the footprint is 16 × 12 m of 40 × 40
  o.untextured = UntexturedMode::kGrey;
  const TexturedModel grey = TextureMesh(mesh, views, o);
  EXPECT_EQ(grey.stats.filled_faces, 0u);
  EXPECT_GT(grey.stats.untextured_faces, 0u);
}

// A face half hidden from the only camera by a plate above it: it is split
// and the half the camera sees is textured from it, the hidden half filled.
TEST(Fill, HalfHiddenFaceIsTexturedWhereTheViewSeesIt) {
  TriangleMesh mesh;
  mesh.vertices = {{-4, -3, 0}, {4, -3, 0}, {0, 3, 0}};
  mesh.faces = {{0, 1, 2}};
  // The plate: 1 m above the left half, facing the camera.
  const auto n = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.push_back({-6, -5, 1});
  mesh.vertices.push_back({0, -5, 1});
  mesh.vertices.push_back({0, 5, 1});
  mesh.vertices.push_back({-6, 5, 1});
  mesh.faces.push_back({n, n + 1, n + 2});
  mesh.faces.push_back({n, n + 2, n + 3});
  const Camera cam = testing::LookAt({0, 0, 10}, {0, 0, 0});
  const std::vector<TextureView> views{testing::MakeView("top", cam, cv::Scalar(90, 90, 90))};
  const TexturedModel model = TextureMesh(mesh, views, TextureOptions{});
  double seen_area = 0, hidden_seen = 0, area = 0;
  for (std::size_t f = 0; f < model.mesh.faces.size(); ++f) {
    if (model.source_face[f] != 0) continue;
    const auto& t = model.mesh.faces[f];
    const Vec3d a = model.mesh.vertices[t[0]].cast<double>(), b = model.mesh.vertices[t[1]].cast<double>(),
                c = model.mesh.vertices[t[2]].cast<double>();
    const double fa = 0.5 * (b - a).cross(c - a).norm();
    area += fa;
    if (model.face_view[f] != 0) continue;
    seen_area += fa;
    if ((a + b + c).x() / 3 < -0.05) hidden_seen += fa;  // the plate's shadow as seen from the camera lies at x < 0
  }
  EXPECT_NEAR(area, 24.0, 1e-3);
  EXPECT_GT(seen_area, 0.4 * area);  // the right half (x > 0), and a sliver the plate's edge leaves
  EXPECT_LT(hidden_seen, 0.05 * area);
  EXPECT_EQ(model.stats.untextured_faces, 0u);
}

}  // namespace
}  // namespace v2m::texture
