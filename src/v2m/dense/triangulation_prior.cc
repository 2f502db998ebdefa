#include "v2m/dense/triangulation_prior.h"

#include "v2m/core/error.h"
#include "v2m/dense/banded_volume.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace v2m::dense {

void PriorOptions::Check() const {
  if (!(amplitude >= 0) || !std::isfinite(amplitude)) throw InvalidArgument("prior: amplitude A must be ≥ 0");
  if (!(sigma >= 0)) throw InvalidArgument("prior: sigma must be ≥ 0 (inf allowed)");
  if (!(j0 > 0) || !std::isfinite(j0)) throw InvalidArgument("prior: j0 must be > 0");
  if (!(gamma >= 0 && gamma <= 1)) throw InvalidArgument("prior: gamma must be in [0, 1]");
  if (!(r_local > 0 && r_local <= 1)) throw InvalidArgument("prior: r_local must be in (0, 1]");
  if (histogram_bins < 1 || histogram_bins > 256) throw InvalidArgument("prior: histogram_bins must be in [1, 256]");
}

double Triangulation::Area(int t) const {
  const Vec2d &a = vertices[triangles[t][0]], &b = vertices[triangles[t][1]], &c = vertices[triangles[t][2]];
  return 0.5 * std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
}

namespace {

double Cross(const Vec2d& a, const Vec2d& b, const Vec2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

// Barycentric coordinates of p in triangle (a, b, c).
Vec3d Barycentric(const Vec2d& a, const Vec2d& b, const Vec2d& c, const Vec2d& p) {
  const double area = Cross(a, b, c);
  return Vec3d(Cross(b, c, p), Cross(c, a, p), Cross(a, b, p)) / area;
}

double Interpolate(const Vec3d& w, double da, double db, double dc, bool inverse_depth) {
  if (!inverse_depth) return w[0] * da + w[1] * db + w[2] * dc;
  const double inv = w[0] / da + w[1] / db + w[2] / dc;
  return inv > 0 ? 1 / inv : 0;
}

// Top-left rule for edge a→b of a counter-clockwise (positive Cross) triangle:
// a pixel exactly on the edge belongs to it iff the edge is a "top or left"
// one; the neighbour traverses the edge the other way and excludes it.
bool OwnsEdge(const Vec2d& a, const Vec2d& b) {
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  return dy < 0 || (dy == 0 && dx > 0);
}

}  // namespace

double Triangulation::PlaneDepth(int t, const Vec2d& p, bool inverse_depth) const {
  const auto& tr = triangles[t];
  const Vec3d w = Barycentric(vertices[tr[0]], vertices[tr[1]], vertices[tr[2]], p);
  return Interpolate(w, depths[tr[0]], depths[tr[1]], depths[tr[2]], inverse_depth);
}

Triangulation TriangulateInImage(const std::vector<Vec2d>& points, const std::vector<double>& depths, int width,
                                 int height, bool inverse_depth) {
  if (points.size() != depths.size()) throw InvalidArgument("triangulation: points and depths differ in count");
  if (width < 1 || height < 1) throw InvalidArgument("triangulation: empty image");
  Triangulation tri;
  tri.width = width, tri.height = height;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  tri.label.assign(n, -1);
  tri.depth.assign(n, 0.f);
  tri.vertex_distance.assign(n, std::numeric_limits<float>::infinity());
  // Distinct vertices (half-pixel cells), in input order.
  std::map<std::pair<long, long>, int> cells;
  std::map<std::pair<float, float>, int> index_of;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2d& p = points[i];
    if (!(depths[i] > 0) || !(p.x() >= 0 && p.y() >= 0 && p.x() <= width - 1 && p.y() <= height - 1)) continue;
    const auto cell = std::make_pair(std::lround(2 * p.x()), std::lround(2 * p.y()));
    if (!cells.emplace(cell, 0).second) continue;
    const auto key = std::make_pair(static_cast<float>(p.x()), static_cast<float>(p.y()));
    if (!index_of.emplace(key, static_cast<int>(tri.vertices.size())).second) continue;
    tri.vertices.emplace_back(key.first, key.second);
    tri.depths.push_back(depths[i]);
  }
  if (tri.vertices.size() < 3) return tri;
  // A generous rectangle puts Subdiv2D's virtual outer vertices far away, so
  // that nearly collinear hull points keep their hull edges (with a tight
  // rectangle, slivers along the hull went to the virtual vertices).
  const int margin = 20 * std::max(width, height);
  cv::Subdiv2D subdiv(cv::Rect(-margin, -margin, width + 2 * margin, height + 2 * margin));
  for (const Vec2d& v : tri.vertices) subdiv.insert(cv::Point2f(static_cast<float>(v.x()), static_cast<float>(v.y())));
  std::vector<cv::Vec6f> list;
  subdiv.getTriangleList(list);
  for (const cv::Vec6f& t : list) {
    std::array<int, 3> ids;
    bool real = true;
    for (int c = 0; c < 3 && real; ++c) {
      const auto it = index_of.find({t[2 * c], t[2 * c + 1]});
      real = it != index_of.end();
      if (real) ids[c] = it->second;
    }
    if (!real) continue;  // touches one of Subdiv2D's virtual outer vertices
    if (Cross(tri.vertices[ids[0]], tri.vertices[ids[1]], tri.vertices[ids[2]]) < 0) std::swap(ids[1], ids[2]);
    if (Cross(tri.vertices[ids[0]], tri.vertices[ids[1]], tri.vertices[ids[2]]) <= 1e-9) continue;  // degenerate
    tri.triangles.push_back(ids);
  }
  // Deterministic order whatever Subdiv2D's internal order.
  std::sort(tri.triangles.begin(), tri.triangles.end());
  std::vector<std::int32_t> edge_claim(n, -1);
  for (int t = 0; t < static_cast<int>(tri.triangles.size()); ++t) {
    const auto& ids = tri.triangles[t];
    const Vec2d &a = tri.vertices[ids[0]], &b = tri.vertices[ids[1]], &c = tri.vertices[ids[2]];
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(width - 1, static_cast<int>(std::floor(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(height - 1, static_cast<int>(std::floor(std::max({a.y(), b.y(), c.y()}))));
    const bool own_ab = OwnsEdge(a, b), own_bc = OwnsEdge(b, c), own_ca = OwnsEdge(c, a);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Vec2d p(x, y);
        const double wab = Cross(a, b, p), wbc = Cross(b, c, p), wca = Cross(c, a, p);
        if (wab < 0 || wbc < 0 || wca < 0) continue;
        const std::size_t i = static_cast<std::size_t>(y) * width + x;
        if ((wab == 0 && !own_ab) || (wbc == 0 && !own_bc) || (wca == 0 && !own_ca)) {
          // On an edge this triangle does not own: the neighbour takes it —
          // unless the edge is on the hull, where no neighbour exists.
          if (edge_claim[i] < 0) edge_claim[i] = t;
          continue;
        }
        if (tri.label[i] < 0) tri.label[i] = t;  // first claim wins (vertex pixels)
      }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (tri.label[i] < 0) tri.label[i] = edge_claim[i];
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      const int t = tri.label[i];
      if (t < 0) continue;
      const auto& ids = tri.triangles[t];
      const Vec2d &a = tri.vertices[ids[0]], &b = tri.vertices[ids[1]], &c = tri.vertices[ids[2]], p(x, y);
      const Vec3d w = Barycentric(a, b, c, p);
      tri.depth[i] = static_cast<float>(Interpolate(w, tri.depths[ids[0]], tri.depths[ids[1]], tri.depths[ids[2]], inverse_depth));
      tri.vertex_distance[i] = static_cast<float>(std::min({(p - a).norm(), (p - b).norm(), (p - c).norm()}));
    }
  return tri;
}

double PriorTerm(const PriorOptions& o, double vertex_distance, double label, double prior_label) {
  double a = o.amplitude;
  if (o.sigma == 0) a = vertex_distance < 1 ? a : 0;
  else if (std::isfinite(o.sigma)) a *= std::exp(-vertex_distance / o.sigma);
  return a * (-1 + std::min(std::abs(label - prior_label) / o.j0, 1.0));
}

namespace {

// cost(x, y, j): the stored cost of label j, or nullptr when not stored.
// Rows y0 … y1 − 1.
template <typename Cost>
void AddPrior(const Triangulation& tri, const PriorOptions& options, const InverseDepthLabels& labels, int y0, int y1,
              Cost cost) {
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < tri.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * tri.width + x;
      if (tri.label[i] < 0 || !(tri.depth[i] > 0)) continue;
      const double jt = labels.Label(tri.depth[i]);
      const int j0 = std::max(0, static_cast<int>(std::ceil(jt - options.j0)));
      const int j1 = std::min(labels.S(), static_cast<int>(std::floor(jt + options.j0)));
      for (int j = j0; j <= j1; ++j) {
        std::uint16_t* c = cost(x, y, j);
        if (!c || *c >= kMaxCost) continue;
        const long v = *c + std::lround(PriorTerm(options, tri.vertex_distance[i], j, jt));
        *c = static_cast<std::uint16_t>(std::clamp<long>(v, 0, kMaxCost - 1));
      }
    }
}

}  // namespace

void AddPriorTerm(const Triangulation& tri, const PriorOptions& options, const InverseDepthLabels& labels,
                  CostVolume& volume) {
  options.Check();
  if (tri.triangles.empty() || options.amplitude == 0) return;
  if (volume.width() != tri.width || volume.height() != tri.height)
    throw InvalidArgument("prior: volume and triangulation differ in size");
  AddPrior(tri, options, labels, 0, tri.height, [&](int x, int y, int j) { return volume.pixel(x, y) + j; });
}

void AddPriorTermRows(const Triangulation& tri, const PriorOptions& options, const InverseDepthLabels& labels, int y0,
                      int y1, CostVolume& rows) {
  options.Check();
  if (tri.triangles.empty() || options.amplitude == 0) return;
  if (rows.width() != tri.width || y0 < 0 || y1 > tri.height || rows.height() < y1 - y0)
    throw InvalidArgument("prior: band and triangulation differ in size");
  AddPrior(tri, options, labels, y0, y1, [&](int x, int y, int j) { return rows.pixel(x, y - y0) + j; });
}

void AddPriorTerm(const Triangulation& tri, const PriorOptions& options, const InverseDepthLabels& labels,
                  BandedCostVolume& volume) {
  options.Check();
  if (tri.triangles.empty() || options.amplitude == 0) return;
  if (volume.width() != tri.width || volume.height() != tri.height)
    throw InvalidArgument("prior: volume and triangulation differ in size");
  AddPrior(tri, options, labels, 0, tri.height,
           [&](int x, int y, int j) { return volume.stored(x, y, j) ? &volume.cost(x, y, j) : nullptr; });
}

namespace {

// Normalised per-channel histograms of every triangle's pixels (4.16).
std::vector<std::vector<float>> TriangleHistograms(const Triangulation& tri, const cv::Mat& colour, int bins) {
  std::vector<std::vector<float>> h(tri.triangles.size(), std::vector<float>(3 * bins, 0.f));
  std::vector<int> count(tri.triangles.size(), 0);
  for (int y = 0; y < tri.height; ++y)
    for (int x = 0; x < tri.width; ++x) {
      const int t = tri.Triangle(x, y);
      if (t < 0) continue;
      const cv::Vec3b p = colour.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) h[t][c * bins + p[c] * bins / 256] += 1;
      ++count[t];
    }
  for (std::size_t t = 0; t < h.size(); ++t)
    if (count[t])
      for (float& v : h[t]) v /= count[t];
  return h;
}

}  // namespace

