#include "v2m/tessellate/lift.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

namespace v2m::tessellate {

const char* ToString(TriangleFate fate) {
  switch (fate) {
    case TriangleFate::kKept: return "kept";
    case TriangleFate::kRedundant: return "redundant";
    case TriangleFate::kOccluded: return "occluded";
    case TriangleFate::kUnreliable: return "unreliable";
    case TriangleFate::kUncertain: return "uncertain";
    case TriangleFate::kNotSurface: return "not_surface";
  }
  return "?";
}

void LiftOptions::Check() const {
  if (window < 1 || window > 64) throw InvalidArgument("lift window " + std::to_string(window) + ": expected 1..64");
  if (!(eps > 0)) throw InvalidArgument("lift eps must be > 0");
  if (!(tau_occluded >= 0 && tau_occluded <= 1)) throw InvalidArgument("lift tau_occluded must be in [0, 1]");
  if (!(tau_redundant >= 0 && tau_redundant <= 1)) throw InvalidArgument("lift tau_redundant must be in [0, 1]");
  if (!(plane_tau_occluded >= 0 && plane_tau_occluded <= 1))
    throw InvalidArgument("lift plane_tau_occluded must be in [0, 1]");
  if (!(plane_tau_redundant >= 0 && plane_tau_redundant <= 1))
    throw InvalidArgument("lift plane_tau_redundant must be in [0, 1]");
  if (pixel_stride < 1 || pixel_stride > 64) throw InvalidArgument("lift pixel_stride must be in 1..64");
  if (dominant_planes) planes.Check();
  if (consolidate) consolidation.Check();
}

LiftFuser::LiftFuser(const LiftOptions& options) : o_(options) { o_.Check(); }

std::vector<std::uint8_t> ApplyDominantPlanes(Tessellation& tess, const FrameGeometry& geometry,
                                              const PlaneOptions& options, std::uint64_t seed, int* planes_found,
                                              std::int64_t* moved) {
  std::vector<std::int32_t> index(tess.vertices.size(), -1);
  std::vector<std::int32_t> ids;
  std::vector<Vec3d> points;
  for (const auto& t : tess.triangles) {
    if (!t.surface()) continue;
    for (std::int32_t v : t.v)
      if (index[v] < 0) {
        index[v] = static_cast<std::int32_t>(points.size());
        ids.push_back(v);
        points.push_back(tess.vertices[v].point);
      }
  }
  std::vector<std::uint8_t> in_plane(tess.triangles.size(), 0);
  *planes_found = 0;
  *moved = 0;
  if (points.size() < 4) return in_plane;
  std::vector<float> depths;
  for (std::int32_t v : ids) depths.push_back(tess.vertices[v].depth);
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  const double tolerance = options.tolerance * depths[depths.size() / 2];
  const std::vector<DominantPlane> planes = FindDominantPlanes(points, tolerance, options, seed);
  *planes_found = static_cast<int>(planes.size());
  std::vector<std::int32_t> plane_of(tess.vertices.size(), -1);
  for (std::size_t p = 0; p < planes.size(); ++p)
    for (std::int32_t i : planes[p].inliers) {
      TessVertex& v = tess.vertices[ids[i]];
      const Vec3d ray = geometry.Ray(v.x, v.y);
      const double denom = planes[p].normal.dot(ray);
      if (std::abs(denom) < 1e-9) continue;
      const double d = -(planes[p].normal.dot(geometry.center()) + planes[p].offset) / denom;
      if (!(d > 0)) continue;
      v.depth = static_cast<float>(d);
      UpdateVertexPoint(geometry, &v);
      plane_of[ids[i]] = static_cast<std::int32_t>(p);
      ++*moved;
    }
  for (std::size_t t = 0; t < tess.triangles.size(); ++t) {
    const auto& tri = tess.triangles[t];
    if (!tri.surface()) continue;
    const std::int32_t p = plane_of[tri.v[0]];
    in_plane[t] = p >= 0 && plane_of[tri.v[1]] == p && plane_of[tri.v[2]] == p;
  }
  return in_plane;
}

LiftResult LiftFuser::AddFrame(Tessellation& tess, const FrameGeometry& geometry, std::uint64_t frame_seed) {
  const std::size_t N = tess.triangles.size();
  LiftResult result;
  result.fate.assign(N, TriangleFate::kNotSurface);
  result.counts.assign(N, LiftCounts{});
  result.in_plane.assign(N, 0);
  if (o_.dominant_planes)
    result.in_plane = ApplyDominantPlanes(tess, geometry, o_.planes, o_.planes.seed + frame_seed, &result.planes,
                                          &result.plane_vertices);

  WindowFrame frame{geometry, tess.width, tess.height, tess.LabelImage(), {}, {}, {}};
  frame.planes.resize(N);
  for (std::size_t t = 0; t < N; ++t) frame.planes[t] = tess.InverseDepthPlane(t).cast<float>();

  // Alg. 8.4: per pixel counters, rows in parallel (integer counts: the sums
  // do not depend on the order).
  std::vector<std::atomic<std::int32_t>> area(N), red(N), occ(N), red_p(N), occ_p(N);
  for (std::size_t t = 0; t < N; ++t) area[t] = red[t] = occ[t] = red_p[t] = occ_p[t] = 0;
  const int W = tess.width, H = tess.height, s = o_.pixel_stride;
  const double eps = o_.eps;
  ParallelFor(0, (H + s - 1) / s, [&](std::int64_t r0, std::int64_t r1) {
    for (std::int64_t row = r0; row < r1; ++row) {
      const int y = static_cast<int>(row) * s;
      for (int x = 0; x < W; x += s) {
        const std::int32_t j = frame.labels[static_cast<std::size_t>(y) * W + x];
        if (j < 0 || !tess.triangles[j].surface()) continue;
        const Eigen::Vector3f& pl = frame.planes[j];
        const double inv = pl.x() * x + pl.y() * y + pl.z();
        if (!(inv > 0)) continue;
        const Vec3d X = geometry.BackProject(x, y, 1.0 / inv);
        area[j].fetch_add(1, std::memory_order_relaxed);
        for (const WindowFrame& k : window_) {
          double u, v;
          const double dk = k.geometry.Project(X, &u, &v);
          if (!(dk > 0) || !k.geometry.Inside(u, v)) continue;
          const int ui = static_cast<int>(std::lround(u)), vi = static_cast<int>(std::lround(v));
          const std::int32_t t = k.labels[static_cast<std::size_t>(vi) * k.width + ui];
          if (t < 0 || !k.testable[t]) continue;
          const Eigen::Vector3f& kp = k.planes[t];
          const double kinv = kp.x() * u + kp.y() * v + kp.z();
          if (!(kinv > 0)) continue;
          const double delta = 1.0 / kinv - dk;
          if (std::abs(delta) < eps * dk) {
            red[j].fetch_add(1, std::memory_order_relaxed);
            if (k.in_plane[t]) red_p[j].fetch_add(1, std::memory_order_relaxed);
            break;
          }
          if (delta > eps * dk) {
            occ[j].fetch_add(1, std::memory_order_relaxed);
            if (k.in_plane[t]) occ_p[j].fetch_add(1, std::memory_order_relaxed);
            break;
          }
        }
      }
    }
  }, 4);

  frame.testable.assign(N, 0);
  frame.in_plane = result.in_plane;
  for (std::size_t t = 0; t < N; ++t) {
    if (!tess.triangles[t].surface()) continue;
    LiftCounts& c = result.counts[t];
    c = {area[t].load(), red[t].load(), occ[t].load(), red_p[t].load(), occ_p[t].load()};
    const double a = c.area;
    double tau_occ = o_.tau_occluded, tau_red = o_.tau_redundant;
    if (o_.dominant_planes && o_.plane_preference == PlanePreference::kNew && result.in_plane[t])
      tau_occ = o_.plane_tau_occluded, tau_red = o_.plane_tau_redundant;
    bool occluded = c.occluded > tau_occ * a;
    bool redundant = c.occluded + c.redundant > tau_red * a;
    if (o_.dominant_planes && o_.plane_preference == PlanePreference::kOld) {
      occluded = occluded || c.occluded_on_plane > o_.plane_tau_occluded * a;
      redundant = redundant || c.occluded_on_plane + c.redundant_on_plane > o_.plane_tau_redundant * a;
    }
    TriangleFate fate = TriangleFate::kKept;
    if (a > 0 && occluded) fate = TriangleFate::kOccluded;
    else if (a > 0 && redundant) fate = TriangleFate::kRedundant;
    result.fate[t] = fate;
    frame.testable[t] = fate != TriangleFate::kOccluded;
    if (fate == TriangleFate::kKept) ++result.kept;
    else if (fate == TriangleFate::kRedundant) ++result.redundant;
    else ++result.occluded;
  }

  window_.push_back(std::move(frame));
  while (static_cast<int>(window_.size()) > o_.window) window_.pop_front();
  return result;
}

}  // namespace v2m::tessellate
