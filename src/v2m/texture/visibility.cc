#include "v2m/texture/visibility.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"
#include "v2m/core/progress.h"
#include "v2m/texture/image_sampling.h"
#include "v2m/texture/subdivision.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>

namespace v2m::texture {

namespace {

// Per-view constants of the tests.
struct ViewGeom {
  Mat3d R;
  Vec3d t, C;
  Vec3f Cf;
  const Intrinsics* k = nullptr;
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;  // frustum in normalised (undistorted) coordinates
  const cv::Mat* image = nullptr;
  const DepthMap* depth = nullptr;
  double dsx = 1, dsy = 1;  // depth map pixels per image pixel
};

// Normalised-coordinate bounds of the image (shrunk by `margin` pixels),
// from border samples unprojected through the distortion; slightly widened
// so that the plane test never rejects what the projection would accept.
void FrustumBounds(const Intrinsics& k, double margin, ViewGeom* g) {
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  auto add = [&](double u, double v) {
    Vec3d ray;
    try {
      ray = k.Unproject(Vec2d(u, v));
    } catch (const Error&) {
      return;
    }
    x_lo = std::min(x_lo, ray.x());
    x_hi = std::max(x_hi, ray.x());
    y_lo = std::min(y_lo, ray.y());
    y_hi = std::max(y_hi, ray.y());
  };
  const double u0 = margin, u1 = k.width - 1 - margin, v0 = margin, v1 = k.height - 1 - margin;
  constexpr int kSamples = 32;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = static_cast<double>(i) / kSamples;
    add(u0 + s * (u1 - u0), v0);
    add(u0 + s * (u1 - u0), v1);
    add(u0, v0 + s * (v1 - v0));
    add(u1, v0 + s * (v1 - v0));
  }
  if (!(x_lo < x_hi) || !(y_lo < y_hi)) {  // unprojection failed everywhere: pinhole bounds
    x_lo = (u0 - k.cx) / k.fx;
    x_hi = (u1 - k.cx) / k.fx;
    y_lo = (v0 - k.cy) / k.fy;
    y_hi = (v1 - k.cy) / k.fy;
  }
  const double wx = 1e-3 * (x_hi - x_lo), wy = 1e-3 * (y_hi - y_lo);
  g->x_lo = x_lo - wx;
  g->x_hi = x_hi + wx;
  g->y_lo = y_lo - wy;
  g->y_hi = y_hi + wy;
}

// Signed distances of a camera-frame point to the five frustum planes
// (>= 0 inside): near, left, right, top, bottom.
std::array<double, 5> PlaneValues(const ViewGeom& g, double z_near, const Vec3d& p) {
  return {p.z() - z_near, p.x() - g.x_lo * p.z(), g.x_hi * p.z() - p.x(), p.y() - g.y_lo * p.z(),
          g.y_hi * p.z() - p.y()};
}

unsigned OutCode(const std::array<double, 5>& d) {
  unsigned code = 0;
  for (int i = 0; i < 5; ++i)
    if (d[i] < 0) code |= 1u << i;
  return code;
}

// Sutherland–Hodgman clipping of a convex polygon (camera frame) by the frustum.
int ClipToFrustum(const ViewGeom& g, double z_near, const std::array<Vec3d, 3>& tri, std::array<Vec3d, 9>* out) {
  std::array<Vec3d, 9> a, b;
  int n = 3;
  for (int i = 0; i < 3; ++i) a[i] = tri[i];
  for (int plane = 0; plane < 5; ++plane) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3d& p = a[i];
      const Vec3d& q = a[(i + 1) % n];
      const double dp = PlaneValues(g, z_near, p)[plane], dq = PlaneValues(g, z_near, q)[plane];
      if (dp >= 0) b[m++] = p;
      if ((dp >= 0) != (dq >= 0)) {
        const double s = dp / (dp - dq);
        b[m++] = p + s * (q - p);
      }
      if (m >= 8) break;
    }
    n = m;
    if (n < 3) return 0;
    a = b;
  }
  *out = a;
  return n;
}

double Area2d(const Vec2d* p, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2d& a = p[i];
    const Vec2d& b = p[(i + 1) % n];
    s += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * std::abs(s);
}