ConsistencyResult ApplyTriangleConsistency(const Triangulation& tri, const PriorOptions& options,
                                           const std::vector<std::int16_t>& labels, const CostVolume* data,
                                           const InverseDepthLabels& depth_labels, const cv::Mat& colour,
                                           std::vector<float>& depth) {
  options.Check();
  ConsistencyResult result;
  const std::size_t T = tri.triangles.size();
  result.consistent.assign(T, 0);
  if (T == 0) return result;
  std::vector<long long> pixels(T, 0), good(T, 0);
  const int S = depth_labels.S();
  for (int y = 0; y < tri.height; ++y)
    for (int x = 0; x < tri.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * tri.width + x;
      const int t = tri.label[i];
      if (t < 0) continue;
      ++pixels[t];
      const int j = labels[i];
      if (j < 0 || !(tri.depth[i] > 0)) continue;
      const double jt = depth_labels.Label(tri.depth[i]);
      const int f = static_cast<int>(std::floor(jt));
      if (f < 0 || f > S) continue;
      if (!data) {
        good[t] += j == f || j == f + 1;
        continue;
      }
      // Local ratio test r(x) (4.15) on the data costs alone.
      auto cost = [&](int l) {
        return data->at(x, y, l) - PriorTerm(options, tri.vertex_distance[i], l, jt);
      };
      const double c0 = cost(j);
      const double cf = f + 1 <= S ? std::min(cost(f), cost(f + 1)) : cost(f);
      const double r = cf > 0 ? c0 / cf : (c0 <= 0 ? 1.0 : 0.0);
      good[t] += r > options.r_local;
    }
  for (std::size_t t = 0; t < T; ++t) {
    result.consistent[t] = pixels[t] > 0 && static_cast<double>(good[t]) / pixels[t] > options.gamma;
    result.consistent_triangles += result.consistent[t];
  }
  // Colour correction: inconsistent triangles borrow a similar consistent neighbour's plane.
  std::vector<int> plane_of(T, -1);
  if (options.colour_correction && !colour.empty() && colour.type() == CV_8UC3) {
    const auto hist = TriangleHistograms(tri, colour, options.histogram_bins);
    std::vector<std::vector<int>> of_vertex(tri.vertices.size());
    for (std::size_t t = 0; t < T; ++t)
      for (int v : tri.triangles[t]) of_vertex[v].push_back(static_cast<int>(t));
    for (std::size_t t1 = 0; t1 < T; ++t1) {
      if (result.consistent[t1]) continue;
      double best = std::numeric_limits<double>::infinity();
      int best_t = -1;
      for (int v : tri.triangles[t1])
        for (int t2 : of_vertex[v]) {
          if (!result.consistent[t2] || tri.Area(t2) <= options.correction_min_area) continue;
          double dst = 0;
          for (int b = 0; b < 3 * options.histogram_bins; ++b) dst += std::abs(hist[t1][b] - hist[t2][b]);
          dst /= 3;
          if (dst < best || (dst == best && t2 < best_t)) best = dst, best_t = t2;
        }
      if (best_t >= 0 && best < options.correction_max_distance) plane_of[t1] = best_t, ++result.corrected_triangles;
    }
  }
  for (int y = 0; y < tri.height; ++y)
    for (int x = 0; x < tri.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * tri.width + x;
      const int t = tri.label[i];
      if (t < 0) continue;
      if (result.consistent[t]) {
        if (options.snap) depth[i] = tri.depth[i], ++result.snapped_pixels;
      }
      else if (plane_of[t] >= 0) {
        const double d = tri.PlaneDepth(plane_of[t], Vec2d(x, y), options.inverse_depth);
        if (d >= depth_labels.d_min() && d <= depth_labels.d_max()) depth[i] = static_cast<float>(d);
      }
    }
  return result;
}

}  // namespace v2m::dense
