#include "v2m/tessellate/layer_consolidation.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/tessellate/segment_triangle.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>
#include <unordered_map>

namespace v2m::tessellate {

void LayerConsolidationOptions::Check() const {
  if (!(depth_uncertainty > 0 && depth_uncertainty < 1))
    throw InvalidArgument("layer consolidation depth_uncertainty " + std::to_string(depth_uncertainty) +
                          ": expected a fraction of the distance in (0, 1)");
  if (!(max_angle_deg >= 0 && max_angle_deg < 90))
    throw InvalidArgument("layer consolidation max_angle_deg " + std::to_string(max_angle_deg) + ": expected [0, 90)");
  if (!(keep >= 0 && keep <= cover && cover <= 1))
    throw InvalidArgument("layer consolidation keep " + std::to_string(keep) + " / cover " + std::to_string(cover) +
                          ": expected 0 <= keep <= cover <= 1");
  if (!(min_gain >= 0))
    throw InvalidArgument("layer consolidation min_gain " + std::to_string(min_gain) + ": expected >= 0");
  if (max_splits < 0 || max_splits > 4)
    throw InvalidArgument("layer consolidation max_splits " + std::to_string(max_splits) + ": expected 0..4");
}

nlohmann::json ToJson(const LayerConsolidationStats& s) {
  return {{"layers", s.layers},           {"faces_in", s.faces_in},       {"faces_out", s.faces_out},
          {"new_dropped", s.new_dropped}, {"new_split", s.new_split},     {"old_dropped", s.old_dropped},
          {"old_split", s.old_split},     {"area_in", s.area_in},         {"area_out", s.area_out},
          {"seconds", s.seconds}};
}

namespace {

struct Face {
  std::array<std::uint32_t, 3> v{};
  std::int32_t layer = 0;
  double quality = 0;  // cos θ / distance²
  double sigma = 0;    // depth uncertainty, scene units
  Vec3d normal = Vec3d::Zero();
  std::uint8_t level = 0;  // midpoint splits that made it from an input face
  bool alive = true;
};

// A kept part of a face: the child taken at each subdivision level (0–2 the
// corners' quarters, 3 the middle one).
struct Part {
  std::uint8_t levels = 0;
  std::array<std::uint8_t, 4> child{};
};

using Corners = std::array<Vec3d, 3>;

Corners Child(const Corners& c, int k) {
  const Vec3d ab = 0.5 * (c[0] + c[1]), bc = 0.5 * (c[1] + c[2]), ca = 0.5 * (c[2] + c[0]);
  switch (k) {
    case 0: return {c[0], ab, ca};
    case 1: return {ab, c[1], bc};
    case 2: return {ca, bc, c[2]};
    default: return {ab, bc, ca};  // same orientation as the parent
  }
}

// The line p + t·dir meets triangle (a, b, c) at |t| ≤ reach (edges included).
bool LineMeetsTriangleWithin(const Vec3d& p, const Vec3d& dir, double reach, const Vec3d& a, const Vec3d& b,
                             const Vec3d& c) {
  return SegmentHitsTriangle(p - reach * dir, p + reach * dir, a, b, c);
}

constexpr int kSampleGrid = 4;  // 4×4 subdivision: 16 points of equal area

std::uint64_t CellKey(long x, long y, long z) {
  return (static_cast<std::uint64_t>(x) * 73856093ull) ^ (static_cast<std::uint64_t>(y) * 19349663ull) ^
         (static_cast<std::uint64_t>(z) * 83492791ull);
}

// Faces by the cells of a uniform grid that their bounding boxes meet.
class FaceGrid {
 public:
  void set_cell(double cell) { cell_ = cell; }
  double cell() const { return cell_; }

  void Insert(std::uint32_t id, const Corners& c) {
    ForCells(c[0].cwiseMin(c[1]).cwiseMin(c[2]), c[0].cwiseMax(c[1]).cwiseMax(c[2]),
             [&](std::uint64_t k) { cells_[k].push_back(id); });
  }

