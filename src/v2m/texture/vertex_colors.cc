#include "v2m/texture/vertex_colors.h"

#include "v2m/core/parallel.h"
#include "v2m/texture/image_sampling.h"

#include <cmath>

namespace v2m::texture {

namespace {

Rgb8 ToRgb8(const Vec3d& bgr) {
  Rgb8 c;
  for (int k = 0; k < 3; ++k) c[k] = static_cast<std::uint8_t>(std::clamp(std::lround(bgr[2 - k]), 0L, 255L));
  return c;
}

}  // namespace

std::vector<Rgb8> VertexColorsFromAtlas(const TriangleMesh& mesh, const std::vector<cv::Mat>& pages,
                                        const Rgb8& fallback, std::vector<std::uint8_t>* has_color) {
  const std::size_t V = mesh.vertices.size();
  std::vector<Vec3d> sum(V, Vec3d::Zero());
  std::vector<std::uint32_t> count(V, 0);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const std::int32_t page = mesh.face_texture.empty() ? -1 : mesh.face_texture[f];
    if (page < 0 || !mesh.has_uvs()) continue;
    const cv::Mat& img = pages[static_cast<std::size_t>(page)];
    for (int c = 0; c < 3; ++c) {
      const Vec2f& uv = mesh.wedge_uvs[3 * f + c];
      const Vec2d p(uv.x() * img.cols - 0.5, (1 - uv.y()) * img.rows - 0.5);
      sum[mesh.faces[f][c]] += SampleBilinear(img, p).cast<double>();
      ++count[mesh.faces[f][c]];
    }
  }
  std::vector<Rgb8> colors(V, fallback);
  if (has_color) has_color->assign(V, 0);
  for (std::size_t v = 0; v < V; ++v)
    if (count[v] > 0) {
      colors[v] = ToRgb8(sum[v] / count[v]);
      if (has_color) (*has_color)[v] = 1;
    }
  return colors;
}

void VertexColorsFromViews(const TriangleMesh& mesh, const std::vector<TextureView>& views, const RayCaster& caster,
                           const std::vector<std::uint8_t>& wanted, std::vector<Rgb8>& colors,
                           std::vector<std::uint8_t>* found, float margin) {
  ParallelFor(0, static_cast<std::int64_t>(mesh.vertices.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      const auto v = static_cast<std::size_t>(i);
      if (!wanted[v]) continue;
      const Vec3d X = mesh.vertices[v].cast<double>();
      Vec3d sum = Vec3d::Zero();
      int n = 0;
      for (const TextureView& view : views) {
        if (!view.camera.InFront(X)) continue;
        const Vec2d px = view.camera.Project(X);
        if (!view.camera.intrinsics.InImage(px)) continue;
        if (!caster.SegmentFree(view.camera.pose.Center().cast<float>(), mesh.vertices[v], margin)) continue;
        sum += SampleBilinear(view.image, px).cast<double>();
        ++n;
      }
      if (n > 0) {
        colors[v] = ToRgb8(sum / n);
        if (found) (*found)[v] = 1;
      }
    }
  }, 256);
}

}  // namespace v2m::texture
