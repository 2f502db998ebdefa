#include "v2m/texture/atlas.h"

#include "v2m/texture/test_scene.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::texture {
namespace {

struct Scene {
  TriangleMesh mesh;
  std::vector<TextureView> views;
  std::vector<std::int32_t> label;
};

// A plane seen from above by three cameras with noise images; the faces
// are labelled in stripes so that there are many patches.
Scene MakeScene() {
  Scene s;
  testing::AddGrid(s.mesh, -4, -3, 0, 24, 0.25);
  for (int i = 0; i < 3; ++i) {
    const Camera cam = testing::LookAt({-1.0 + i, 0.5 * i, 9.0 + i}, {0, 0, 0});
    TextureView v = testing::MakeView(v2m::testing::Numbered("v", i), cam, cv::Scalar());
    cv::randu(v.image, 0, 256);
    s.views.push_back(v);
  }
  for (std::size_t f = 0; f < s.mesh.faces.size(); ++f) {
    double x = 0, y = 0;
    for (std::uint32_t v : s.mesh.faces[f]) x += s.mesh.vertices[v].x() / 3.0, y += s.mesh.vertices[v].y() / 3.0;
    s.label.push_back(static_cast<std::int32_t>(std::floor(x + 4) + std::floor(y + 3)) % 3);
  }
  return s;
}

Vec2d Texel(const cv::Mat& page, const Vec2f& uv) { return {uv.x() * page.cols - 0.5, (1 - uv.y()) * page.rows - 0.5}; }

TEST(Atlas, PatchesDoNotOverlapAndKeepTheirPadding) {
  Scene s = MakeScene();
  AtlasOptions o;
  o.max_page_size = 128;  // forces several pages
  o.padding = 3;
  o.align = 4;
  const Atlas atlas = BuildAtlas(s.mesh, s.label, BuildFaceAdjacency(s.mesh), s.views, nullptr, o);
  ASSERT_GT(atlas.pages.size(), 1u);
  for (const cv::Mat& p : atlas.pages) {
    EXPECT_LE(p.cols, 128);
    EXPECT_LE(p.rows, 128);
    EXPECT_EQ(p.rows % 4, 0);
  }
  const auto& P = atlas.patches;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const cv::Mat& page = atlas.pages[static_cast<std::size_t>(P[i].page)];
    EXPECT_TRUE(P[i].x >= 0 && P[i].y >= 0 && P[i].x + P[i].w <= page.cols && P[i].y + P[i].h <= page.rows);
    EXPECT_EQ(P[i].x % 4, 0);
    EXPECT_EQ(P[i].w % 4, 0);
    for (std::size_t j = i + 1; j < P.size(); ++j) {
      if (P[i].page != P[j].page) continue;
      const bool apart = P[i].x + P[i].w <= P[j].x || P[j].x + P[j].w <= P[i].x || P[i].y + P[i].h <= P[j].y ||
                         P[j].y + P[j].h <= P[i].y;
      EXPECT_TRUE(apart) << i << " overlaps " << j;
    }
  }
  // Every textured face lies inside exactly one patch of its page, at least
  // `padding` texels from its border; its texels are the view's pixels, and
  // the padding holds the view's pixels around it too (no bleeding of other
  // patches into bilinear or first-mip look-ups).
  std::size_t textured = 0;
  for (std::size_t f = 0; f < s.mesh.faces.size(); ++f) {
    if (s.label[f] < 0) continue;
    ++textured;
    const cv::Mat& page = atlas.pages[static_cast<std::size_t>(atlas.face_page[f])];
    int inside = 0;
    for (const AtlasPatch& p : P) {
      if (p.page != atlas.face_page[f]) continue;
      bool all = true;
      for (int c = 0; c < 3; ++c) {
        const Vec2d t = Texel(page, atlas.wedge_uvs[3 * f + c]);
        all = all && t.x() >= p.x + o.padding - 1e-3 && t.y() >= p.y + o.padding - 1e-3 &&
              t.x() <= p.x + p.w - 1 - o.padding + 1e-3 && t.y() <= p.y + p.h - 1 - o.padding + 1e-3;
      }
      inside += all;
      if (all) {
        EXPECT_EQ(p.view, s.label[f]);
      }
    }
    EXPECT_EQ(inside, 1) << "face " << f;
    const TextureView& view = s.views[static_cast<std::size_t>(s.label[f])];
    for (int c = 0; c < 3; ++c) {
      const Vec2d t = Texel(page, atlas.wedge_uvs[3 * f + c]);
      const Vec2d q = view.camera.Project(s.mesh.vertices[s.mesh.faces[f][c]].cast<double>());
      // Float UVs: skip corners too close to a rounding boundary.
      auto near_half = [](double x) { return std::abs(x - std::floor(x) - 0.5) < 0.01; };
      if (near_half(t.x()) || near_half(t.y()) || near_half(q.x()) || near_half(q.y())) continue;
      for (int dy : {-o.padding, 0, o.padding})
        for (int dx : {-o.padding, 0, o.padding}) {
          const cv::Vec3b a = page.at<cv::Vec3b>(static_cast<int>(std::lround(t.y())) + dy,
                                                 static_cast<int>(std::lround(t.x())) + dx);
          const cv::Vec3b b = view.image.at<cv::Vec3b>(static_cast<int>(std::lround(q.y())) + dy,
                                                       static_cast<int>(std::lround(q.x())) + dx);
          EXPECT_EQ(a, b) << "face " << f << " corner " << c;
        }
    }
  }
  EXPECT_EQ(textured, s.mesh.faces.size());
}

TEST(Atlas, FaceLargerThanAPageIsLeftUntextured) {
  Scene s = MakeScene();
  AtlasOptions o;
  o.max_page_size = 64;
  o.padding = 2;
  // One big face: the whole grid's corners, seen by view 0.
  TriangleMesh big;
  big.vertices = {{-4, -3, 0}, {2, -3, 0}, {-4, 3, 0}, {-4.1f, -3.1f, 0}, {-4.0f, -3.1f, 0}, {-4.1f, -3.0f, 0}};
  big.faces = {{0, 1, 2}, {3, 4, 5}};
  std::vector<std::int32_t> label = {0, 0};
  const Atlas atlas = BuildAtlas(big, label, BuildFaceAdjacency(big), s.views, nullptr, o);
  EXPECT_EQ(label[0], -1);
  EXPECT_EQ(label[1], 0);
  EXPECT_EQ(atlas.stats.faces_too_large, 1u);
  EXPECT_EQ(atlas.face_page[0], -1);
  EXPECT_EQ(atlas.face_page[1], 0);
}

TEST(Atlas, TexelScaleShrinksThePages) {
  Scene s = MakeScene();
  AtlasOptions o;
  const auto full = BuildAtlas(s.mesh, s.label, BuildFaceAdjacency(s.mesh), s.views, nullptr, o).stats.patch_texels;
  o.texel_scale = 0.5;
  std::vector<std::int32_t> label = s.label;
  const auto half = BuildAtlas(s.mesh, label, BuildFaceAdjacency(s.mesh), s.views, nullptr, o).stats.patch_texels;
  EXPECT_LT(half, 0.5 * full);
}

}  // namespace
}  // namespace v2m::texture
