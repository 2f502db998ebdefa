// The only translation unit of the stage that sees CGAL's triangulation (it
// is linked PRIVATE: its -frounding-math stays here).
#include "v2m/tessellate/delaunay_graph_cut.h"

#include "v2m/core/error.h"
#include "v2m/core/max_flow.h"
#include "v2m/core/parallel.h"
#include "v2m/tessellate/rtdqt.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

namespace v2m::tessellate {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, Kernel>;
using CellBase = CGAL::Triangulation_cell_base_with_info_3<std::int32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase, CGAL::Sequential_tag>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// The tetrahedralisation as flat arrays, read by the ray walks in parallel
// (CGAL's incident-cell queries mark cells and are not thread-safe).
struct Mesh3 {
  std::vector<Vec3d> points;           // per vertex
  std::vector<std::int32_t> vertex;    // 4 per cell: vertex ids
  std::vector<std::int32_t> neighbor;  // 4 per cell: the cell across facet k (opposite vertex k), −1 = infinite
  std::vector<std::int8_t> mirror;     // 4 per cell: k of this cell's facet as seen from the neighbour
  std::vector<std::int32_t> star_begin, star;  // CSR: the finite cells around each vertex
  std::int32_t cells() const { return static_cast<std::int32_t>(vertex.size() / 4); }
};

// Ray (origin o, unit direction d) against triangle (a, b, c), Möller–Trumbore
// without culling: the distance t along the ray and the smallest barycentric
// coordinate of the hit (negative: it misses by that much).
struct Hit {
  double t = -1, score = -std::numeric_limits<double>::infinity();
};
Hit RayTriangle(const Vec3d& o, const Vec3d& d, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  Hit h;
  if (std::abs(det) < 1e-300) return h;
  const double inv = 1.0 / det;
  const Vec3d s = o - a;
  const double u = s.dot(p) * inv;
  const Vec3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  h.t = e2.dot(q) * inv;
  h.score = std::min({u, v, 1 - u - v});
  return h;
}

// The cell of p's star that the ray from vertex p along d enters, and its
// facet opposite p (crossed at distance t); cell −1 when the ray leaves the
// hull at once (p on the hull, d pointing out).
struct Step {
  std::int32_t cell = -1;
  int facet = -1;
  double t = 0;
};
constexpr double kMiss = -1e-3;  // a hit may miss a triangle by this (barycentric) and still count

Step FirstStep(const Mesh3& m, std::int32_t p, const Vec3d& d) {
  Step best;
  double best_score = kMiss;
  const Vec3d& o = m.points[p];
  for (std::int32_t s = m.star_begin[p]; s < m.star_begin[p + 1]; ++s) {
    const std::int32_t c = m.star[s];
    int k = 0;
    while (m.vertex[4 * c + k] != p) ++k;
    std::array<Vec3d, 3> tri;
    for (int j = 0, n = 0; j < 4; ++j)
      if (j != k) tri[n++] = m.points[m.vertex[4 * c + j]];
    const Hit h = RayTriangle(o, d, tri[0], tri[1], tri[2]);
    if (h.t > 0 && h.score > best_score) {
      best_score = h.score;
      best = {c, k, h.t};
    }
  }
  return best;
}

// The facet through which the ray leaves cell c, entered through facet
// `entry` at distance t_in; facet −1 when none is found (degenerate).
Step NextStep(const Mesh3& m, std::int32_t c, int entry, double t_in, const Vec3d& o, const Vec3d& d) {
  Step best{c, -1, 0};
  double best_score = kMiss;
  for (int k = 0; k < 4; ++k) {
    if (k == entry) continue;
    std::array<Vec3d, 3> tri;
    for (int j = 0, n = 0; j < 4; ++j)
      if (j != k) tri[n++] = m.points[m.vertex[4 * c + j]];
    const Hit h = RayTriangle(o, d, tri[0], tri[1], tri[2]);
    if (h.t >= t_in * (1 - 1e-9) - 1e-12 && h.score > best_score) {
      best_score = h.score;
      best.facet = k;
      best.t = h.t;
    }
  }
  return best;
}

struct Weights {
  explicit Weights(std::int32_t cells) : facet(4 * static_cast<std::size_t>(cells)), outside(cells), inside(cells) {}
  // facet[4c + k]: paid when the cell across facet k is outside and c inside.
  std::vector<std::atomic<std::int64_t>> facet;
  std::vector<std::atomic<std::int64_t>> outside;  // paid when the cell is inside
  std::vector<std::atomic<std::int64_t>> inside;   // paid when the cell is outside
};
constexpr double kUnit = 1000;  // one observation's weight α, as an integer capacity

struct WalkCounts {
  std::int64_t facets = 0, lost = 0;
};

// One observation: point p seen from camera centre `camera`.
void WalkRay(const Mesh3& m, std::int32_t p, const Vec3d& camera, double sigma, double depth_inside, Weights* w,
             WalkCounts* counts) {
  const Vec3d& o = m.points[p];
  Vec3d d = camera - o;
  const double length = d.norm();
  if (!(length > 0)) return;
  d /= length;
  auto add = [](std::atomic<std::int64_t>& a, std::int64_t v) { a.fetch_add(v, std::memory_order_relaxed); };
  const std::int64_t unit = static_cast<std::int64_t>(kUnit);
  // Behind the point, up to `depth_inside`: inside.
  Step behind = FirstStep(m, p, -d);
  for (int guard = 0; behind.cell >= 0 && guard < 10000; ++guard) {
    add(w->inside[behind.cell], unit);
    if (behind.facet < 0 || behind.t >= depth_inside) break;
    const std::int32_t next = m.neighbor[4 * behind.cell + behind.facet];
    if (next < 0) break;
    behind = NextStep(m, next, m.mirror[4 * behind.cell + behind.facet], behind.t, o, -d);
  }
  // In front: free space up to the camera.
  Step s = FirstStep(m, p, d);
  const double inv2s2 = 1.0 / (2 * sigma * sigma);
  for (int guard = 0; s.cell >= 0; ++guard) {
    if (s.facet < 0 || guard > 1000000) {
      ++counts->lost;
      return;
    }
    if (s.t >= length) {  // the camera is in this cell
      add(w->outside[s.cell], unit);
      return;
    }
    const std::int64_t cost = std::llround(kUnit * (1 - std::exp(-s.t * s.t * inv2s2)));
    if (cost > 0) add(w->facet[4 * static_cast<std::size_t>(s.cell) + s.facet], cost);
    ++counts->facets;
    const std::int32_t next = m.neighbor[4 * s.cell + s.facet];
    if (next < 0) return;  // out of the hull: the facet's weight ties the cell to outside
    s = NextStep(m, next, m.mirror[4 * s.cell + s.facet], s.t, o, d);
  }
}

}  // namespace

