#include "v2m/tessellate/layer_components.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

namespace v2m::tessellate {

namespace {

// Squared distance from p to triangle (a, b, c) (Ericson, Real-Time
// Collision Detection, 5.1.5).
double SquaredDistanceToTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Vec3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (ap - (d1 / (d1 - d3)) * ab).squaredNorm();
  const Vec3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (ap - (d2 / (d2 - d6)) * ac).squaredNorm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (bp - ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b)).squaredNorm();
  const double denom = 1 / (va + vb + vc);
  return (ap - (vb * denom) * ab - (vc * denom) * ac).squaredNorm();
}

std::int64_t Find(std::vector<std::int64_t>& parent, std::int64_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

void Unite(std::vector<std::int64_t>& parent, std::int64_t a, std::int64_t b) {
  a = Find(parent, a);
  b = Find(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root is the smallest index: order-free
}

std::uint64_t CellKey(long x, long y, long z) {
  return (static_cast<std::uint64_t>(x) * 73856093ull) ^ (static_cast<std::uint64_t>(y) * 19349663ull) ^
         (static_cast<std::uint64_t>(z) * 83492791ull);
}

// Per vertex 1 when it lies on an edge used by one face only.
std::vector<std::uint8_t> BorderVertices(const TriangleMesh& mesh) {
  std::unordered_map<std::uint64_t, int> uses;
  auto key = [](std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
  };
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) ++uses[key(f[k], f[(k + 1) % 3])];
  std::vector<std::uint8_t> border(mesh.vertices.size(), 0);
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k)
      if (uses[key(f[k], f[(k + 1) % 3])] == 1) border[f[k]] = border[f[(k + 1) % 3]] = 1;
  return border;
}

}  // namespace

std::vector<std::int64_t> LayeredComponents(const TriangleMesh& mesh, const std::vector<std::int32_t>& face_layer,
                                            const std::vector<double>& face_reach) {
  const std::size_t F = mesh.faces.size();
  if (face_layer.size() != F || face_reach.size() != F)
    throw InvalidArgument("layered components: " + std::to_string(face_layer.size()) + " layer ids and " +
                          std::to_string(face_reach.size()) + " reaches for " + std::to_string(F) + " faces");
  std::vector<std::int64_t> parent(F);
  std::iota(parent.begin(), parent.end(), 0);
  // Shared vertices.
  std::vector<std::int64_t> first_face(mesh.vertices.size(), -1);
  for (std::size_t f = 0; f < F; ++f)
    for (std::uint32_t v : mesh.faces[f]) {
      if (first_face[v] < 0) first_face[v] = static_cast<std::int64_t>(f);
      else Unite(parent, first_face[v], static_cast<std::int64_t>(f));
    }
  if (F == 0) return parent;
  // Border vertices near faces of other layers: a grid of the faces' boxes
  // grown by their reach, cell = the median grown extent.
  std::vector<Vec3d> lo(F), hi(F);
  std::vector<double> extent(F);
  for (std::size_t f = 0; f < F; ++f) {
    const Vec3d a = mesh.vertices[mesh.faces[f][0]].cast<double>(), b = mesh.vertices[mesh.faces[f][1]].cast<double>(),
                c = mesh.vertices[mesh.faces[f][2]].cast<double>();
    lo[f] = a.cwiseMin(b).cwiseMin(c).array() - face_reach[f];
    hi[f] = a.cwiseMax(b).cwiseMax(c).array() + face_reach[f];
    extent[f] = (hi[f] - lo[f]).maxCoeff();
  }
  std::nth_element(extent.begin(), extent.begin() + F / 2, extent.end());
  const double cell = std::max(extent[F / 2], 1e-9);
  auto cell_of = [&](double v) { return static_cast<long>(std::floor(v / cell)); };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
  for (std::size_t f = 0; f < F; ++f)
    for (long z = cell_of(lo[f].z()); z <= cell_of(hi[f].z()); ++z)
      for (long y = cell_of(lo[f].y()); y <= cell_of(hi[f].y()); ++y)
        for (long x = cell_of(lo[f].x()); x <= cell_of(hi[f].x()); ++x)
          grid[CellKey(x, y, z)].push_back(static_cast<std::uint32_t>(f));
  const std::vector<std::uint8_t> border = BorderVertices(mesh);
  // Per border vertex the faces of other layers it touches (parallel, one
  // slot per vertex), then joined in vertex order.
  std::vector<std::vector<std::uint32_t>> touches(mesh.vertices.size());
  ParallelFor(0, static_cast<std::int64_t>(mesh.vertices.size()), [&](std::int64_t v0, std::int64_t v1) {
    for (std::int64_t v = v0; v < v1; ++v) {
      if (!border[v] || first_face[v] < 0) continue;
      const Vec3d p = mesh.vertices[v].cast<double>();
      const std::int32_t own = face_layer[first_face[v]];
      auto it = grid.find(CellKey(cell_of(p.x()), cell_of(p.y()), cell_of(p.z())));
      if (it == grid.end()) continue;
      for (std::uint32_t g : it->second) {
        if (face_layer[g] == own || (p.array() < lo[g].array()).any() || (p.array() > hi[g].array()).any()) continue;
        const auto& fg = mesh.faces[g];
        if (SquaredDistanceToTriangle(p, mesh.vertices[fg[0]].cast<double>(), mesh.vertices[fg[1]].cast<double>(),
                                      mesh.vertices[fg[2]].cast<double>()) <= face_reach[g] * face_reach[g])
          touches[v].push_back(g);
      }
    }
  });
  for (std::size_t v = 0; v < touches.size(); ++v)
    for (std::uint32_t g : touches[v]) Unite(parent, first_face[v], g);
  for (std::size_t f = 0; f < F; ++f) parent[f] = Find(parent, static_cast<std::int64_t>(f));
  return parent;
}