  // The faces in the cells that the box of `c` grown by `reach` meets, for
  // which `take` holds; sorted, each once.
  template <typename Take>
  std::vector<std::uint32_t> Near(const Corners& c, double reach, Take take) const {
    const Vec3d lo = c[0].cwiseMin(c[1]).cwiseMin(c[2]).array() - reach;
    const Vec3d hi = c[0].cwiseMax(c[1]).cwiseMax(c[2]).array() + reach;
    std::vector<std::uint32_t> ids;
    ForCells(lo, hi, [&](std::uint64_t k) {
      auto it = cells_.find(k);
      if (it != cells_.end())
        for (std::uint32_t g : it->second)
          if (take(g)) ids.push_back(g);
    });
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    return ids;
  }

 private:
  long CellOf(double v) const { return static_cast<long>(std::floor(v / cell_)); }
  template <typename Visit>
  void ForCells(const Vec3d& lo, const Vec3d& hi, Visit visit) const {
    for (long z = CellOf(lo.z()); z <= CellOf(hi.z()); ++z)
      for (long y = CellOf(lo.y()); y <= CellOf(hi.y()); ++y)
        for (long x = CellOf(lo.x()); x <= CellOf(hi.x()); ++x) visit(CellKey(x, y, z));
  }
  double cell_ = 1;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace

struct LayerConsolidator::State {
  std::vector<Vec3d> points;
  std::vector<Rgb8> colors;
  bool colored = true;
  std::vector<Face> faces;
  std::unordered_map<std::uint64_t, std::uint32_t> midpoint;  // edge (lo, hi) → vertex
  bool has_cell = false;  // the grid's cell is set by the first layer
  FaceGrid grid;          // every face ever accepted (the dead ones are skipped)
  double max_sigma = 0;
  std::int32_t last_layer = -1;

  Corners CornersOf(const Face& f) const { return {points[f.v[0]], points[f.v[1]], points[f.v[2]]}; }

  void Insert(std::uint32_t id) {
    grid.Insert(id, CornersOf(faces[id]));
    max_sigma = std::max(max_sigma, faces[id].sigma);
  }

  std::vector<Face> TakeLayer(const TriangleMesh& mesh, std::int32_t layer, const Vec3d& center,
                              double depth_uncertainty, LayerConsolidationStats* stats);
  template <typename Counts>
  std::vector<Part> Decide(const Face& f, const FaceGrid& grid, const LayerConsolidationOptions& o,
                           Counts counts) const;

  std::uint32_t Midpoint(std::uint32_t a, std::uint32_t b) {
    const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
    auto [it, fresh] = midpoint.emplace(key, static_cast<std::uint32_t>(points.size()));
    if (fresh) {
      points.push_back(0.5 * (points[a] + points[b]));
      if (colored) {
        const Eigen::Vector3i sum = colors[a].cast<int>() + colors[b].cast<int>();
        colors.push_back(((sum.array() + 1) / 2).cast<std::uint8_t>().matrix());
      }
    }
    return it->second;
  }

