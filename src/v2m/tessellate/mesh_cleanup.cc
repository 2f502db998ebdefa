#include "v2m/tessellate/mesh_cleanup.h"

#include "v2m/core/error.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>

namespace v2m::tessellate {

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

double FaceArea(const TriangleMesh& m, const TriangleMesh::Face& f) {
  const Vec3f a = m.vertices[f[0]], b = m.vertices[f[1]], c = m.vertices[f[2]];
  return 0.5 * static_cast<double>((b - a).cross(c - a).norm());
}

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t Find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Join(std::uint32_t a, std::uint32_t b) {
    a = Find(a), b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the smaller id is the root: order-independent labels
  }
};

// Per face: its component label (the smallest vertex id of the component).
std::vector<std::uint32_t> FaceComponents(const TriangleMesh& mesh) {
  UnionFind uf(mesh.vertices.size());
  for (const auto& f : mesh.faces) {
    uf.Join(f[0], f[1]);
    uf.Join(f[1], f[2]);
  }
  std::vector<std::uint32_t> label(mesh.faces.size());
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) label[i] = uf.Find(mesh.faces[i][0]);
  return label;
}

// Keeps the faces with keep[i], then the vertices some face uses (in order).
void KeepFaces(TriangleMesh& mesh, const std::vector<char>& keep) {
  std::vector<std::uint32_t> remap(mesh.vertices.size(), UINT32_MAX);
  std::vector<TriangleMesh::Face> faces;
  for (std::size_t i = 0; i < mesh.faces.size(); ++i)
    if (keep[i]) faces.push_back(mesh.faces[i]);
  std::uint32_t next = 0;
  for (const auto& f : faces)
    for (std::uint32_t v : f)
      if (remap[v] == UINT32_MAX) remap[v] = 0;  // used
  for (std::size_t v = 0; v < remap.size(); ++v)
    if (remap[v] != UINT32_MAX) remap[v] = next++;
  TriangleMesh out;
  out.vertices.resize(next);
  if (mesh.has_colors()) out.colors.resize(next);
  if (mesh.has_normals()) out.normals.resize(next);
  for (std::size_t v = 0; v < remap.size(); ++v) {
    if (remap[v] == UINT32_MAX) continue;
    out.vertices[remap[v]] = mesh.vertices[v];
    if (mesh.has_colors()) out.colors[remap[v]] = mesh.colors[v];
    if (mesh.has_normals()) out.normals[remap[v]] = mesh.normals[v];
  }
  for (auto& f : faces) out.faces.push_back({remap[f[0]], remap[f[1]], remap[f[2]]});
  mesh = std::move(out);  // untextured input: UVs are not carried
}

}  // namespace

void CleanupOptions::Check() const {
  if (!(min_component_fraction >= 0 && min_component_fraction < 1))
    throw InvalidArgument("mesh clean-up: min_component_fraction must be in [0, 1)");
  if (min_component_faces < 0) throw InvalidArgument("mesh clean-up: min_component_faces must be >= 0");
  if (max_hole_edges < 0) throw InvalidArgument("mesh clean-up: max_hole_edges must be >= 0");
  if (max_faces < 0 || (max_faces > 0 && max_faces < 4)) throw InvalidArgument("mesh clean-up: max_faces must be 0 or >= 4");
  if (!(max_error >= 0) || !std::isfinite(max_error)) throw InvalidArgument("mesh clean-up: max_error must be >= 0");
}

ComponentStats MeasureComponents(const TriangleMesh& mesh) {
  const std::vector<std::uint32_t> label = FaceComponents(mesh);
  std::vector<double> area(mesh.vertices.size(), 0);
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) area[label[i]] += FaceArea(mesh, mesh.faces[i]);
  std::vector<char> seen(mesh.vertices.size(), 0);
  ComponentStats s;
  s.smallest_area = mesh.faces.empty() ? 0 : INFINITY;
  for (std::uint32_t l : label) {
    if (seen[l]) continue;
    seen[l] = 1;
    ++s.count;
    s.smallest_area = std::min(s.smallest_area, area[l]);
    s.largest_area = std::max(s.largest_area, area[l]);
  }
  return s;
}

