#include "v2m/tessellate/delaunay_graph_cut.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/tessellate/sequence.h"
#include "v2m/tessellate/test_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>

namespace v2m::tessellate {
namespace {

constexpr double kRadius = 1.0;
constexpr int kW = 96, kH = 72;
constexpr double kF = 90;

// A camera at `center` looking at the origin.
Camera LookAtOrigin(const Vec3d& center) {
  Camera c = test::MakeCamera(kW, kH, kF);
  const Vec3d z = (-center).normalized();
  const Vec3d helper = std::abs(z.z()) < 0.9 ? Vec3d(0, 0, 1) : Vec3d(1, 0, 0);
  const Vec3d x = helper.cross(z).normalized(), y = z.cross(x);
  Mat3d R;
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  c.pose = Pose::FromCenter(R, center);
  return c;
}

// 12 cameras on a ring around the unit sphere and one above, one below.
std::vector<Camera> Ring() {
  std::vector<Camera> cams;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * M_PI * i / 12;
    cams.push_back(LookAtOrigin(Vec3d(4 * std::cos(a), 4 * std::sin(a), 1.0 * ((i % 2) ? 1 : -1))));
  }
  cams.push_back(LookAtOrigin(Vec3d(0.3, 0.2, 4)));
  cams.push_back(LookAtOrigin(Vec3d(-0.2, 0.3, -4)));
  return cams;
}

// Depth of the sphere along the optical axis; 0 off the sphere and where
// `hide` says the surface point is missing from the depth maps.
DepthMap SphereDepth(const Camera& camera, const std::function<bool(const Vec3d&)>& hide = {}) {
  const FrameGeometry g(camera);
  return test::DepthFrom(kW, kH, [&](int x, int y) {
    const Vec3d d = g.Ray(x, y), o = g.center();
    const double a = d.squaredNorm(), b = 2 * o.dot(d), c = o.squaredNorm() - kRadius * kRadius;
    const double disc = b * b - 4 * a * c;
    if (disc < 0) return 0.0;
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    if (hide && hide(o + t * d)) return 0.0;
    return t;
  });
}

TriangleMesh Reconstruct(const std::vector<Camera>& cams, const GraphCutOptions& o,
                         const std::function<bool(const Vec3d&)>& hide = {}, GraphCutStats* stats = nullptr) {
  DelaunayGraphCut cut(o);
  for (const Camera& c : cams) cut.AddFrame(FrameGeometry(c), SphereDepth(c, hide), cv::Mat());
  TriangleMesh m = cut.ExtractSurface();
  if (stats) *stats = cut.stats();
  return m;
}

Vec3d Vertex(const TriangleMesh& m, std::uint32_t i) { return m.vertices[i].cast<double>(); }

// Faces per connected component (faces sharing a vertex), largest first.
std::vector<int> Components(const TriangleMesh& m) {
  std::vector<std::uint32_t> parent(m.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  std::function<std::uint32_t(std::uint32_t)> find = [&](std::uint32_t v) {
    return parent[v] == v ? v : parent[v] = find(parent[v]);
  };
  for (const auto& f : m.faces) {
    parent[find(f[1])] = find(f[0]);
    parent[find(f[2])] = find(f[0]);
  }
  std::map<std::uint32_t, int> faces;
  for (const auto& f : m.faces) ++faces[find(f[0])];
  std::vector<int> sizes;
  for (const auto& [root, n] : faces) sizes.push_back(n);
  std::sort(sizes.rbegin(), sizes.rend());
  return sizes;
}

// Distance along the ray from the origin in direction d to the first face it
// hits (infinity when none does).
double HitDistance(const TriangleMesh& m, const Vec3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : m.faces) {
    const Vec3d a = Vertex(m, f[0]), e1 = Vertex(m, f[1]) - a, e2 = Vertex(m, f[2]) - a;
    const Vec3d p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-12) continue;
    const Vec3d s = -a;
    const double u = s.dot(p) / det, v = d.dot(s.cross(e1)) / det, t = e2.dot(s.cross(e1)) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && t > 0) best = std::min(best, t);
  }
  return best;
}

