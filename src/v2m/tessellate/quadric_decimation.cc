// Decimate() of mesh_cleanup.h: quadric edge collapse (Garland & Heckbert
// 1997), written here rather than taken from CGAL, whose generic
// Surface_mesh_simplification collapses about 18 000 edges a second on the
// project machine — 70 s for a 1.3 M-face volume mesh, over the whole model
// stage's budget. This one works on flat arrays and a binary heap.
//
// Each vertex carries the sum of the plane quadrics of its original faces
// (weight 1 per face: marching-cubes faces are of one size) plus, on the
// mesh's border, planes through each border edge perpendicular to its face
// (weight kBorderWeight), so that borders keep their place. An edge's cost is
// the quadric of the merged vertex at its optimal position (the 3×3 solve,
// or the best of the ends and the midpoint when it is ill-conditioned).
// A collapse is refused when it would
//   - join two vertices whose neighbourhoods share more vertices than the
//     edge's faces explain (the link condition: it would pinch the surface),
//   - turn a face over or make it degenerate (its normal moves by more than
//     90°, or its area falls below 1e-3 of what it was),
//   - join two border vertices through an edge that is not a border edge.
// Refused edges wait until a neighbour's collapse re-queues them.
//
// Deterministic: one thread, ties in cost broken by the vertex ids.
#include "v2m/tessellate/mesh_cleanup.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

namespace v2m::tessellate {

namespace {

constexpr double kBorderWeight = 100;
constexpr double kMaxTurnCos = 0.0;        // refuse normals turned by more than 90°
constexpr double kMinAreaRatio = 1e-3;     // refuse faces shrinking below this

// Symmetric 4×4 quadric: upper triangle, row by row.
struct Quadric {
  std::array<double, 10> q{};
  static Quadric Plane(const Eigen::Vector3d& n, double d, double w) {
    Quadric r;
    const double a = n.x(), b = n.y(), c = n.z();
    r.q = {a * a, a * b, a * c, a * d, b * b, b * c, b * d, c * c, c * d, d * d};
    for (double& x : r.q) x *= w;
    return r;
  }
  Quadric& operator+=(const Quadric& o) {
    for (int i = 0; i < 10; ++i) q[i] += o.q[i];
    return *this;
  }
  double Error(const Eigen::Vector3d& p) const {
    const double x = p.x(), y = p.y(), z = p.z();
    return q[0] * x * x + 2 * q[1] * x * y + 2 * q[2] * x * z + 2 * q[3] * x + q[4] * y * y + 2 * q[5] * y * z +
           2 * q[6] * y + q[7] * z * z + 2 * q[8] * z + q[9];
  }
  // The minimiser, when the 3×3 system is well conditioned.
  bool Optimum(Eigen::Vector3d* p) const {
    Eigen::Matrix3d A;
    A << q[0], q[1], q[2], q[1], q[4], q[5], q[2], q[5], q[7];
    const Eigen::Vector3d b(-q[3], -q[6], -q[8]);
    const double scale = A.cwiseAbs().maxCoeff();
    if (!(scale > 0) || std::abs(A.determinant()) < 1e-9 * scale * scale * scale) return false;
    *p = A.inverse() * b;
    return p->allFinite();
  }
};

struct HeapEntry {
  double cost;
  std::uint32_t a, b;            // a < b
  std::uint32_t stamp_a, stamp_b;  // the vertices' versions when queued
  bool operator>(const HeapEntry& o) const {
    if (cost != o.cost) return cost > o.cost;
    return a != o.a ? a > o.a : b > o.b;
  }
};

class Decimator {
 public:
  explicit Decimator(const TriangleMesh& mesh);
  void Run(std::int64_t max_faces, double max_error);
  void WriteTo(TriangleMesh& mesh) const;

 private:
  void AddQuadrics();
  void Queue(std::uint32_t a, std::uint32_t b);
  Eigen::Vector3d Placement(std::uint32_t a, std::uint32_t b, double* cost) const;
  bool CanCollapse(std::uint32_t a, std::uint32_t b, const Eigen::Vector3d& p);
  void Collapse(std::uint32_t a, std::uint32_t b, const Eigen::Vector3d& p);
  void Neighbours(std::uint32_t v, std::vector<std::uint32_t>* out);
  int CommonNeighbours(std::uint32_t a, std::uint32_t b);
  bool Alive(std::uint32_t f) const { return face_alive_[f]; }