  // Appends the face `part` of `parent` (vertex ids), splitting with shared
  // midpoints; returns its id (not yet in the grid).
  std::uint32_t AppendPart(const Face& parent, const Part& part) {
    std::array<std::uint32_t, 3> v = parent.v;
    for (int l = 0; l < part.levels; ++l) {
      const std::uint32_t ab = Midpoint(v[0], v[1]), bc = Midpoint(v[1], v[2]), ca = Midpoint(v[2], v[0]);
      switch (part.child[l]) {
        case 0: v = {v[0], ab, ca}; break;
        case 1: v = {ab, v[1], bc}; break;
        case 2: v = {ca, bc, v[2]}; break;
        default: v = {ab, bc, ca}; break;
      }
    }
    Face f = parent;
    f.v = v;
    f.level = static_cast<std::uint8_t>(parent.level + part.levels);
    f.alive = true;
    faces.push_back(f);
    return static_cast<std::uint32_t>(faces.size() - 1);
  }
};

LayerConsolidator::LayerConsolidator(const LayerConsolidationOptions& options)
    : o_(options), s_(std::make_unique<State>()) {
  o_.Check();
}

LayerConsolidator::~LayerConsolidator() = default;

namespace {

// The share of the 16 sample points of `c` (along whose normal the layers
// are compared; uncertainty σ) that meet one of the faces `coverers`.
double Coverage(const std::vector<Face>& faces, const std::vector<Vec3d>& points, const Corners& c, double sigma,
                const std::vector<std::uint32_t>& coverers) {
  const Vec3d e1 = c[1] - c[0], e2 = c[2] - c[0];
  const Vec3d n = e1.cross(e2).normalized();
  int covered = 0, total = 0;
  for (int i = 0; i < kSampleGrid; ++i)
    for (int j = 0; i + j < kSampleGrid; ++j)
      for (int down = 0; down < 2 && i + j + down < kSampleGrid; ++down) {
        const double u = (3.0 * i + 1 + down) / (3.0 * kSampleGrid), v = (3.0 * j + 1 + down) / (3.0 * kSampleGrid);
        const Vec3d p = c[0] + u * e1 + v * e2;
        ++total;
        for (std::uint32_t g : coverers) {
          const Face& f = faces[g];
          if (LineMeetsTriangleWithin(p, n, sigma + f.sigma, points[f.v[0]], points[f.v[1]], points[f.v[2]])) {
            ++covered;
            break;
          }
        }
      }
  return static_cast<double>(covered) / total;
}

}  // namespace

// Takes in the vertices of `mesh` and returns its faces with their normal,
// accuracy and uncertainty (not yet accepted); the first layer sets the
// grid's cell to its median face extent.
std::vector<Face> LayerConsolidator::State::TakeLayer(const TriangleMesh& mesh, std::int32_t layer,
                                                     const Vec3d& center, double depth_uncertainty,
                                                     LayerConsolidationStats* stats) {
  State& s = *this;
  if (s.faces.empty() && s.points.empty()) s.colored = mesh.has_colors();
  if (s.colored && !mesh.has_colors()) {  // colours only when every layer has them
    s.colored = false;
    s.colors.clear();
  }
  const auto base = static_cast<std::uint32_t>(s.points.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    s.points.push_back(mesh.vertices[i].cast<double>());
    if (s.colored) s.colors.push_back(mesh.colors[i]);
  }
  std::vector<Face> fresh;
  fresh.reserve(mesh.faces.size());
  std::vector<double> extent;
  for (const auto& tri : mesh.faces) {
    Face f;
    f.v = {base + tri[0], base + tri[1], base + tri[2]};
    f.layer = layer;
    const Corners c = s.CornersOf(f);
    const Vec3d cross = (c[1] - c[0]).cross(c[2] - c[0]);
    const Vec3d centroid = (c[0] + c[1] + c[2]) / 3;
    const double dist = (centroid - center).norm();
    if (cross.norm() > 0 && dist > 0) {
      f.normal = cross.normalized();
      f.quality = std::abs(f.normal.dot(center - centroid)) / (dist * dist * dist);
    }
    f.sigma = depth_uncertainty * dist;
    extent.push_back((c[0].cwiseMax(c[1]).cwiseMax(c[2]) - c[0].cwiseMin(c[1]).cwiseMin(c[2])).maxCoeff());
    fresh.push_back(f);
    stats->area_in += 0.5 * cross.norm();
  }
  stats->faces_in += static_cast<std::int64_t>(fresh.size());
  if (!s.has_cell && !extent.empty()) {
    std::nth_element(extent.begin(), extent.begin() + extent.size() / 2, extent.end());
    s.grid.set_cell(std::max(extent[extent.size() / 2], 1e-9));
    s.has_cell = true;
  }
  return fresh;
}

// The parts of face f to keep against the faces of `grid` that `counts`
// accepts: recursive midpoint splits of the partly covered ones, at most
// max_splits in all over every layer.
template <typename Counts>
std::vector<Part> LayerConsolidator::State::Decide(const Face& f, const FaceGrid& grid,
                                                   const LayerConsolidationOptions& o, Counts counts) const {
  const State& s = *this;
  const double cos_max = std::cos(o.max_angle_deg * M_PI / 180);
  std::vector<Part> kept;
  const Corners corners = s.CornersOf(f);
  const std::vector<std::uint32_t> near = grid.Near(corners, f.sigma + s.max_sigma, [&](std::uint32_t g) {
    const Face& other = s.faces[g];
    return other.alive && other.layer != f.layer && std::abs(other.normal.dot(f.normal)) >= cos_max && counts(other);
  });
  if (near.empty() || f.normal.isZero()) {
    kept.push_back(Part{});
    return kept;
  }
  auto recurse = [&](auto& self, const Corners& c, Part part) -> void {
    const double cov = Coverage(s.faces, s.points, c, f.sigma, near);
    if (cov >= o.cover) return;
    if (cov <= o.keep || f.level + part.levels >= o.max_splits) {
      if (cov < 0.5) kept.push_back(part);
      return;
    }
    for (int k = 0; k < 4; ++k) {
      Part child = part;
      child.child[child.levels++] = static_cast<std::uint8_t>(k);
      self(self, Child(c, k), child);
    }
  };
  recurse(recurse, corners, Part{});
  return kept;
}

void LayerConsolidator::AddLayer(const TriangleMesh& mesh, std::int32_t layer, const Vec3d& center) {
  const auto t0 = std::chrono::steady_clock::now();
  mesh.Validate("layer " + std::to_string(layer));
  if (layer <= s_->last_layer)
    throw InvalidArgument("layer consolidation: layer " + std::to_string(layer) + " after layer " +
                          std::to_string(s_->last_layer) + " (layers must come in increasing id)");
  s_->last_layer = layer;
  ++stats_.layers;
  State& s = *s_;
  const std::vector<Face> fresh = s.TakeLayer(mesh, layer, center, o_.depth_uncertainty, &stats_);
  const double gain = 1 + o_.min_gain;  // a new copy replaces an old one when this much more accurate
  auto whole = [](const std::vector<Part>& parts) { return parts.size() == 1 && parts[0].levels == 0; };

  // (1) New faces against the earlier layers' faces that are not `gain`
  // times less accurate.
  std::vector<std::vector<Part>> new_parts(fresh.size());
  ParallelFor(0, static_cast<std::int64_t>(fresh.size()), [&](std::int64_t i0, std::int64_t i1) {
    for (std::int64_t i = i0; i < i1; ++i) {
      const Face& f = fresh[i];
      new_parts[i] = s.Decide(f, s.grid, o_, [&](const Face& g) { return g.quality * gain >= f.quality; });
    }
  });
  const auto first_new = static_cast<std::uint32_t>(s.faces.size());
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    if (new_parts[i].empty()) ++stats_.new_dropped;
    else if (!whole(new_parts[i])) ++stats_.new_split;
    for (const Part& part : new_parts[i]) s.AppendPart(fresh[i], part);
  }
  const auto end_new = static_cast<std::uint32_t>(s.faces.size());
  FaceGrid layer_grid;  // the new layer's kept faces only
  layer_grid.set_cell(s.grid.cell());
  for (std::uint32_t id = first_new; id < end_new; ++id) {
    s.Insert(id);
    layer_grid.Insert(id, s.CornersOf(s.faces[id]));
  }

