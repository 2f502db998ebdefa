#include "v2m/tessellate/delaunay_graph_cut.h"

#include "v2m/core/error.h"
#include "v2m/core/max_flow.h"
#include "v2m/core/parallel.h"
#include "v2m/tessellate/rtdqt.h"
#include "v2m/tessellate/tetrahedra.h"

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

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct Weights {
  explicit Weights(std::int32_t cells) : facet(4 * static_cast<std::size_t>(cells)), outside(cells), inside(cells) {}
  // facet[4c + k]: paid when the cell across facet k is outside and c inside.
  std::vector<std::atomic<std::int64_t>> facet;
  std::vector<std::atomic<std::int64_t>> outside;  // paid when the cell is inside
  std::vector<std::atomic<std::int64_t>> inside;   // paid when the cell is outside
};
constexpr double kUnit = 1000;  // one observation's weight α, as an integer capacity

// A frame's depth at its sample grid (the points' pixels), kept for the
// long faces' test against the depth maps (OverADepthGap).
struct SampleGrid {
  FrameGeometry geometry;
  int stride = 1, offset = 0, width = 0, height = 0;
  std::vector<float> depth;  // width × height, row-major; 0 = no depth
  float At(double u, double v) const {
    const long cx = std::lround((u - offset) / stride), cy = std::lround((v - offset) / stride);
    if (cx < 0 || cy < 0 || cx >= width || cy >= height) return -1;  // off the grid
    return depth[static_cast<std::size_t>(cy) * width + cx];
  }
};

struct WalkCounts {
  std::int64_t facets = 0, lost = 0;
};