  std::vector<Eigen::Vector3d> pos_;
  std::vector<Quadric> quadric_;
  std::vector<std::uint32_t> stamp_;
  std::vector<char> vertex_alive_, border_;
  std::vector<TriangleMesh::Face> faces_;
  std::vector<char> face_alive_;
  std::vector<std::vector<std::uint32_t>> vertex_faces_;
  std::vector<Rgb8> colors_;
  std::priority_queue<HeapEntry, std::vector<HeapEntry>, std::greater<>> heap_;
  std::int64_t live_faces_ = 0;
  std::vector<std::uint32_t> scratch_;
  std::vector<std::uint32_t> mark_;  // per vertex: the token of the last CommonNeighbours that saw it
  std::uint32_t mark_token_ = 0;
};

Decimator::Decimator(const TriangleMesh& mesh)
    : pos_(mesh.vertices.size()),
      quadric_(mesh.vertices.size()),
      stamp_(mesh.vertices.size(), 0),
      vertex_alive_(mesh.vertices.size(), 1),
      border_(mesh.vertices.size(), 0),
      faces_(mesh.faces),
      face_alive_(mesh.faces.size(), 1),
      vertex_faces_(mesh.vertices.size()),
      colors_(mesh.colors),
      live_faces_(static_cast<std::int64_t>(mesh.faces.size())),
      mark_(mesh.vertices.size(), 0) {
  for (std::size_t v = 0; v < pos_.size(); ++v) pos_[v] = mesh.vertices[v].cast<double>();
  for (std::uint32_t f = 0; f < faces_.size(); ++f)
    for (std::uint32_t v : faces_[f]) vertex_faces_[v].push_back(f);
  AddQuadrics();
  std::vector<std::uint32_t> n;
  for (std::uint32_t v = 0; v < pos_.size(); ++v) {
    Neighbours(v, &n);
    for (std::uint32_t w : n)
      if (v < w) Queue(v, w);
  }
}

// Face planes into their vertices; border edges (used by one face) add a
// plane through the edge perpendicular to the face.
void Decimator::AddQuadrics() {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> edges;  // (edge key, face)
  edges.reserve(faces_.size() * 3);
  for (std::uint32_t f = 0; f < faces_.size(); ++f) {
    const auto& t = faces_[f];
    Eigen::Vector3d n = (pos_[t[1]] - pos_[t[0]]).cross(pos_[t[2]] - pos_[t[0]]);
    if (n.norm() == 0) continue;
    n.normalize();
    const Quadric q = Quadric::Plane(n, -n.dot(pos_[t[0]]), 1.0);
    for (std::uint32_t v : t) quadric_[v] += q;
    for (int j = 0; j < 3; ++j) {
      const std::uint32_t a = std::min(t[j], t[(j + 1) % 3]), b = std::max(t[j], t[(j + 1) % 3]);
      edges.push_back({(static_cast<std::uint64_t>(a) << 32) | b, f});
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const bool single = (i == 0 || edges[i - 1].first != edges[i].first) &&
                        (i + 1 == edges.size() || edges[i + 1].first != edges[i].first);
    if (!single) continue;
    const std::uint32_t a = static_cast<std::uint32_t>(edges[i].first >> 32), b = static_cast<std::uint32_t>(edges[i].first);
    const auto& t = faces_[edges[i].second];
    const Eigen::Vector3d fn = (pos_[t[1]] - pos_[t[0]]).cross(pos_[t[2]] - pos_[t[0]]);
    Eigen::Vector3d n = (pos_[b] - pos_[a]).cross(fn);
    if (n.norm() == 0) continue;
    n.normalize();
    const Quadric q = Quadric::Plane(n, -n.dot(pos_[a]), kBorderWeight);
    quadric_[a] += q;
    quadric_[b] += q;
    border_[a] = border_[b] = 1;
  }
}

void Decimator::Neighbours(std::uint32_t v, std::vector<std::uint32_t>* out) {
  out->clear();
  for (std::uint32_t f : vertex_faces_[v]) {
    if (!Alive(f)) continue;
    for (std::uint32_t w : faces_[f])
      if (w != v) out->push_back(w);
  }
  std::sort(out->begin(), out->end());
  out->erase(std::unique(out->begin(), out->end()), out->end());
}

Eigen::Vector3d Decimator::Placement(std::uint32_t a, std::uint32_t b, double* cost) const {
  Quadric q = quadric_[a];
  q += quadric_[b];
  Eigen::Vector3d best;
  if (q.Optimum(&best)) {
    // Keep the optimum near the edge: far away it is a sign of a nearly
    // flat quadric, and the ends or the midpoint are safer.
    const double len = (pos_[a] - pos_[b]).norm();
    if ((best - 0.5 * (pos_[a] + pos_[b])).norm() <= 2 * len) {
      *cost = std::max(0.0, q.Error(best));
      return best;
    }
  }
  const Eigen::Vector3d candidates[3] = {pos_[a], pos_[b], 0.5 * (pos_[a] + pos_[b])};
  *cost = INFINITY;
  for (const Eigen::Vector3d& c : candidates) {
    const double e = q.Error(c);
    if (e < *cost) {
      *cost = e;
      best = c;
    }
  }
  *cost = std::max(0.0, *cost);
  return best;
}

void Decimator::Queue(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  double cost;
  Placement(a, b, &cost);
  heap_.push({cost, a, b, stamp_[a], stamp_[b]});
}

// The vertices next to both a and b, counted with marks (no sorting).
int Decimator::CommonNeighbours(std::uint32_t a, std::uint32_t b) {
  ++mark_token_;
  for (std::uint32_t f : vertex_faces_[a])
    if (Alive(f))
      for (std::uint32_t w : faces_[f])
        if (w != a) mark_[w] = mark_token_;
  ++mark_token_;  // a second token: each common vertex is counted once
  int common = 0;
  for (std::uint32_t f : vertex_faces_[b])
    if (Alive(f))
      for (std::uint32_t w : faces_[f])
        if (w != b && mark_[w] == mark_token_ - 1) {
          mark_[w] = mark_token_;
          ++common;
        }
  return common;
}

bool Decimator::CanCollapse(std::uint32_t a, std::uint32_t b, const Eigen::Vector3d& p) {
  const int common = CommonNeighbours(a, b);
  int shared_faces = 0;
  for (std::uint32_t f : vertex_faces_[a])
    if (Alive(f) && (faces_[f][0] == b || faces_[f][1] == b || faces_[f][2] == b)) ++shared_faces;
  if (common != shared_faces) return false;        // the link condition
  if (shared_faces == 2 && border_[a] && border_[b]) return false;  // would pinch two borders together
  if (shared_faces == 0) return false;
  for (std::uint32_t v : {a, b})
    for (std::uint32_t f : vertex_faces_[v]) {
      if (!Alive(f)) continue;
      const auto& t = faces_[f];
      if ((t[0] == a || t[1] == a || t[2] == a) && (t[0] == b || t[1] == b || t[2] == b)) continue;  // dies
      Eigen::Vector3d q[3];
      for (int k = 0; k < 3; ++k) q[k] = t[k] == v ? p : pos_[t[k]];
      const Eigen::Vector3d n0 = (pos_[t[1]] - pos_[t[0]]).cross(pos_[t[2]] - pos_[t[0]]);
      const Eigen::Vector3d n1 = (q[1] - q[0]).cross(q[2] - q[0]);
      if (n1.norm() < kMinAreaRatio * n0.norm()) return false;
      if (n0.dot(n1) <= kMaxTurnCos * n0.norm() * n1.norm()) return false;
    }
  return true;
}

void Decimator::Collapse(std::uint32_t a, std::uint32_t b, const Eigen::Vector3d& p) {
  for (std::uint32_t f : vertex_faces_[b]) {
    if (!Alive(f)) continue;
    auto& t = faces_[f];
    if (t[0] == a || t[1] == a || t[2] == a) {
      face_alive_[f] = 0;
      --live_faces_;
      continue;
    }
    for (std::uint32_t& v : t)
      if (v == b) v = a;
    vertex_faces_[a].push_back(f);
  }
  // Compact a's list: dead faces out.
  auto& fa = vertex_faces_[a];
  fa.erase(std::remove_if(fa.begin(), fa.end(), [&](std::uint32_t f) { return !Alive(f); }), fa.end());
  vertex_faces_[b].clear();
  vertex_faces_[b].shrink_to_fit();
  vertex_alive_[b] = 0;
  pos_[a] = p;
  quadric_[a] += quadric_[b];
  border_[a] = border_[a] || border_[b];
  ++stamp_[a];
  ++stamp_[b];
  Neighbours(a, &scratch_);
  for (std::uint32_t w : scratch_) Queue(a, w);
}

void Decimator::Run(std::int64_t max_faces, double max_error) {
  const double max_cost = max_error > 0 ? max_error * max_error : INFINITY;
  while (!heap_.empty()) {
    if (max_faces > 0 && live_faces_ <= max_faces) break;
    const HeapEntry e = heap_.top();
    heap_.pop();
    if (!vertex_alive_[e.a] || !vertex_alive_[e.b] || e.stamp_a != stamp_[e.a] || e.stamp_b != stamp_[e.b]) continue;
    if (e.cost > max_cost) break;
    double cost;
    const Eigen::Vector3d p = Placement(e.a, e.b, &cost);
    if (!CanCollapse(e.a, e.b, p)) continue;
    Collapse(e.a, e.b, p);
  }
}

void Decimator::WriteTo(TriangleMesh& mesh) const {
  std::vector<std::uint32_t> id(pos_.size(), UINT32_MAX);
  TriangleMesh out;
  for (std::uint32_t f = 0; f < faces_.size(); ++f) {
    if (!face_alive_[f]) continue;
    TriangleMesh::Face t;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = faces_[f][k];
      if (id[v] == UINT32_MAX) {
        id[v] = static_cast<std::uint32_t>(out.vertices.size());
        out.vertices.push_back(pos_[v].cast<float>());
        if (!colors_.empty()) out.colors.push_back(colors_[v]);
      }
      t[k] = id[v];
    }
    out.faces.push_back(t);
  }
  mesh = std::move(out);
}

}  // namespace

void Decimate(TriangleMesh& mesh, std::int64_t max_faces, double max_error) {
  if (mesh.faces.empty()) return;
  Decimator d(mesh);
  d.Run(max_faces, max_error);
  d.WriteTo(mesh);
}

}  // namespace v2m::tessellate