struct DelaunayGraphCut::Points {
  struct Point {
    Vec3d sum = Vec3d::Zero();
    float scale = 0;  // the smallest pixel footprint (depth / focal) it was seen with
    std::int32_t count = 0;
    std::array<std::uint32_t, 3> color{0, 0, 0};
    std::vector<std::int32_t> views;  // frames, ascending
  };
  std::vector<Point> points;
  std::vector<Vec3d> cameras;  // per frame
};

void GraphCutOptions::Check() const {
  if (pixel_stride < 1) throw InvalidArgument("graph cut: pixel_stride must be >= 1");
  if (!(merge_depth >= 0 && merge_depth < 1)) throw InvalidArgument("graph cut: merge_depth must be in [0, 1)");
  if (min_views < 1) throw InvalidArgument("graph cut: min_views must be >= 1");
  if (max_points < 4) throw InvalidArgument("graph cut: max_points must be >= 4");
  if (!(sigma_px > 0)) throw InvalidArgument("graph cut: sigma_px must be > 0");
  if (!(inside_px >= 0)) throw InvalidArgument("graph cut: inside_px must be >= 0");
  if (!(smoothness >= 0)) throw InvalidArgument("graph cut: smoothness must be >= 0");
  if (!(max_edge_px >= 0)) throw InvalidArgument("graph cut: max_edge_px must be >= 0 (0 = no limit)");
}

nlohmann::json ToJson(const GraphCutStats& s) {
  return {{"frames", s.frames},
          {"samples", s.samples},
          {"points", s.points},
          {"confirmed_points", s.confirmed_points},
          {"points_used", s.points_used},
          {"cells", s.cells},
          {"rays", s.rays},
          {"facets_crossed", s.facets_crossed},
          {"lost_rays", s.lost_rays},
          {"inside_cells", s.inside_cells},
          {"cut_facets", s.cut_facets},
          {"back_facets", s.back_facets},
          {"long_facets", s.long_facets},
          {"faces", s.faces},
          {"seconds", {{"points", s.seconds_points}, {"delaunay", s.seconds_delaunay}, {"rays", s.seconds_rays},
                       {"max_flow", s.seconds_max_flow}, {"extract", s.seconds_extract}}}};
}