TEST(DelaunayGraphCut, SphereSeenAllRoundGivesOneClosedSurfaceOnTheSphere) {
  GraphCutOptions o;
  o.pixel_stride = 2;
  GraphCutStats s;
  const TriangleMesh m = Reconstruct(Ring(), o, {}, &s);
  ASSERT_FALSE(m.empty());
  EXPECT_GT(s.points, 0);
  EXPECT_LT(s.points, s.samples);  // samples of the same surface point merged
  EXPECT_EQ(s.rays, s.samples - (s.points - s.confirmed_points));  // every sample of a kept point is a ray
  for (const Vec3f& v : m.vertices) EXPECT_NEAR(v.cast<double>().norm(), kRadius, 0.01);
  EXPECT_EQ(Components(m).size(), 1u) << ::testing::PrintToString(Components(m));
  // Area of an inscribed polyhedron: a little under 4π r².
  EXPECT_NEAR(m.SurfaceArea(), 4 * M_PI, 0.05 * 4 * M_PI);
  // Oriented outwards, towards the cameras.
  double outward = 0, total = 0;
  for (const auto& f : m.faces) {
    const Vec3d a = Vertex(m, f[0]), n = (Vertex(m, f[1]) - a).cross(Vertex(m, f[2]) - a);
    total += n.norm();
    if (n.dot(a) > 0) outward += n.norm();
  }
  EXPECT_GT(outward / total, 0.99);
  // Closed: every edge has two faces.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) ++edges[std::minmax(f[k], f[(k + 1) % 3])];
  int open = 0;
  for (const auto& [e, n] : edges) open += n != 2;
  EXPECT_LE(open, static_cast<int>(edges.size() / 200));
}

TEST(DelaunayGraphCut, ClosesACapThatNoDepthMapSaw) {
  GraphCutOptions o;
  o.pixel_stride = 2;
  const auto hide = [](const Vec3d& X) { return X.x() > 0.85; };  // a cap of radius ~0.53
  const TriangleMesh m = Reconstruct(Ring(), o, hide);
  for (const Vec3f& v : m.vertices) ASSERT_LE(v.x(), 0.85 + 1e-3);  // no point from the hidden cap
  // The ray through the middle of the cap meets the surface between the
  // cap's base plane and the sphere: the hole is closed.
  for (const Vec3d& d : {Vec3d(1, 0, 0), Vec3d(1, 0.2, 0.1).normalized(), Vec3d(1, -0.15, -0.2).normalized()}) {
    const double x = HitDistance(m, d) * d.x();  // infinity when the ray escapes
    EXPECT_GT(x, 0.8) << d.transpose();
    EXPECT_LT(x, 0.87) << d.transpose();
  }
  EXPECT_EQ(Components(m).size(), 1u) << ::testing::PrintToString(Components(m));
}

// The cap's closing triangles are long (about 15 footprints against the
// sphere's 2): the long-face filter alone would open the hole again, but the
// frames that face the cap have no depth there (a gap of the depth maps, not
// a hidden side), so with keep_gap_faces the cap stays closed.
TEST(DelaunayGraphCut, KeepsLongFacesOverAGapOfTheDepthMaps) {
  const auto hide = [](const Vec3d& X) { return X.x() > 0.85; };
  auto hit_x = [&](bool keep_gap_faces, GraphCutStats* s) {
    GraphCutOptions o;
    o.pixel_stride = 2;
    o.max_edge_px = 8;
    o.keep_gap_faces = keep_gap_faces;
    const TriangleMesh m = Reconstruct(Ring(), o, hide, s);
    std::vector<double> x;
    for (const Vec3d& d : {Vec3d(1, 0, 0), Vec3d(1, 0.2, 0.1).normalized(), Vec3d(1, -0.15, -0.2).normalized()})
      x.push_back(HitDistance(m, d) * d.x());  // infinity when the ray escapes
    return x;
  };
  GraphCutStats kept, dropped;
  for (double x : hit_x(true, &kept)) {
    EXPECT_GT(x, 0.8);
    EXPECT_LT(x, 0.87);
  }
  EXPECT_GT(kept.gap_facets, 0);
  // Without the rule the cap's triangles go: the rays leave through the hole.
  int escaped = 0;
  for (double x : hit_x(false, &dropped)) escaped += !(x < 0.87);
  EXPECT_GE(escaped, 2);
  EXPECT_EQ(dropped.gap_facets, 0);
  EXPECT_GT(dropped.long_facets, kept.long_facets);
}

