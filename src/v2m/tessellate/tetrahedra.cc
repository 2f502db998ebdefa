// CGAL's triangulation is seen here and in no header (linked PRIVATE: its
// -frounding-math stays in this library).
#include "v2m/tessellate/tetrahedra.h"

#include "v2m/core/error.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

namespace v2m::tessellate {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, Kernel>;
using CellBase = CGAL::Triangulation_cell_base_with_info_3<std::int32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase, CGAL::Sequential_tag>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

}  // namespace

Tetrahedra Tetrahedralise(const std::vector<Vec3d>& points) {
  std::vector<std::pair<Kernel::Point_3, std::uint32_t>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    input.emplace_back(Kernel::Point_3(points[i].x(), points[i].y(), points[i].z()), static_cast<std::uint32_t>(i));
  Delaunay dt(input.begin(), input.end());
  if (dt.dimension() < 3)
    throw GeometryError("graph cut: the " + std::to_string(points.size()) +
                        " points lie on one plane, line or point: there is no tetrahedron to label");
  Tetrahedra m;
  m.points = points;
  std::int32_t n = 0;
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) c->info() = dt.is_infinite(c) ? -1 : n++;
  m.cells.resize(static_cast<std::size_t>(n));
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    Tetrahedra::Cell& cell = m.cells[static_cast<std::size_t>(c->info())];
    for (int k = 0; k < 4; ++k) {
      cell.vertex[k] = static_cast<std::int32_t>(c->vertex(k)->info());
      const auto nb = c->neighbor(k);
      cell.across[k] = nb->info() < 0 ? -1 : (nb->info() << 2 | nb->index(c));
    }
  }
  m.star_begin.assign(points.size() + 1, 0);
  for (const Tetrahedra::Cell& c : m.cells)
    for (std::int32_t v : c.vertex) ++m.star_begin[v + 1];
  std::partial_sum(m.star_begin.begin(), m.star_begin.end(), m.star_begin.begin());
  m.star.resize(4 * m.cells.size());
  std::vector<std::int32_t> fill(m.star_begin.begin(), m.star_begin.end() - 1);
  for (std::int32_t c = 0; c < n; ++c)
    for (std::int32_t v : m.cells[c].vertex) m.star[fill[v]++] = c;
  return m;
}

namespace {

// Twice the signed area of (origin, a, b): > 0 when the origin sees a → b
// counter-clockwise.
template <class P>
double Cross(const P& a, const P& b) {
  return a.x * b.y - a.y * b.x;
}

// Distance along the line where it crosses the projected triangle (a, b, c),
// counter-clockwise around the origin: the barycentric mean of the vertices'.
template <class P>
double CrossingT(const P& a, const P& b, const P& c) {
  const double la = Cross(b, c), lb = Cross(c, a), lc = Cross(a, b), sum = la + lb + lc;
  if (!(sum > 0)) return (a.t + b.t + c.t) / 3;  // the facet is edge-on to the line
  return (la * a.t + lb * b.t + lc * c.t) / sum;
}

constexpr double kMiss = -1e-3;  // the line may miss a facet of the start by this (barycentric) and still count

}  // namespace

RayWalk::Projected RayWalk::Project(std::int32_t v) const {
  const Vec3d q = m_->points[v] - o_;
  return {u_.dot(q), w_.dot(q), d_.dot(q)};
}

void RayWalk::Start(const Tetrahedra& m, std::int32_t p, const Vec3d& d, RayWalk* forward, RayWalk* backward) {
  RayWalk* walks[2] = {forward, backward};
  const Vec3d helper = std::abs(d.x()) < 0.6 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
  const Vec3d u = d.cross(helper).normalized(), w = d.cross(u);
  for (int s = 0; s < 2; ++s) {
    RayWalk& r = *walks[s];
    r.m_ = &m;
    r.cell_ = -1;
    r.exit_ = -1;
    r.t_ = 0;
    r.lost_ = false;
    r.o_ = m.points[p];
    r.d_ = s == 0 ? d : Vec3d(-d);
    r.u_ = u;
    r.w_ = w;
  }
  // Of the cells around p, the line passes through the facets opposite p of
  // two: the one with the crossing in front (t > 0) and the one behind.
  double best[2] = {kMiss, kMiss};
  for (std::int32_t i = m.star_begin[p]; i < m.star_begin[p + 1]; ++i) {
    const std::int32_t c = m.star[i];
    const Tetrahedra::Cell& cell = m.cells[c];
    int k = 0;
    while (cell.vertex[k] != p) ++k;
    std::array<std::int32_t, 3> f;
    for (int j = 0, n = 0; j < 4; ++j)
      if (j != k) f[n++] = cell.vertex[j];
    std::array<Projected, 3> q = {forward->Project(f[0]), forward->Project(f[1]), forward->Project(f[2])};
    if (Cross(q[0], q[1]) + Cross(q[1], q[2]) + Cross(q[2], q[0]) < 0) {
      std::swap(f[1], f[2]);
      std::swap(q[1], q[2]);
    }
    const double la = Cross(q[1], q[2]), lb = Cross(q[2], q[0]), lc = Cross(q[0], q[1]), sum = la + lb + lc;
    if (!(sum > 0)) continue;  // edge-on
    const double score = std::min({la, lb, lc}) / sum;
    const double t = (la * q[0].t + lb * q[1].t + lc * q[2].t) / sum;
    const int side = t > 0 ? 0 : 1;
    if (t == 0 || score <= best[side]) continue;
    best[side] = score;
    RayWalk& r = *walks[side];
    r.cell_ = c;
    r.exit_ = k;
    r.t_ = side == 0 ? t : -t;
    r.face_ = f;
    r.proj_ = q;
    if (side == 1)
      for (Projected& x : r.proj_) x.t = -x.t;
  }
}

void RayWalk::SetExit(std::int32_t opposite_vertex) {
  const Tetrahedra::Cell& cell = m_->cells[cell_];
  exit_ = 0;
  while (exit_ < 3 && cell.vertex[exit_] != opposite_vertex) ++exit_;
}

bool RayWalk::Advance() {
  if (cell_ < 0) return false;
  const std::int32_t next = m_->neighbor(cell_, exit_);
  if (next < 0) {
    cell_ = -1;
    return false;
  }
  const std::int32_t v = m_->cells[next].vertex[m_->mirror(cell_, exit_)];
  cell_ = next;
  const Projected pv = Project(v);
  const Projected &a = proj_[0], &b = proj_[1], &c = proj_[2];
  const double xa = Cross(pv, a), xb = Cross(pv, b), xc = Cross(pv, c);
  // The line leaves by (a, b, v) when a lies left of the origin → v and b
  // right of it; by (v, b, c) and (a, v, c) likewise.
  const double leave_abv = std::min(xa, -xb), leave_vbc = std::min(xb, -xc), leave_avc = std::min(xc, -xa);
  if (xa == 0 && xb == 0 && xc == 0) {  // the line runs through v itself
    lost_ = true;
    cell_ = -1;
    return false;
  }
  std::int32_t opposite;
  if (leave_abv >= leave_vbc && leave_abv >= leave_avc) {
    opposite = face_[2];
    face_[2] = v;
    proj_[2] = pv;
  } else if (leave_vbc >= leave_avc) {
    opposite = face_[0];
    face_[0] = v;
    proj_[0] = pv;
  } else {
    opposite = face_[1];
    face_[1] = v;
    proj_[1] = pv;
  }
  SetExit(opposite);
  t_ = CrossingT(proj_[0], proj_[1], proj_[2]);
  return true;
}

}  // namespace v2m::tessellate