  // (2) Earlier faces near the new ones against the new faces that are more
  // than `gain` times more accurate.
  std::vector<std::uint32_t> old;
  for (std::uint32_t id = first_new; id < end_new; ++id) {
    const Face& f = s.faces[id];
    for (std::uint32_t g : s.grid.Near(s.CornersOf(f), f.sigma + s.max_sigma, [&](std::uint32_t g) {
           return g < first_new && s.faces[g].alive && s.faces[g].quality * gain < f.quality;
         }))
      old.push_back(g);
  }
  std::sort(old.begin(), old.end());
  old.erase(std::unique(old.begin(), old.end()), old.end());
  std::vector<std::vector<Part>> old_parts(old.size());
  ParallelFor(0, static_cast<std::int64_t>(old.size()), [&](std::int64_t i0, std::int64_t i1) {
    for (std::int64_t i = i0; i < i1; ++i) {
      const Face& g = s.faces[old[i]];
      old_parts[i] = s.Decide(g, layer_grid, o_, [&](const Face& f) { return f.quality > g.quality * gain; });
    }
  });
  for (std::size_t i = 0; i < old.size(); ++i) {
    if (whole(old_parts[i])) continue;
    const Face g = s.faces[old[i]];
    s.faces[old[i]].alive = false;
    if (old_parts[i].empty()) {
      ++stats_.old_dropped;
      continue;
    }
    ++stats_.old_split;
    for (const Part& part : old_parts[i]) s.Insert(s.AppendPart(g, part));
  }
  stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

LayerConsolidationStats LayerConsolidator::stats() const {
  LayerConsolidationStats st = stats_;
  st.faces_out = 0;
  st.area_out = 0;
  for (const Face& f : s_->faces)
    if (f.alive) {
      const Corners c = s_->CornersOf(f);
      ++st.faces_out;
      st.area_out += 0.5 * (c[1] - c[0]).cross(c[2] - c[0]).norm();
    }
  return st;
}

TriangleMesh LayerConsolidator::Mesh(std::vector<std::int32_t>* face_layer) const {
  const State& s = *s_;
  TriangleMesh out;
  std::vector<std::int64_t> index(s.points.size(), -1);
  if (face_layer) face_layer->clear();
  for (const Face& f : s.faces) {
    if (!f.alive) continue;
    TriangleMesh::Face face{};
    for (int k = 0; k < 3; ++k) {
      if (index[f.v[k]] < 0) {
        index[f.v[k]] = static_cast<std::int64_t>(out.vertices.size());
        out.vertices.push_back(s.points[f.v[k]].cast<float>());
        if (s.colored) out.colors.push_back(s.colors[f.v[k]]);
      }
      face[k] = static_cast<std::uint32_t>(index[f.v[k]]);
    }
    out.faces.push_back(face);
    if (face_layer) face_layer->push_back(f.layer);
  }
  return out;
}

TriangleMesh ConsolidateLayers(const TriangleMesh& mesh, const std::vector<std::int32_t>& face_layer,
                               const std::vector<Vec3d>& layer_center, const LayerConsolidationOptions& options,
                               std::vector<std::int32_t>* out_face_layer, LayerConsolidationStats* stats) {
  if (face_layer.size() != mesh.faces.size())
    throw InvalidArgument("layer consolidation: " + std::to_string(face_layer.size()) + " layer ids for " +
                          std::to_string(mesh.faces.size()) + " faces");
  std::vector<std::vector<std::uint32_t>> faces_of(layer_center.size());
  for (std::size_t i = 0; i < face_layer.size(); ++i) {
    const std::int32_t l = face_layer[i];
    if (l < 0 || l >= static_cast<std::int32_t>(layer_center.size()))
      throw InvalidArgument("layer consolidation: face " + std::to_string(i) + " has layer " + std::to_string(l) +
                            ", expected 0.." + std::to_string(static_cast<long>(layer_center.size()) - 1));
    faces_of[l].push_back(static_cast<std::uint32_t>(i));
  }
  LayerConsolidator consolidator(options);
  for (std::size_t l = 0; l < faces_of.size(); ++l) {
    if (faces_of[l].empty()) continue;
    // The layer's own mesh: its faces and the vertices they use.
    TriangleMesh part;
    std::unordered_map<std::uint32_t, std::uint32_t> local;
    for (std::uint32_t fi : faces_of[l]) {
      TriangleMesh::Face f{};
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = mesh.faces[fi][k];
        auto [it, fresh] = local.emplace(v, static_cast<std::uint32_t>(part.vertices.size()));
        if (fresh) {
          part.vertices.push_back(mesh.vertices[v]);
          if (mesh.has_colors()) part.colors.push_back(mesh.colors[v]);
        }
        f[k] = it->second;
      }
      part.faces.push_back(f);
    }
    consolidator.AddLayer(part, static_cast<std::int32_t>(l), layer_center[l]);
  }
  TriangleMesh out = consolidator.Mesh(out_face_layer);
  if (stats) *stats = consolidator.stats();
  return out;
}

}  // namespace v2m::tessellate