// A box of 0.6 × 0.6 × 0.6 on the ground, seen by a row of cameras from one
// side only: behind it lies ground that no camera sees, which the cut closes
// with a tent from the box's top edge down to the ground beyond its shadow.
constexpr double kBox = 0.3, kBoxHeight = 0.6, kGround = 2.5;

DepthMap BoxOnGroundDepth(const Camera& camera) {
  const FrameGeometry g(camera);
  return test::DepthFrom(kW, kH, [&](int x, int y) {
    const Vec3d d = g.Ray(x, y), o = g.center();
    double best = 0;
    if (d.z() < 0) {  // the ground z = 0 within |x|, |y| <= kGround
      const double t = -o.z() / d.z();
      const Vec3d X = o + t * d;
      if (std::abs(X.x()) <= kGround && std::abs(X.y()) <= kGround) best = t;
    }
    // The box by slabs.
    const Vec3d lo(-kBox, -kBox, 0), hi(kBox, kBox, kBoxHeight);
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      const double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
      t0 = std::max(t0, std::min(a, b));
      t1 = std::min(t1, std::max(a, b));
    }
    if (t0 < t1 && t0 > 0 && (best == 0 || t0 < best)) best = t0;
    return best;
  });
}

// Distance of X from the ground or the box's surface.
double OffSurface(const Vec3d& X) {
  const Vec3d c(0, 0, kBoxHeight / 2), h(kBox, kBox, kBoxHeight / 2);
  const Vec3d q = (X - c).cwiseAbs() - h;
  const double box = q.maxCoeff() > 0 ? q.cwiseMax(0.0).norm() : -q.maxCoeff();
  return std::min(box, std::abs(X.z()));
}

struct BoxAreas {
  double tent = 0, top = 0, front = 0;  // off the surface by > 5 cm; on the box's top; on its seen wall x = −kBox
};
BoxAreas MeasureBox(const TriangleMesh& m) {
  BoxAreas a;
  for (const auto& f : m.faces) {
    const Vec3d p = Vertex(m, f[0]), q = Vertex(m, f[1]), r = Vertex(m, f[2]);
    const double area = 0.5 * (q - p).cross(r - p).norm();
    const Vec3d centroid = (p + q + r) / 3;
    if (OffSurface(centroid) > 0.05) a.tent += area;
    if (std::abs(centroid.z() - kBoxHeight) < 0.02 && centroid.head<2>().cwiseAbs().maxCoeff() < kBox) a.top += area;
    if (std::abs(centroid.x() + kBox) < 0.02 && centroid.z() > 0.02 && std::abs(centroid.y()) < kBox)
      a.front += area;
  }
  return a;
}

TEST(DelaunayGraphCut, GrazingTentOverAHiddenSideIsDroppedAndTheSeenFacesStay) {
  std::vector<Camera> cams;
  for (int i = 0; i < 7; ++i) {
    Camera c = LookAtOrigin(Vec3d(-2.5, -1.2 + 0.4 * i, 2.0));
    cams.push_back(c);
  }
  auto reconstruct = [&](double min_view_cos, double max_edge_px = 40) {
    GraphCutOptions o;
    o.pixel_stride = 2;
    o.max_edge_px = max_edge_px;
    o.min_view_cos = min_view_cos;
    o.grazing_edge_px = 5;
    DelaunayGraphCut cut(o);
    for (const Camera& c : cams) cut.AddFrame(FrameGeometry(c), BoxOnGroundDepth(c), cv::Mat());
    return MeasureBox(cut.ExtractSurface());
  };
  const BoxAreas kept = reconstruct(0), filtered = reconstruct(0.2);
  // Without the angle test the hidden side is closed by a tent (the scene
  // would not test anything otherwise).
  EXPECT_GT(kept.tent, 0.1);
  // What stays off the surface are a few bulges beside the box's side walls
  // (seen at a steep angle from the outer cameras).
  EXPECT_LT(filtered.tent, 0.2 * kept.tent);
  const double face = (2 * kBox) * (2 * kBox);
  EXPECT_GT(filtered.top, 0.9 * face);
  EXPECT_GT(filtered.front, 0.8 * face);
  EXPECT_GT(filtered.top, 0.95 * kept.top);
  EXPECT_GT(filtered.front, 0.95 * kept.front);
  // The tent's triangles are long, but no frame that faces them lacks a
  // depth there (they see the box in front of them): keep_gap_faces does not
  // bring them back when only the edge limit could drop them.
  const BoxAreas long_only = reconstruct(0, 5);
  EXPECT_LT(long_only.tent, 0.2 * kept.tent);
  EXPECT_GT(long_only.front, 0.8 * face);
}