// One observation: point p seen from camera centre `camera`.
void WalkRay(const Tetrahedra& m, std::int32_t p, const Vec3d& camera, double sigma, double depth_inside, Weights* w,
             WalkCounts* counts) {
  Vec3d d = camera - m.points[p];
  const double length = d.norm();
  if (!(length > 0)) return;
  d /= length;
  auto add = [](std::atomic<std::int64_t>& a, std::int64_t v) { a.fetch_add(v, std::memory_order_relaxed); };
  const std::int64_t unit = static_cast<std::int64_t>(kUnit);
  RayWalk front, behind;
  RayWalk::Start(m, p, d, &front, &behind);
  // Behind the point, up to `depth_inside`: inside.
  for (int guard = 0; !behind.outside() && guard < 10000; ++guard) {
    add(w->inside[behind.cell()], unit);
    if (behind.exit_t() >= depth_inside || !behind.Advance()) break;
  }
  // In front: free space up to the camera. Beyond 3.9 σ the weight rounds to
  // a whole α (exp(−7.6) < 0.0005): no exp there.
  const double inv2s2 = 1.0 / (2 * sigma * sigma), full = 7.7 / inv2s2;
  for (int guard = 0; !front.outside(); ++guard) {
    if (guard > 1000000) {
      ++counts->lost;
      return;
    }
    const double t = front.exit_t();
    if (t >= length) {  // the camera is in this cell
      add(w->outside[front.cell()], unit);
      return;
    }
    const double t2 = t * t;
    const std::int64_t cost = t2 >= full ? unit : std::llround(kUnit * (1 - std::exp(-t2 * inv2s2)));
    if (cost > 0) add(w->facet[4 * static_cast<std::size_t>(front.cell()) + front.exit_facet()], cost);
    ++counts->facets;
    if (!front.Advance()) break;  // out of the hull: the facet's weight ties the cell to outside
  }
  if (front.lost()) ++counts->lost;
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
  std::vector<SampleGrid> grids;  // per frame, with keep_gap_faces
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
  if (!(min_view_cos >= 0 && min_view_cos < 1)) throw InvalidArgument("graph cut: min_view_cos must be in [0, 1)");
  if (!(grazing_edge_px >= 0)) throw InvalidArgument("graph cut: grazing_edge_px must be >= 0");
  if (border_px < 0) throw InvalidArgument("graph cut: border_px must be >= 0");
  if (!(seen_through >= 0 && seen_through < 1)) throw InvalidArgument("graph cut: seen_through must be in [0, 1)");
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
          {"grazing_facets", s.grazing_facets},
          {"misoriented_facets", s.misoriented_facets},
          {"gap_facets", s.gap_facets},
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
  if (o_.keep_gap_faces) {  // the depth at the samples' pixels (border ones too: they are measurements)
    SampleGrid grid{g, stride, off, gw, gh, std::vector<float>(static_cast<std::size_t>(gw) * gh, 0.f)};
    for (int cy = 0; cy < gh; ++cy)
      for (int cx = 0; cx < gw; ++cx) {
        const float z = depth.at(cx * stride + off, cy * stride + off);
        if (z > 0 && std::isfinite(z)) grid.depth[static_cast<std::size_t>(cy) * gw + cx] = z;
      }
    P.grids.push_back(std::move(grid));
  }
  for (int cy = 0; cy < gh; ++cy)
    for (int cx = 0; cx < gw; ++cx) {
      const int x = cx * stride + off, y = cy * stride + off;
      if (x < o_.border_px || y < o_.border_px || x >= depth.width() - o_.border_px ||
          y >= depth.height() - o_.border_px)
        continue;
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

// Whether the triangle (unit normal n, centroid x) is seen from its front at
// an angle to n with a cosine above min_cos: by a camera of one of its
// vertices or, with `each`, by one camera of each vertex — a triangle whose
// corners were seen only from elsewhere is a guess between points seen from
// different places (the tent from a roof edge to the ground behind the
// building). The vertices' camera lists are not complete (a frame's sample
// joins one point only), so no single camera need have seen all three.
bool SeenFromTheFront(const Vec3d& n, const Vec3d& x, const std::array<const std::vector<std::int32_t>*, 3>& views,
                      const std::vector<Vec3d>& cameras, double min_cos, bool each) {
  for (int k = 0; k < 3; ++k) {
    bool seen = false;
    for (std::int32_t view : *views[k]) {
      const Vec3d to = cameras[view] - x;
      if (n.dot(to) > min_cos * to.norm()) {
        seen = true;
        break;
      }
    }
    if (seen && !each) return true;
    if (!seen && each) return false;
  }
  return each;
}

// Whether the triangle (unit normal n, centroid x) lies over a gap of the
// depth maps: a frame that faces it at a cosine above min_cos has no depth at
// x's pixel, and none that does measured a depth beyond x by more than
// `seen_through` (relative) — that frame saw through the triangle. A depth
// nearer than x says nothing (the triangle may be hidden from that frame).
bool OverADepthGap(const Vec3d& n, const Vec3d& x, const std::vector<SampleGrid>& grids, double min_cos,
                   double seen_through) {
  bool gap = false;
  for (const SampleGrid& grid : grids) {
    const Vec3d to = grid.geometry.center() - x;
    if (!(n.dot(to) > min_cos * to.norm())) continue;
    double u, v;
    const double z = grid.geometry.Project(x, &u, &v);
    if (!(z > 0) || !grid.geometry.Inside(u, v)) continue;
    const float measured = grid.At(u, v);
    if (measured < 0) continue;  // between the last grid sample and the border
    if (measured > z * (1 + seen_through)) return false;
    gap = gap || measured == 0;
  }
  return gap;
}

}  // namespace

std::int64_t DropMisorientedPairs(std::vector<TriangleMesh::Face>* faces) {
  std::int64_t dropped = 0;
  for (;;) {
    std::vector<std::pair<std::uint64_t, std::int64_t>> edges;  // (edge key, face · 2 + direction)
    edges.reserve(3 * faces->size());
    for (std::size_t f = 0; f < faces->size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = (*faces)[f][k], b = (*faces)[f][(k + 1) % 3];
        const std::uint64_t key = static_cast<std::uint64_t>(std::min(a, b)) << 32 | std::max(a, b);
        edges.emplace_back(key, static_cast<std::int64_t>(2 * f + (a < b)));
      }
    std::sort(edges.begin(), edges.end());
    std::vector<std::uint8_t> drop(faces->size(), 0);
    bool any = false;
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i + 1;
      while (j < edges.size() && edges[j].first == edges[i].first) ++j;
      if (j - i == 2 && (edges[i].second & 1) == (edges[i + 1].second & 1)) {
        drop[edges[i].second >> 1] = drop[edges[i + 1].second >> 1] = 1;
        any = true;
      }
      i = j;
    }
    if (!any) return dropped;
    std::size_t kept = 0;
    for (std::size_t f = 0; f < faces->size(); ++f)
      if (!drop[f]) (*faces)[kept++] = (*faces)[f];
    dropped += static_cast<std::int64_t>(faces->size() - kept);
    faces->resize(kept);
  }
}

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
  const Tetrahedra m = Tetrahedralise(xyz);
  const std::int32_t cells = m.size();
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
      const std::int32_t nb = m.neighbor(c, k);
      const std::int64_t in = w.facet[4 * static_cast<std::size_t>(c) + k].load() + smooth;
      if (nb < 0) {
        to_outside += in;  // the infinite cell is outside
      } else if (nb > c) {
        const std::int64_t out = w.facet[4 * static_cast<std::size_t>(nb) + m.mirror(c, k)].load() + smooth;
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
  std::vector<TriangleMesh::Face> faces;  // in the triangulation's vertex ids
  for (std::int32_t c = 0; c < cells; ++c) {
    if (!inside[c]) continue;
    for (int k = 0; k < 4; ++k) {
      const std::int32_t nb = m.neighbor(c, k);
      if (nb >= 0 && inside[nb]) continue;
      ++stats_.cut_facets;
      std::array<std::int32_t, 3> f;
      for (int j = 0, i = 0; j < 4; ++j)
        if (j != k) f[i++] = m.cells[c].vertex[j];
      const Vec3d &a = xyz[f[0]], &b = xyz[f[1]], &cc = xyz[f[2]];
      Vec3d normal = (b - a).cross(cc - a);
      if (normal.dot(xyz[m.cells[c].vertex[k]] - a) > 0) {  // point it away from the inside cell
        std::swap(f[1], f[2]);
        normal = -normal;
      }
      // The longest edge, in footprints of the finest vertex.
      const double footprint =
          std::min({P.points[keep[f[0]]].scale, P.points[keep[f[1]]].scale, P.points[keep[f[2]]].scale});
      const double edge_px = std::max({(a - b).norm(), (b - cc).norm(), (cc - a).norm()}) / footprint;
      const Vec3d centroid = (a + b + cc) / 3, n = normal.normalized();
      if (o_.max_edge_px > 0 && edge_px > o_.max_edge_px) {
        if (!o_.keep_gap_faces || !OverADepthGap(n, centroid, P.grids, o_.min_view_cos, o_.seen_through)) {
          ++stats_.long_facets;
          continue;
        }
        ++stats_.gap_facets;
      }
      if (o_.visible_faces_only) {
        const std::array<const std::vector<std::int32_t>*, 3> views = {
            &P.points[keep[f[0]]].views, &P.points[keep[f[1]]].views, &P.points[keep[f[2]]].views};
        if (!SeenFromTheFront(n, centroid, views, P.cameras, 0.0, false)) {
          ++stats_.back_facets;
          continue;
        }
        if (o_.min_view_cos > 0 && edge_px > o_.grazing_edge_px &&
            !SeenFromTheFront(n, centroid, views, P.cameras, o_.min_view_cos, true)) {
          ++stats_.grazing_facets;
          continue;
        }
      }
      faces.push_back({static_cast<std::uint32_t>(f[0]), static_cast<std::uint32_t>(f[1]),
                       static_cast<std::uint32_t>(f[2])});
    }
  }
  stats_.misoriented_facets = DropMisorientedPairs(&faces);
  for (const auto& f : faces) {
    const auto a = vertex_id(static_cast<std::int32_t>(f[0])), b = vertex_id(static_cast<std::int32_t>(f[1]));
    mesh.faces.push_back({a, b, vertex_id(static_cast<std::int32_t>(f[2]))});
  }
  stats_.faces = static_cast<std::int64_t>(mesh.faces.size());
  stats_.seconds_extract = Seconds(t0);
  *points_ = Points{};
  return mesh;
}

}  // namespace v2m::tessellate
