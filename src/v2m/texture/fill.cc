#include "v2m/texture/fill.h"

#include "v2m/core/error.h"

#include <algorithm>

namespace v2m::texture {

namespace {

// Vertex neighbours (CSR) from the faces' edges, sorted and unique.
void VertexGraph(const TriangleMesh& mesh, std::vector<std::uint64_t>& offsets, std::vector<std::uint32_t>& adj) {
  const std::size_t V = mesh.vertices.size();
  offsets.assign(V + 1, 0);
  for (const auto& f : mesh.faces)
    for (int c = 0; c < 3; ++c) offsets[f[c] + 1] += 2;
  for (std::size_t v = 0; v < V; ++v) offsets[v + 1] += offsets[v];
  adj.resize(offsets[V]);
  std::vector<std::uint64_t> fill(offsets.begin(), offsets.end() - 1);
  for (const auto& f : mesh.faces)
    for (int c = 0; c < 3; ++c) {
      adj[fill[f[c]]++] = f[(c + 1) % 3];
      adj[fill[f[c]]++] = f[(c + 2) % 3];
    }
}

}  // namespace

int PushVertexColors(const TriangleMesh& mesh, std::vector<Rgb8>& colors, std::vector<std::uint8_t>& known) {
  const std::size_t V = mesh.vertices.size();
  if (colors.size() != V || known.size() != V) throw InvalidArgument("PushVertexColors: one colour per vertex expected");
  std::vector<std::uint64_t> offsets;
  std::vector<std::uint32_t> adj;
  VertexGraph(mesh, offsets, adj);
  std::vector<std::uint32_t> front;
  for (std::size_t v = 0; v < V; ++v)
    if (!known[v]) front.push_back(static_cast<std::uint32_t>(v));
  int rings = 0;
  std::vector<std::pair<std::uint32_t, Rgb8>> reached;
  while (!front.empty()) {
    // One ring: every uncoloured vertex with a coloured neighbour, computed
    // from the colours before the ring (order-independent).
    reached.clear();
    std::vector<std::uint32_t> rest;
    for (std::uint32_t v : front) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (std::uint64_t k = offsets[v]; k < offsets[v + 1]; ++k)
        if (known[adj[k]]) sum += colors[adj[k]].cast<double>(), ++n;
      if (n == 0) {
        rest.push_back(v);
        continue;
      }
      Rgb8 c;
      for (int i = 0; i < 3; ++i) c[i] = static_cast<std::uint8_t>(std::clamp(std::lround(sum[i] / n), 0L, 255L));
      reached.emplace_back(v, c);
    }
    if (reached.empty()) break;  // components without any colour
    for (const auto& [v, c] : reached) {
      colors[v] = c;
      known[v] = 1;
    }
    front.swap(rest);
    ++rings;
  }
  return rings;
}

std::size_t AddFillPage(TriangleMesh& mesh, std::vector<cv::Mat>& pages, int page_width) {
  const std::size_t F = mesh.faces.size();
  if (page_width < kFillBlock || page_width % kFillBlock != 0)
    throw InvalidArgument("AddFillPage: the page width must be a positive multiple of the block size");
  if (!mesh.has_colors()) throw InvalidArgument("AddFillPage: the mesh needs vertex colours");
  if (mesh.face_texture.size() != F) mesh.face_texture.assign(F, -1);
  if (mesh.wedge_uvs.size() != 3 * F) mesh.wedge_uvs.assign(3 * F, Vec2f::Zero());
  std::vector<std::uint32_t> faces;
  for (std::size_t f = 0; f < F; ++f)
    if (mesh.face_texture[f] < 0) faces.push_back(static_cast<std::uint32_t>(f));
  if (faces.empty()) return 0;
  const int k = kFillBlock, per_row = page_width / k;
  const int rows = static_cast<int>((faces.size() + per_row - 1) / per_row);
  cv::Mat page(rows * k, page_width, CV_8UC3, cv::Scalar(128, 128, 128));
  const auto index = static_cast<std::int32_t>(pages.size());
  const double W = page.cols, H = page.rows;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const std::uint32_t f = faces[i];
    const int bx = static_cast<int>(i % per_row) * k, by = static_cast<int>(i / per_row) * k;
    const Eigen::Vector3d c0 = mesh.colors[mesh.faces[f][0]].cast<double>();
    const Eigen::Vector3d c1 = mesh.colors[mesh.faces[f][1]].cast<double>();
    const Eigen::Vector3d c2 = mesh.colors[mesh.faces[f][2]].cast<double>();
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x) {
        // Barycentric in the block, clamped to the face (texels beyond its
        // hypotenuse continue its nearest edge: mip levels stay smooth).
        double l1 = static_cast<double>(x) / (k - 1), l2 = static_cast<double>(y) / (k - 1);
        const double s = l1 + l2;
        if (s > 1) l1 /= s, l2 /= s;
        const Eigen::Vector3d rgb = (1 - l1 - l2) * c0 + l1 * c1 + l2 * c2;
        auto& t = page.at<cv::Vec3b>(by + y, bx + x);
        for (int ch = 0; ch < 3; ++ch) t[ch] = static_cast<std::uint8_t>(std::clamp(std::lround(rgb[2 - ch]), 0L, 255L));
      }
    const Vec2d corner[3] = {{bx, by}, {bx + k - 1, by}, {bx, by + k - 1}};
    for (int c = 0; c < 3; ++c)
      mesh.wedge_uvs[3 * f + c] = Vec2f(static_cast<float>((corner[c].x() + 0.5) / W),
                                        static_cast<float>(1.0 - (corner[c].y() + 0.5) / H));
    mesh.face_texture[f] = index;
  }
  pages.push_back(std::move(page));
  return faces.size();
}

}  // namespace v2m::texture