DelaunayGraphCut::DelaunayGraphCut(const GraphCutOptions& options) : o_(options), points_(std::make_unique<Points>()) {
  o_.Check();
}

DelaunayGraphCut::~DelaunayGraphCut() = default;

void DelaunayGraphCut::AddFrame(const FrameGeometry& g, const DepthMap& depth, const cv::Mat& image) {
  if (depth.width() != g.width() || depth.height() != g.height())
    throw InvalidArgument("graph cut: the depth map is " + std::to_string(depth.width()) + "x" +
                          std::to_string(depth.height()) + " but its camera " + std::to_string(g.width()) + "x" +
                          std::to_string(g.height()));
  const auto t0 = std::chrono::steady_clock::now();
  Points& P = *points_;
  const auto frame = static_cast<std::int32_t>(P.cameras.size());
  P.cameras.push_back(g.center());
  const int stride = o_.pixel_stride, off = stride / 2;
  const int gw = (depth.width() - off + stride - 1) / stride, gh = (depth.height() - off + stride - 1) / stride;
  // The grid cell (one sample each) of every older point seen by this frame
  // close to its depth: the sample joins that point rather than starting one.
  std::vector<std::int32_t> match(static_cast<std::size_t>(gw) * gh, -1);
  if (o_.merge_depth > 0) {
    std::vector<float> best(match.size(), static_cast<float>(o_.merge_depth));
    for (std::size_t i = 0; i < P.points.size(); ++i) {
      const Points::Point& p = P.points[i];
      double u, v;
      const double z = g.Project(p.sum / p.count, &u, &v);
      if (!(z > 0)) continue;
      const long cx = std::lround((u - off) / stride), cy = std::lround((v - off) / stride);
      if (cx < 0 || cy < 0 || cx >= gw || cy >= gh) continue;
      const float zs = depth.at(static_cast<int>(cx) * stride + off, static_cast<int>(cy) * stride + off);
      if (!(zs > 0)) continue;
      const float err = static_cast<float>(std::abs(z - zs) / zs);
      const std::size_t cell = static_cast<std::size_t>(cy) * gw + cx;
      if (err < best[cell]) {
        best[cell] = err;
        match[cell] = static_cast<std::int32_t>(i);
      }
    }
  }
  for (int cy = 0; cy < gh; ++cy)
    for (int cx = 0; cx < gw; ++cx) {
      const int x = cx * stride + off, y = cy * stride + off;
      const float z = depth.at(x, y);
      if (!(z > 0) || !std::isfinite(z)) continue;
      ++stats_.samples;
      const Vec3d X = g.BackProject(x, y, z);
      const double footprint = z / g.focal();
      std::int32_t id = match[static_cast<std::size_t>(cy) * gw + cx];
      if (id < 0) {
        id = static_cast<std::int32_t>(P.points.size());
        P.points.emplace_back();
        P.points.back().scale = static_cast<float>(footprint);
      }
      Points::Point& p = P.points[id];
      p.sum += X;
      ++p.count;
      p.scale = std::min(p.scale, static_cast<float>(footprint));
      const Rgb8 c = ColorAt(image, x, y);
      for (int k = 0; k < 3; ++k) p.color[k] += c[k];
      p.views.push_back(frame);
    }
  ++stats_.frames;
  stats_.points = static_cast<std::int64_t>(P.points.size());
  stats_.seconds_points += Seconds(t0);
}