// Pinhole projection without distortion (areas and extents of clipped parts).
Vec2d Pinhole(const Intrinsics& k, const Vec3d& p) {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  return {k.fx * x + k.skew * y + k.cx, k.fy * y + k.cy};
}

float DepthAt(const ViewGeom& g, const Vec2d& pixel) {
  const DepthMap& d = *g.depth;
  const int x = static_cast<int>(std::lround((pixel.x() + 0.5) * g.dsx - 0.5));
  const int y = static_cast<int>(std::lround((pixel.y() + 0.5) * g.dsy - 0.5));
  if (x < 0 || y < 0 || x >= d.width() || y >= d.height()) return 0;
  return d.at(x, y);
}

// The dissertation's depth test, min over the centroid and the vertices
// (all of them with depth_strict):
//   |D(P X_i) − d(X_i)| < 2·eps·D(P G).
// Samples where the depth map has no depth (0: filtered as unreliable, or
// no texture to match) are left out, and D(P G) is then the sample's own
// depth. A face with no depth under any sample gets no evidence from the
// map: the occlusion rays decide alone (`unknown` is set). Rejecting it
// instead dropped 3.6 % of the temple's object pixels to the fill (its
// depth maps are valid on 85–95 % of the object).
bool DepthTestPasses(const ViewGeom& g, const Vec3d& centroid_cam, const std::array<Vec3d, 3>& cam,
                     const std::array<Vec2d, 3>& px, const VisibilityOptions& o, bool* unknown) {
  const float dg = DepthAt(g, g.k->Project(centroid_cam));
  std::array<double, 4> measured{dg, DepthAt(g, px[0]), DepthAt(g, px[1]), DepthAt(g, px[2])};
  const std::array<double, 4> model{centroid_cam.z(), cam[0].z(), cam[1].z(), cam[2].z()};
  int valid = 0;
  bool any = false, all = true;
  for (int i = 0; i < 4; ++i) {
    if (!(measured[i] > 0)) continue;
    ++valid;
    const double reference = dg > 0 ? dg : measured[i];
    const bool pass = std::abs(measured[i] - model[i]) < 2 * o.depth_eps * reference;
    any = any || pass;
    all = all && pass;
  }
  *unknown = valid == 0;
  if (valid == 0) return true;
  return o.depth_strict ? all : any;
}

double Median(std::vector<double>& v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) {
    const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
    m = 0.5 * (m + lo);
  }
  return m;
}

}  // namespace

struct FaceViewTester::Impl {
  std::vector<ViewGeom> views;
  const RayCaster* caster = nullptr;
  VisibilityOptions options;
  double z_near = 1e-6;
};

FaceViewTester::FaceViewTester(const std::vector<TextureView>& views, const RayCaster& caster,
                               const VisibilityOptions& options, double scene_scale)
    : impl_(new Impl) {
  impl_->caster = &caster;
  impl_->options = options;
  impl_->z_near = 1e-6 * std::max(scene_scale, 1e-9);
  impl_->views.resize(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    const TextureView& v = views[i];
    ViewGeom& g = impl_->views[i];
    g.R = v.camera.pose.R;
    g.t = v.camera.pose.t;
    g.C = v.camera.pose.Center();
    g.Cf = g.C.cast<float>();
    g.k = &v.camera.intrinsics;
    FrustumBounds(v.camera.intrinsics, options.image_margin_px, &g);
    g.image = &v.image;
    if (!v.depth.empty()) {
      g.depth = &v.depth;
      g.dsx = static_cast<double>(v.depth.width()) / v.camera.intrinsics.width;
      g.dsy = static_cast<double>(v.depth.height()) / v.camera.intrinsics.height;
    }
  }
}

FaceViewTester::~FaceViewTester() { delete impl_; }