TEST(DelaunayGraphCut, OneCameraGivesTheSurfaceItSawFacingIt) {
  GraphCutOptions o;
  o.pixel_stride = 2;
  o.min_views = 1;
  const Camera cam = LookAtOrigin(Vec3d(0, 0, 4));
  const TriangleMesh m = Reconstruct({cam}, o);
  ASSERT_FALSE(m.empty());
  const Vec3d c = cam.pose.Center();
  double area = 0;
  for (const auto& f : m.faces) {
    const Vec3d a = Vertex(m, f[0]), n = (Vertex(m, f[1]) - a).cross(Vertex(m, f[2]) - a);
    const Vec3d centroid = (a + Vertex(m, f[1]) + Vertex(m, f[2])) / 3;
    // No back face of the layer behind the surface (edge-on slivers at the
    // silhouette may lean either way by rounding).
    EXPECT_GT(n.normalized().dot((c - centroid).normalized()), -1e-3);
    area += 0.5 * n.norm();
  }
  for (const Vec3f& v : m.vertices) EXPECT_NEAR(v.cast<double>().norm(), kRadius, 0.01);
  // The visible cap from distance 4 spans up to cos θ = 1/4: area 2π(1 − 1/4);
  // the depth map's silhouette pixels lose a little of it.
  EXPECT_GT(area, 0.75 * 2 * M_PI * 0.75);
  EXPECT_LT(area, 1.01 * 2 * M_PI * 0.75);
  // With the default two views a single camera confirms nothing.
  EXPECT_THROW(Reconstruct({cam}, GraphCutOptions{}), GeometryError);
}

TEST(DelaunayGraphCut, DegenerateInputIsAClearError) {
  DelaunayGraphCut empty{GraphCutOptions{}};
  EXPECT_THROW(empty.ExtractSurface(), GeometryError);
  // Two cameras looking along +z at the plane z = 5: every point has z = 5 exactly.
  DelaunayGraphCut flat{GraphCutOptions{}};
  for (const Vec3d& c : {Vec3d(0, 0, 0), Vec3d(0.3, 0, 0)}) {
    const Camera cam = test::MakeCamera(40, 30, 40, c);
    flat.AddFrame(FrameGeometry(cam), test::PlaneDepth(cam, Vec3d(0, 0, 1), -5), cv::Mat());
  }
  EXPECT_GT(flat.stats().points, 4);
  try {
    flat.ExtractSurface();
    FAIL() << "coplanar points gave a surface";
  } catch (const GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("plane"), std::string::npos) << e.what();
  }
  DelaunayGraphCut cut{GraphCutOptions{}};
  EXPECT_THROW(cut.AddFrame(FrameGeometry(test::MakeCamera(40, 30, 40)), DepthMap(20, 30), cv::Mat()),
               InvalidArgument);
}

TEST(DelaunayGraphCut, DropsFacesThatMeetAlongAnEdgeInTheSameDirection) {
  // Two triangles that share edge 1–2 in opposite directions.
  using F = TriangleMesh::Face;
  std::vector<F> consistent = {F{0, 1, 2}, F{2, 1, 3}};
  EXPECT_EQ(DropMisorientedPairs(&consistent), 0);
  EXPECT_EQ(consistent.size(), 2u);
  // (0 1 2) and (1 2 4) both run 1 → 2: both go; (4 5 6) elsewhere stays.
  std::vector<F> flipped = {F{0, 1, 2}, F{1, 2, 4}, F{4, 5, 6}};
  EXPECT_EQ(DropMisorientedPairs(&flipped), 2);
  ASSERT_EQ(flipped.size(), 1u);
  EXPECT_EQ(flipped[0], (F{4, 5, 6}));
  // Four faces around one edge (a non-manifold edge of a cut) are left to
  // the clean-up, which splits such edges.
  std::vector<F> fan = {F{0, 1, 2}, F{1, 0, 3}, F{0, 1, 4}, F{1, 0, 5}};
  EXPECT_EQ(DropMisorientedPairs(&fan), 0);
  // (0 1 2) and (1 2 3) clash at 1 → 2; (3 2 7) meets (1 2 3) the right way
  // round and stays.
  std::vector<F> chain = {F{0, 1, 2}, F{1, 2, 3}, F{3, 2, 7}};
  EXPECT_EQ(DropMisorientedPairs(&chain), 2);
  EXPECT_EQ(chain.size(), 1u);
}