namespace {

// The triangulation of the points, flattened (vertex i = points[i]).
Mesh3 Tetrahedralise(const std::vector<Vec3d>& points) {
  std::vector<std::pair<Kernel::Point_3, std::uint32_t>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    input.emplace_back(Kernel::Point_3(points[i].x(), points[i].y(), points[i].z()), static_cast<std::uint32_t>(i));
  Delaunay dt(input.begin(), input.end());
  if (dt.dimension() < 3)
    throw GeometryError("graph cut: the " + std::to_string(points.size()) +
                        " points lie on one plane, line or point: there is no tetrahedron to label");
  Mesh3 m;
  m.points = points;
  std::int32_t n = 0;
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) c->info() = dt.is_infinite(c) ? -1 : n++;
  m.vertex.resize(4 * static_cast<std::size_t>(n));
  m.neighbor.resize(m.vertex.size());
  m.mirror.resize(m.vertex.size());
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    const std::size_t base = 4 * static_cast<std::size_t>(c->info());
    for (int k = 0; k < 4; ++k) {
      m.vertex[base + k] = static_cast<std::int32_t>(c->vertex(k)->info());
      const auto nb = c->neighbor(k);
      m.neighbor[base + k] = nb->info();
      m.mirror[base + k] = static_cast<std::int8_t>(nb->index(c));
    }
  }
  // Duplicate input points share one vertex: the others get an empty star.
  m.star_begin.assign(points.size() + 1, 0);
  for (std::int32_t v : m.vertex) ++m.star_begin[v + 1];
  std::partial_sum(m.star_begin.begin(), m.star_begin.end(), m.star_begin.begin());
  m.star.resize(m.vertex.size());
  std::vector<std::int32_t> fill(m.star_begin.begin(), m.star_begin.end() - 1);
  for (std::size_t i = 0; i < m.vertex.size(); ++i) m.star[fill[m.vertex[i]]++] = static_cast<std::int32_t>(i / 4);
  return m;
}

}  // namespace