namespace {

enum class Kind : std::uint8_t { kWhole, kPartial };

struct Record {
  std::uint32_t view;
  Kind kind;
  bool depth_ok;
  bool depth_unknown;  // the depth map has no depth under the face's samples
  bool grazing;        // whole view at fallback_min_cos <= cos < min_cos_angle
  std::uint32_t ray_begin, ray_end;
  float area_px, c1, resolution, extent_px;
};

struct Scratch {
  std::vector<Record> records;
  std::vector<Ray> rays;
  std::vector<Vec3d> points;
  std::vector<std::uint8_t> occluded;
  std::vector<std::uint32_t> visible;  // per record: its rays that nothing occludes
  std::vector<Vec3f> colors;
  std::vector<double> tmp;
};

thread_local Scratch tls_scratch;

// Lattice points of triangle (a, b, c) with n subdivisions per edge, pulled
// towards the centroid by `shrink` (relative), plus the centroid.
void Lattice(const Vec3d& a, const Vec3d& b, const Vec3d& c, int n, double shrink, std::vector<Vec3d>* out) {
  const Vec3d g = (a + b + c) / 3.0;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n - i; ++j) {
      const double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n;
      const Vec3d p = (1 - u - v) * a + u * b + v * c;
      out->push_back(g + (1 - shrink) * (p - g));
    }
  if (n % 3 != 0) out->push_back(g);
}

}  // namespace