TEST(DelaunayGraphCut, RefusesBadOptions) {
  auto bad = [](const std::function<void(GraphCutOptions&)>& change) {
    GraphCutOptions o;
    change(o);
    EXPECT_THROW(DelaunayGraphCut{o}, InvalidArgument);
  };
  bad([](GraphCutOptions& o) { o.pixel_stride = 0; });
  bad([](GraphCutOptions& o) { o.merge_depth = -0.1; });
  bad([](GraphCutOptions& o) { o.min_views = 0; });
  bad([](GraphCutOptions& o) { o.max_points = 3; });
  bad([](GraphCutOptions& o) { o.sigma_px = 0; });
  bad([](GraphCutOptions& o) { o.inside_px = -1; });
  bad([](GraphCutOptions& o) { o.smoothness = -1; });
  bad([](GraphCutOptions& o) { o.max_edge_px = -1; });
  bad([](GraphCutOptions& o) { o.min_view_cos = 1; });
  bad([](GraphCutOptions& o) { o.grazing_edge_px = -1; });
  bad([](GraphCutOptions& o) { o.border_px = -1; });
  bad([](GraphCutOptions& o) { o.seen_through = -0.1; });
}

TEST(DelaunayGraphCut, ResultDoesNotDependOnTheThreadCount) {
  GraphCutOptions o;
  o.pixel_stride = 3;
  SetThreadCount(1);
  const TriangleMesh a = Reconstruct(Ring(), o);
  SetThreadCount(2);
  const TriangleMesh b = Reconstruct(Ring(), o);
  SetThreadCount(0);
  ASSERT_EQ(a.faces.size(), b.faces.size());
  EXPECT_TRUE(a.faces == b.faces);
  EXPECT_TRUE(a.vertices == b.vertices);
}

TEST(DelaunayGraphCut, PointBudgetIsKept) {
  GraphCutOptions o;
  o.pixel_stride = 2;
  o.max_points = 500;
  GraphCutStats s;
  const TriangleMesh m = Reconstruct(Ring(), o, {}, &s);
  EXPECT_GT(s.confirmed_points, 500);
  EXPECT_EQ(s.points_used, 500);
  EXPECT_LE(m.vertices.size(), 500u);
  for (const Vec3f& v : m.vertices) EXPECT_NEAR(v.cast<double>().norm(), kRadius, 0.01);
}

TEST(DelaunayGraphCut, IsAFusionModeOfTheSequence) {
  EXPECT_EQ(ParseFusionMode("graphcut"), FusionMode::kGraphCut);
  EXPECT_STREQ(ToString(FusionMode::kGraphCut), "graphcut");
  SequenceOptions o;
  o.fusion = FusionMode::kGraphCut;
  o.graph_cut.pixel_stride = 3;
  SequenceFuser fuser(o);
  int i = 0;
  for (const Camera& c : Ring()) {
    ReferenceFrame f;
    f.name = std::to_string(i);
    f.index = i++;
    f.camera = c;
    f.depth = SphereDepth(c);
    fuser.AddFrame(f);
  }
  const FusedModel m = fuser.Finish();
  EXPECT_FALSE(m.mesh.empty());
  EXPECT_EQ(m.face_frame.size(), m.mesh.faces.size());
  const nlohmann::json j = VolumeJson(m);
  ASSERT_TRUE(j.contains("graph_cut"));
  EXPECT_EQ(j["graph_cut"]["faces"].get<std::int64_t>(), static_cast<std::int64_t>(m.mesh.faces.size()));
  EXPECT_EQ(j["graph_cut"]["frames"].get<int>(), 14);
}

}  // namespace
}  // namespace v2m::tessellate