TriangleMesh DelaunayGraphCut::ExtractSurface() {
  Points& P = *points_;
  auto t0 = std::chrono::steady_clock::now();
  // The budget: a uniform subset, by a hash of the point's index.
  std::vector<std::int32_t> keep;
  for (std::size_t i = 0; i < P.points.size(); ++i)
    if (static_cast<int>(P.points[i].views.size()) >= o_.min_views) keep.push_back(static_cast<std::int32_t>(i));
  stats_.confirmed_points = static_cast<std::int64_t>(keep.size());
  if (static_cast<std::int64_t>(keep.size()) > o_.max_points) {
    auto rank = [](std::int32_t i) { return SplitMix(static_cast<std::uint64_t>(i)); };
    std::nth_element(keep.begin(), keep.begin() + o_.max_points, keep.end(),
                     [&](std::int32_t a, std::int32_t b) { return rank(a) < rank(b); });
    keep.resize(static_cast<std::size_t>(o_.max_points));
    std::sort(keep.begin(), keep.end());
  }
  std::vector<Vec3d> xyz(keep.size());
  for (std::size_t i = 0; i < keep.size(); ++i) xyz[i] = P.points[keep[i]].sum / P.points[keep[i]].count;
  stats_.points_used = static_cast<std::int64_t>(keep.size());
  if (keep.size() < 4)
    throw GeometryError("graph cut: " + std::to_string(keep.size()) +
                        " points from the depth maps: at least 4 are needed for a tetrahedron");
  const Mesh3 m = Tetrahedralise(xyz);
  const std::int32_t cells = m.cells();
  stats_.cells = cells;
  stats_.seconds_delaunay = Seconds(t0);

  t0 = std::chrono::steady_clock::now();
  Weights w(cells);
  const auto n = static_cast<std::int64_t>(keep.size());
  const WalkCounts walked = DeterministicReduce(
      0, n, 1024, WalkCounts{},
      [&](std::int64_t b, std::int64_t e) {
        WalkCounts c;
        for (std::int64_t i = b; i < e; ++i) {
          const Points::Point& p = P.points[keep[i]];
          if (m.star_begin[i] == m.star_begin[i + 1]) continue;  // a duplicate of another point
          const double sigma = o_.sigma_px * p.scale, depth_inside = o_.inside_px * p.scale;
          for (std::int32_t v : p.views)
            WalkRay(m, static_cast<std::int32_t>(i), P.cameras[v], sigma, depth_inside, &w, &c);
        }
        return c;
      },
      [](WalkCounts a, const WalkCounts& b) {
        a.facets += b.facets;
        a.lost += b.lost;
        return a;
      });
  for (std::int32_t i : keep) stats_.rays += static_cast<std::int64_t>(P.points[i].views.size());
  stats_.facets_crossed = walked.facets;
  stats_.lost_rays = walked.lost;
  stats_.seconds_rays = Seconds(t0);

  t0 = std::chrono::steady_clock::now();
  MaxFlow flow;
  flow.Reset(cells);
  const auto smooth = static_cast<std::int64_t>(std::llround(kUnit * o_.smoothness));
  for (std::int32_t c = 0; c < cells; ++c) {
    std::int64_t to_outside = w.outside[c].load();
    for (int k = 0; k < 4; ++k) {
      const std::int32_t nb = m.neighbor[4 * c + k];
      const std::int64_t in = w.facet[4 * static_cast<std::size_t>(c) + k].load() + smooth;
      if (nb < 0) {
        to_outside += in;  // the infinite cell is outside
      } else if (nb > c) {
        const std::int64_t out = w.facet[4 * static_cast<std::size_t>(nb) + m.mirror[4 * c + k]].load() + smooth;
        if (in > 0 || out > 0) flow.AddEdge(nb, c, in, out);
      }
    }
    // Source = outside, sink = inside: `to_outside` is paid when c is inside.
    if (to_outside > 0 || w.inside[c].load() > 0) flow.AddTerminal(c, to_outside, w.inside[c].load());
  }
  flow.Solve();
  std::vector<std::uint8_t> inside(cells);
  for (std::int32_t c = 0; c < cells; ++c) inside[c] = flow.InSinkSet(c) ? 1 : 0;
  stats_.inside_cells = std::count(inside.begin(), inside.end(), 1);
  flow.Reset(0);
  stats_.seconds_max_flow = Seconds(t0);

  t0 = std::chrono::steady_clock::now();
  TriangleMesh mesh;
  std::vector<std::int32_t> out_id(keep.size(), -1);
  auto vertex_id = [&](std::int32_t v) {
    if (out_id[v] < 0) {
      out_id[v] = static_cast<std::int32_t>(mesh.vertices.size());
      mesh.vertices.push_back(xyz[v].cast<float>());
      const Points::Point& p = P.points[keep[v]];
      mesh.colors.push_back(Rgb8(static_cast<std::uint8_t>((p.color[0] + p.count / 2) / p.count),
                                 static_cast<std::uint8_t>((p.color[1] + p.count / 2) / p.count),
                                 static_cast<std::uint8_t>((p.color[2] + p.count / 2) / p.count)));
    }
    return static_cast<std::uint32_t>(out_id[v]);
  };
  for (std::int32_t c = 0; c < cells; ++c) {
    if (!inside[c]) continue;
    for (int k = 0; k < 4; ++k) {
      const std::int32_t nb = m.neighbor[4 * c + k];
      if (nb >= 0 && inside[nb]) continue;
      ++stats_.cut_facets;
      std::array<std::int32_t, 3> f;
      for (int j = 0, i = 0; j < 4; ++j)
        if (j != k) f[i++] = m.vertex[4 * c + j];
      const Vec3d &a = xyz[f[0]], &b = xyz[f[1]], &cc = xyz[f[2]];
      Vec3d normal = (b - a).cross(cc - a);
      if (normal.dot(xyz[m.vertex[4 * c + k]] - a) > 0) {  // point it away from the inside cell
        std::swap(f[1], f[2]);
        normal = -normal;
      }
      if (o_.max_edge_px > 0) {
        const double limit = o_.max_edge_px * std::min({P.points[keep[f[0]]].scale, P.points[keep[f[1]]].scale,
                                                        P.points[keep[f[2]]].scale});
        if ((a - b).norm() > limit || (b - cc).norm() > limit || (cc - a).norm() > limit) {
          ++stats_.long_facets;
          continue;
        }
      }
      if (o_.visible_faces_only) {
        const Vec3d centroid = (a + b + cc) / 3;
        bool seen = false;
        for (std::int32_t v : f) {
          for (std::int32_t view : P.points[keep[v]].views)
            if (normal.dot(P.cameras[view] - centroid) > 0) {
              seen = true;
              break;
            }
          if (seen) break;
        }
        if (!seen) {
          ++stats_.back_facets;
          continue;
        }
      }
      mesh.faces.push_back({vertex_id(f[0]), vertex_id(f[1]), vertex_id(f[2])});
    }
  }
  stats_.faces = static_cast<std::int64_t>(mesh.faces.size());
  stats_.seconds_extract = Seconds(t0);
  *points_ = Points{};
  return mesh;
}

}  // namespace v2m::tessellate