void FaceViewTester::Test(const Vec3d& a, const Vec3d& b, const Vec3d& c, double resolution_ratio,
                          Result* result) const {
  const Impl& m = *impl_;
  const VisibilityOptions& o = m.options;
  Scratch& s = tls_scratch;
  s.records.clear();
  s.rays.clear();
  s.points.clear();
  Result& r = *result;
  r.candidates.clear();
  r.partly_seen = false;
  r.max_partial_extent_px = 0;
  r.sharper_partial_extent_px = 0;
  r.rays = r.rejected_occluded = r.rejected_depth = r.rejected_photo = r.rejected_capped = 0;
  r.without_depth = r.rejected_unconfirmed = r.grazing = 0;

  const Vec3d cross = (b - a).cross(c - a);
  const double area2 = cross.norm();
  const double scale2 = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
  if (!(area2 > 1e-12 * scale2) || !std::isfinite(area2)) return;  // degenerate
  const Vec3d normal = cross / area2;
  const double world_area = 0.5 * area2;
  const Vec3d centroid = (a + b + c) / 3.0;
  const std::array<Vec3d, 3> world{a, b, c};

  const float tfar = static_cast<float>(1.0 - std::max(o.occlusion_margin, 1e-4));
  auto add_rays = [&](const ViewGeom& g, std::size_t first_point) {
    for (std::size_t i = first_point; i < s.points.size(); ++i) {
      Ray ray;
      ray.origin = g.Cf;
      ray.direction = (s.points[i].cast<float>() - g.Cf);
      ray.tnear = 0;
      ray.tfar = tfar;
      s.rays.push_back(ray);
    }
  };

  for (std::uint32_t vi = 0; vi < m.views.size(); ++vi) {
    const ViewGeom& g = m.views[vi];
    std::array<Vec3d, 3> cam;
    unsigned and_code = ~0u, or_code = 0;
    for (int i = 0; i < 3; ++i) {
      cam[i] = g.R * world[i] + g.t;
      const unsigned code = OutCode(PlaneValues(g, m.z_near, cam[i]));
      and_code &= code;
      or_code |= code;
    }
    if (and_code != 0) continue;  // wholly outside one plane
    bool whole = false;
    std::array<Vec2d, 3> px;
    if (or_code == 0) {
      whole = true;
      for (int i = 0; i < 3 && whole; ++i) {
        px[i] = g.k->Project(cam[i]);
        whole = g.k->InImage(px[i], o.image_margin_px);
      }
    }
    if (whole) {
      const Vec3d to_cam = g.C - centroid;
      const double dist = to_cam.norm();
      double cos_a = normal.dot(to_cam) / dist;
      if (o.two_sided) cos_a = std::abs(cos_a);
      const bool grazing = !(cos_a >= o.min_cos_angle);
      if (grazing && !(cos_a >= o.fallback_min_cos && o.fallback_min_cos < o.min_cos_angle)) continue;
      const double area_px = Area2d(px.data(), 3);
      double max_edge = 0;
      for (int i = 0; i < 3; ++i) max_edge = std::max(max_edge, (px[i] - px[(i + 1) % 3]).norm());
      const int n = std::clamp(static_cast<int>(std::ceil(max_edge / o.sample_spacing_px)), 1, o.max_samples_per_edge);
      Record rec{vi, Kind::kWhole, true, false, grazing, static_cast<std::uint32_t>(s.rays.size()), 0,
                 static_cast<float>(area_px), static_cast<float>(dist * (1 - cos_a)),
                 static_cast<float>(std::sqrt(area_px / world_area)), static_cast<float>(max_edge)};
      if (g.depth) rec.depth_ok = DepthTestPasses(g, g.R * centroid + g.t, cam, px, o, &rec.depth_unknown);
      const std::size_t first = s.points.size();
      Lattice(a, b, c, n, 1e-3, &s.points);
      add_rays(g, first);
      rec.ray_end = static_cast<std::uint32_t>(s.rays.size());
      s.records.push_back(rec);
      continue;
    }
    // Partly inside the frustum: clip, test the angle at the part's centroid.
    std::array<Vec3d, 9> poly;
    const int n = ClipToFrustum(g, m.z_near, cam, &poly);
    if (n < 3) continue;
    Vec3d pc = Vec3d::Zero();
    for (int i = 0; i < n; ++i) pc += poly[i];
    pc /= n;
    const Vec3d normal_cam = g.R * normal;
    double cos_a = -normal_cam.dot(pc) / pc.norm();
    if (o.two_sided) cos_a = std::abs(cos_a);
    if (!(cos_a >= o.min_cos_angle)) continue;
    std::array<Vec2d, 9> ppx;
    Vec2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (int i = 0; i < n; ++i) {
      ppx[i] = Pinhole(*g.k, poly[i]);
      lo = lo.cwiseMin(ppx[i]);
      hi = hi.cwiseMax(ppx[i]);
    }
    const double area_px = Area2d(ppx.data(), n);
    double part_area = 0;
    for (int i = 1; i + 1 < n; ++i) part_area += 0.5 * (poly[i] - poly[0]).cross(poly[i + 1] - poly[0]).norm();
    if (!(part_area > 0) || !(area_px > 0)) continue;
    const double extent = (hi - lo).norm();
    Record rec{vi, Kind::kPartial, true, false, false, static_cast<std::uint32_t>(s.rays.size()), 0,
               static_cast<float>(area_px), 0, static_cast<float>(std::sqrt(area_px / part_area)),
               static_cast<float>(extent)};
    // Sample points: a coarse lattice on each fan triangle of the part, in world coordinates.
    const int lattice = std::clamp(static_cast<int>(std::ceil(extent / (4 * o.sample_spacing_px))), 1, 6);
    const std::size_t first = s.points.size();
    const Mat3d Rt = g.R.transpose();
    auto to_world = [&](const Vec3d& p) -> Vec3d { return Rt * (p - g.t); };
    const Vec3d w0 = to_world(poly[0]);
    for (int i = 1; i + 1 < n; ++i) Lattice(w0, to_world(poly[i]), to_world(poly[i + 1]), lattice, 0.02, &s.points);
    add_rays(g, first);
    rec.ray_end = static_cast<std::uint32_t>(s.rays.size());
    s.records.push_back(rec);
  }
  if (s.records.empty()) return;

  s.occluded.assign(s.rays.size(), 0);
  if (!s.rays.empty()) m.caster->Occluded(s.rays, s.occluded);
  r.rays = static_cast<std::uint32_t>(s.rays.size());

  // Classify.
  s.visible.assign(s.records.size(), 0);
  for (std::size_t k = 0; k < s.records.size(); ++k)
    for (std::uint32_t i = s.records[k].ray_begin; i < s.records[k].ray_end; ++i) s.visible[k] += s.occluded[i] == 0;
  // Candidates come in tiers, and a face takes the views of the best tier
  // that has any: 0 = the view's depth map confirms the face, 1 = the map
  // has no depth under it (typical beside silhouettes and depth edges, where
  // a misregistered face would take the background's colour), 2 = seen only
  // at a grazing angle (fallback_min_cos <= cos < min_cos_angle: a stretched
  // texture, but still the colour that was seen, better than a fill).
  auto tier = [](const Record& rec) { return rec.grazing ? 2 : rec.depth_unknown ? 1 : 0; };
  int best_tier = 3;
  for (std::size_t k = 0; k < s.records.size(); ++k) {
    const Record& rec = s.records[k];
    if (rec.kind == Kind::kWhole && rec.depth_ok && s.visible[k] == rec.ray_end - rec.ray_begin)
      best_tier = std::min(best_tier, tier(rec));
  }
  s.colors.clear();
  float best_whole_res = 0;
  for (std::size_t k = 0; k < s.records.size(); ++k) {
    const Record& rec = s.records[k];
    const std::uint32_t visible = s.visible[k];
    const std::uint32_t total = rec.ray_end - rec.ray_begin;
    if (rec.kind == Kind::kWhole && visible == total) {
      if (!rec.depth_ok) {
        ++r.rejected_depth;
        continue;
      }
      if (tier(rec) > best_tier) {
        r.rejected_unconfirmed += tier(rec) == 1;
        continue;
      }
      r.candidates.push_back({rec.view, rec.area_px, rec.c1});
      r.without_depth += rec.depth_unknown;
      r.grazing += rec.grazing;
      best_whole_res = std::max(best_whole_res, rec.resolution);
      if (o.reject_outliers) {
        // Mean colour over the sample points.
        const ViewGeom& g = m.views[rec.view];
        Vec3f sum = Vec3f::Zero();
        for (std::uint32_t i = rec.ray_begin; i < rec.ray_end; ++i)
          sum += SampleBilinear(*g.image, g.k->Project(g.R * s.points[i] + g.t));
        s.colors.push_back(sum / static_cast<float>(total));
      }
      continue;
    }
    if (rec.grazing) continue;  // a fallback only: neither occluded nor a partial view
    if (rec.kind == Kind::kWhole) ++r.rejected_occluded;
    if (visible > 0) {
      r.partly_seen = true;
      r.max_partial_extent_px = std::max(r.max_partial_extent_px, rec.extent_px);
    }
  }
  if (!r.candidates.empty()) r.partly_seen = true;
  if (!r.candidates.empty() && resolution_ratio > 0) {
    for (std::size_t k = 0; k < s.records.size(); ++k) {
      const Record& rec = s.records[k];
      if (rec.grazing) continue;
      const std::uint32_t total = rec.ray_end - rec.ray_begin;
      if (rec.kind == Kind::kWhole && total > 0 && s.visible[k] == total) continue;  // whole and seen
      if (s.visible[k] > 0 && rec.resolution > resolution_ratio * best_whole_res)
        r.sharper_partial_extent_px = std::max(r.sharper_partial_extent_px, rec.extent_px);
    }
  }

  // Photo-consistency against the per-channel median of the candidates.
  if (o.reject_outliers && r.candidates.size() >= 3) {
    Vec3d median;
    for (int ch = 0; ch < 3; ++ch) {
      s.tmp.clear();
      for (const Vec3f& col : s.colors) s.tmp.push_back(col[ch]);
      median[ch] = Median(s.tmp);
    }
    std::vector<double> dist(r.candidates.size());
    for (std::size_t i = 0; i < dist.size(); ++i) dist[i] = (s.colors[i].cast<double>() - median).norm();
    s.tmp = dist;
    const double mad = Median(s.tmp);
    const double threshold = std::max(o.outlier_min_distance, o.outlier_mad_factor * 1.4826 * mad);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < r.candidates.size(); ++i) {
      if (dist[i] > threshold) {
        ++r.rejected_photo;
        continue;
      }
      r.candidates[kept++] = r.candidates[i];
    }
    r.candidates.resize(kept);
  }
  // Cap: keep the largest projections.
  if (r.candidates.size() > static_cast<std::size_t>(o.max_candidates)) {
    std::stable_sort(r.candidates.begin(), r.candidates.end(),
                     [](const ViewCandidate& x, const ViewCandidate& y) { return x.area_px > y.area_px; });
    r.rejected_capped = static_cast<std::uint32_t>(r.candidates.size() - o.max_candidates);
    r.candidates.resize(static_cast<std::size_t>(o.max_candidates));
    std::sort(r.candidates.begin(), r.candidates.end(),
              [](const ViewCandidate& x, const ViewCandidate& y) { return x.view < y.view; });
  }
}