std::int64_t RemoveSmallComponents(TriangleMesh& mesh, double min_fraction, CleanupStats* stats, int min_faces) {
  const std::vector<std::uint32_t> label = FaceComponents(mesh);
  std::vector<double> area(mesh.vertices.size(), 0);
  std::vector<std::int64_t> faces(mesh.vertices.size(), 0);
  double total = 0;
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    const double a = FaceArea(mesh, mesh.faces[i]);
    area[label[i]] += a;
    ++faces[label[i]];
    total += a;
  }
  const double threshold = min_fraction * total;
  std::vector<char> keep(mesh.faces.size()), counted(mesh.vertices.size(), 0);
  std::int64_t removed = 0;
  double removed_area = 0;
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    keep[i] = area[label[i]] >= threshold && faces[label[i]] >= min_faces;
    if (!keep[i] && !counted[label[i]]) {
      counted[label[i]] = 1;
      ++removed;
      removed_area += area[label[i]];
    }
  }
  if (stats) {
    stats->components_removed += removed;
    stats->area_removed += removed_area;
  }
  if (removed) KeepFaces(mesh, keep);
  return removed;
}

std::int64_t RemoveDegenerateFaces(TriangleMesh& mesh) {
  std::vector<char> keep(mesh.faces.size());
  std::int64_t removed = 0;
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    const auto& f = mesh.faces[i];
    keep[i] = f[0] != f[1] && f[1] != f[2] && f[0] != f[2] && FaceArea(mesh, f) > 0;
    removed += !keep[i];
  }
  if (removed) KeepFaces(mesh, keep);
  return removed;
}

TriangleMesh CleanMesh(TriangleMesh mesh, const CleanupOptions& o, CleanupStats* stats) {
  o.Check();
  CleanupStats s;
  s.faces_in = static_cast<std::int64_t>(mesh.faces.size());
  s.area_in = mesh.SurfaceArea();
  s.components_in = MeasureComponents(mesh).count;
  s.degenerate_removed = RemoveDegenerateFaces(mesh);
  auto t = std::chrono::steady_clock::now();
  if (o.min_component_fraction > 0 || o.min_component_faces > 0)
    RemoveSmallComponents(mesh, o.min_component_fraction, &s, o.min_component_faces);
  s.seconds_components = Seconds(t);
  const auto faces_before = static_cast<double>(mesh.faces.size());
  t = std::chrono::steady_clock::now();
  if ((o.max_faces > 0 && static_cast<std::int64_t>(mesh.faces.size()) > o.max_faces) || o.max_error > 0)
    Decimate(mesh, o.max_faces, o.max_error);
  s.seconds_decimation = Seconds(t);
  t = std::chrono::steady_clock::now();
  if (o.max_hole_edges > 0 && !mesh.empty()) FillSmallHoles(mesh, o.max_hole_edges, &s);
  s.seconds_holes = Seconds(t);
  t = std::chrono::steady_clock::now();
  if (o.max_faces > 0 && static_cast<std::int64_t>(mesh.faces.size()) > o.max_faces)
    Decimate(mesh, o.max_faces, 0);  // the faces the holes took, within the budget again
  s.seconds_decimation += Seconds(t);
  t = std::chrono::steady_clock::now();
  // Again: the hole filling splits non-manifold vertices, and what hung on
  // by one vertex (a few large triangles of the cut) comes off as a
  // component of its own. The face limit shrinks with the decimation (a
  // piece of wall halved to 34 faces is still the same piece).
  const double thinned = faces_before > 0 ? std::min(1.0, static_cast<double>(mesh.faces.size()) / faces_before) : 1;
  const int min_faces = static_cast<int>(std::ceil(o.min_component_faces * thinned));
  if (o.min_component_fraction > 0 || min_faces > 0)
    RemoveSmallComponents(mesh, o.min_component_fraction, &s, min_faces);
  s.degenerate_removed += RemoveDegenerateFaces(mesh);
  s.seconds_components += Seconds(t);
  const ComponentStats out = MeasureComponents(mesh);
  s.components_out = out.count;
  s.smallest_component_area = out.smallest_area;
  s.faces_out = static_cast<std::int64_t>(mesh.faces.size());
  if (stats) *stats = s;
  return mesh;
}

nlohmann::json ToJson(const CleanupStats& s) {
  return {{"faces_in", s.faces_in},
          {"faces_out", s.faces_out},
          {"components_in", s.components_in},
          {"components_out", s.components_out},
          {"components_removed", s.components_removed},
          {"area_in", s.area_in},
          {"area_removed", s.area_removed},
          {"smallest_component_area", s.smallest_component_area},
          {"holes", s.holes},
          {"holes_filled", s.holes_filled},
          {"hole_faces_added", s.hole_faces_added},
          {"degenerate_removed", s.degenerate_removed},
          {"components_s", s.seconds_components},
          {"holes_s", s.seconds_holes},
          {"decimation_s", s.seconds_decimation}};
}

}  // namespace v2m::tessellate