void RemoveSmallLayeredComponents(TriangleMesh* mesh, std::vector<std::int32_t>* face_layer,
                                  std::vector<double>* face_reach, double min_fraction, LayerComponentStats* stats) {
  const std::vector<std::int64_t> component = LayeredComponents(*mesh, *face_layer, *face_reach);
  const std::size_t F = mesh->faces.size();
  std::vector<double> area(F, 0);
  double total = 0;
  for (std::size_t f = 0; f < F; ++f) {
    const auto& t = mesh->faces[f];
    const Vec3d a = mesh->vertices[t[0]].cast<double>(), b = mesh->vertices[t[1]].cast<double>(),
                c = mesh->vertices[t[2]].cast<double>();
    const double af = 0.5 * (b - a).cross(c - a).norm();
    area[component[f]] += af;  // component ids are face indices
    total += af;
  }
  LayerComponentStats st;
  st.area_in = total;
  for (std::size_t f = 0; f < F; ++f)
    if (component[f] == static_cast<std::int64_t>(f)) {
      ++st.components_in;
      st.components_removed += area[f] < min_fraction * total;
    }
  TriangleMesh out;
  std::vector<std::int32_t> layers;
  std::vector<double> reach;
  std::vector<std::int64_t> index(mesh->vertices.size(), -1);
  for (std::size_t f = 0; f < F; ++f) {
    if (area[component[f]] < min_fraction * total) {
      ++st.faces_removed;
      continue;
    }
    TriangleMesh::Face face{};
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = mesh->faces[f][k];
      if (index[v] < 0) {
        index[v] = static_cast<std::int64_t>(out.vertices.size());
        out.vertices.push_back(mesh->vertices[v]);
        if (mesh->has_colors()) out.colors.push_back(mesh->colors[v]);
      }
      face[k] = static_cast<std::uint32_t>(index[v]);
    }
    out.faces.push_back(face);
    layers.push_back((*face_layer)[f]);
    reach.push_back((*face_reach)[f]);
  }
  st.area_removed = total - out.SurfaceArea();
  *mesh = std::move(out);
  *face_layer = std::move(layers);
  *face_reach = std::move(reach);
  if (stats) *stats = st;
}

}  // namespace v2m::tessellate