VisibleMesh ComputeVisibility(const TriangleMesh& mesh, const std::vector<TextureView>& views,
                              const RayCaster& caster, const VisibilityOptions& visibility,
                              const RefineOptions& refine) {
  const auto start = std::chrono::steady_clock::now();
  if (mesh.faces.empty()) throw GeometryError("texturing needs a mesh with faces (this one has none)");
  mesh.Validate("mesh to texture");
  CheckViews(views);
  VisibleMesh out;
  out.mesh.vertices = mesh.vertices;
  out.mesh.faces = mesh.faces;
  out.mesh.colors = mesh.colors;
  out.mesh.normals = mesh.normals;
  const std::size_t F0 = mesh.faces.size();
  out.stats.input_faces = F0;
  out.source_face.resize(F0);
  std::iota(out.source_face.begin(), out.source_face.end(), 0u);

  const double scale = BoundsOf(mesh.vertices).Diagonal().norm();
  const FaceViewTester tester(views, caster, visibility, scale);
  const double ratio = refine.enabled ? refine.resolution_ratio : 0;
  std::size_t max_faces = static_cast<std::size_t>(static_cast<double>(F0) * (1 + refine.max_growth)) + 50000;
  if (refine.max_faces > 0) max_faces = std::min(max_faces, static_cast<std::size_t>(refine.max_faces));

  std::vector<std::vector<ViewCandidate>> cand(F0);
  std::vector<std::uint8_t> partly(F0, 0), level(F0, 0);
  std::vector<float> split_extent(F0, 0);  // > 0: wants a split
  std::vector<std::uint32_t> work(F0);
  std::iota(work.begin(), work.end(), 0u);
  std::uint64_t rays = 0;
  VisibilityStats& st = out.stats;

  Progress progress("texture: visibility", static_cast<std::int64_t>(F0));
  for (int round = 0;; ++round) {
    struct Counters {
      std::uint64_t rays = 0, occluded = 0, depth = 0, photo = 0, capped = 0;
      std::uint64_t without_depth = 0, unconfirmed = 0, grazing = 0;
    };
    constexpr std::int64_t kChunk = 256;
    const Counters counts = DeterministicReduce(
        0, static_cast<std::int64_t>(work.size()), kChunk, Counters{},
        [&](std::int64_t b, std::int64_t e) {
          Counters c;
          FaceViewTester::Result r;
          for (std::int64_t i = b; i < e; ++i) {
            const std::uint32_t f = work[static_cast<std::size_t>(i)];
            const auto& face = out.mesh.faces[f];
            tester.Test(out.mesh.vertices[face[0]].cast<double>(), out.mesh.vertices[face[1]].cast<double>(),
                        out.mesh.vertices[face[2]].cast<double>(), ratio, &r);
            cand[f] = r.candidates;
            partly[f] = r.partly_seen;
            float want = 0;
            if (r.candidates.empty() && r.partly_seen && r.max_partial_extent_px > refine.min_face_px)
              want = r.max_partial_extent_px;
            else if (!r.candidates.empty() && r.sharper_partial_extent_px > refine.resolution_min_face_px)
              want = r.sharper_partial_extent_px;
            split_extent[f] = want;
            c.rays += r.rays;
            c.occluded += r.rejected_occluded;
            c.depth += r.rejected_depth;
            c.photo += r.rejected_photo;
            c.capped += r.rejected_capped;
            c.without_depth += r.without_depth;
            c.unconfirmed += r.rejected_unconfirmed;
            c.grazing += r.grazing;
          }
          if (round == 0) progress.Advance(e - b);
          return c;
        },
        [](Counters x, const Counters& y) {
          x.rays += y.rays;
          x.occluded += y.occluded;
          x.depth += y.depth;
          x.photo += y.photo;
          x.capped += y.capped;
          x.without_depth += y.without_depth;
          x.unconfirmed += y.unconfirmed;
          x.grazing += y.grazing;
          return x;
        });
    rays += counts.rays;
    st.rejected_occluded += counts.occluded;
    st.rejected_depth += counts.depth;
    st.rejected_photo += counts.photo;
    st.rejected_capped += counts.capped;
    st.without_depth += counts.without_depth;
    st.rejected_unconfirmed += counts.unconfirmed;
    st.grazing += counts.grazing;
    if (round == 0) progress.Finish();
    if (!refine.enabled) break;

    std::vector<std::uint32_t> red;
    for (std::uint32_t f : work)
      if (split_extent[f] > 0 && level[f] < refine.max_level) red.push_back(f);
    if (red.empty()) break;
    // Budget: at most 6 new faces per split face (3 from its 4 children, 1
    // per neighbour across each of its edges, split conformingly), so the
    // budget is a bound, never overshot.
    const std::size_t faces_now = out.mesh.faces.size();
    if (faces_now + 6 * red.size() > max_faces) {
      st.budget_reached = true;
      const std::size_t room = max_faces > faces_now ? (max_faces - faces_now) / 6 : 0;
      if (room == 0) break;
      std::stable_sort(red.begin(), red.end(),
                       [&](std::uint32_t x, std::uint32_t y) { return split_extent[x] > split_extent[y]; });
      red.resize(room);
      std::sort(red.begin(), red.end());
    }
    std::vector<std::uint8_t> flags(faces_now, 0);
    for (std::uint32_t f : red) flags[f] = 1;
    const SplitResult split = SplitConforming(out.mesh, flags);
    st.split_faces += split.replaced.size();
    ++st.levels;
    const std::size_t faces_after = out.mesh.faces.size();
    cand.resize(faces_after);
    partly.resize(faces_after, 0);
    level.resize(faces_after, 0);
    split_extent.resize(faces_after, 0);
    out.source_face.resize(faces_after);
    work.clear();
    for (std::uint32_t f : split.replaced) {
      level[f] = static_cast<std::uint8_t>(level[f] + 1);
      work.push_back(f);
    }
    for (std::size_t i = 0; i < split.appended_parent.size(); ++i) {
      const std::uint32_t parent = split.appended_parent[i];
      const auto f = static_cast<std::uint32_t>(faces_now + i);
      // The parent's slot already holds its first child (level + 1).
      level[f] = level[parent];
      out.source_face[f] = out.source_face[parent];
      work.push_back(f);
    }
    if (faces_after >= max_faces) {
      st.budget_reached = true;
      // Test the new pieces once more, then stop.
    }
  }

  // Faces of the last round that still want a split but cannot: keep as is.
  const std::size_t F = out.mesh.faces.size();
  out.candidates.offsets.assign(F + 1, 0);
  for (std::size_t f = 0; f < F; ++f) out.candidates.offsets[f + 1] = out.candidates.offsets[f] + cand[f].size();
  out.candidates.entries.resize(out.candidates.offsets[F]);
  out.partly_seen.assign(F, 0);
  for (std::size_t f = 0; f < F; ++f) {
    std::copy(cand[f].begin(), cand[f].end(),
              out.candidates.entries.begin() + static_cast<std::ptrdiff_t>(out.candidates.offsets[f]));
    if (!cand[f].empty()) {
      ++st.wholly_seen;
    } else if (partly[f]) {
      out.partly_seen[f] = 1;
      ++st.partly_seen;
    } else {
      ++st.unseen;
    }
    std::vector<ViewCandidate>().swap(cand[f]);
  }
  st.faces = F;
  st.candidates = out.candidates.entries.size();
  st.rays = rays;
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  V2M_LOG_INFO(
      "texture: visibility of {} faces ({} after {} refinement rounds{}) in {} views: {} seen wholly, {} in part "
      "only, {} unseen; {} candidates, {} rays, {:.2f} s",
      F0, F, st.levels, st.budget_reached ? ", budget reached" : "", views.size(), st.wholly_seen, st.partly_seen,
      st.unseen, st.candidates, st.rays, st.seconds);
  return out;
}

}  // namespace v2m::texture
