// The only file of the tessellate module that includes CGAL: the hole
// filling of mesh_cleanup.h on a CGAL::Surface_mesh.
#include "v2m/tessellate/mesh_cleanup.h"

#include "v2m/core/error.h"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <cmath>
#include <map>

namespace v2m::tessellate {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
constexpr double kMaxHoleAreaFraction = 0.1;  // a hole's filling against its component's area
namespace PMP = CGAL::Polygon_mesh_processing;

struct CgalMesh {
  Mesh mesh;
  Mesh::Property_map<VertexIndex, Rgb8> color;
  bool has_color = false;
};

// Non-manifold vertices are duplicated by CGAL's soup orientation; the
// copies take the colour of the original at the same position.
CgalMesh ToCgal(const TriangleMesh& in) {
  std::vector<Point> points;
  points.reserve(in.vertices.size());
  for (const Vec3f& v : in.vertices) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(in.faces.size());
  for (const auto& f : in.faces) polygons.push_back({f[0], f[1], f[2]});
  PMP::orient_polygon_soup(points, polygons);
  CgalMesh out;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, out.mesh);
  out.has_color = in.has_colors();
  out.color = out.mesh.add_property_map<VertexIndex, Rgb8>("v:color", Rgb8(128, 128, 128)).first;
  if (out.has_color) {
    std::map<std::array<double, 3>, Rgb8> by_position;
    for (std::size_t i = 0; i < in.vertices.size(); ++i)
      by_position.emplace(std::array<double, 3>{points[i].x(), points[i].y(), points[i].z()}, in.colors[i]);
    for (VertexIndex v : out.mesh.vertices()) {
      const Point& p = out.mesh.point(v);
      const auto it = by_position.find({p.x(), p.y(), p.z()});
      if (it != by_position.end()) out.color[v] = it->second;
    }
  }
  return out;
}

TriangleMesh FromCgal(CgalMesh& in) {
  in.mesh.collect_garbage();
  TriangleMesh out;
  std::vector<std::uint32_t> id(in.mesh.number_of_vertices());
  std::uint32_t next = 0;
  for (VertexIndex v : in.mesh.vertices()) {
    id[v.idx()] = next++;
    const Point& p = in.mesh.point(v);
    out.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    if (in.has_color) out.colors.push_back(in.color[v]);
  }
  for (Mesh::Face_index f : in.mesh.faces()) {
    TriangleMesh::Face face{};
    int k = 0;
    for (VertexIndex v : CGAL::vertices_around_face(in.mesh.halfedge(f), in.mesh)) {
      if (k == 3) throw GeometryError("mesh clean-up: a face with more than three vertices");
      face[k++] = id[v.idx()];
    }
    out.faces.push_back(face);
  }
  return out;
}

int CycleLength(const Mesh& mesh, Mesh::Halfedge_index h) {
  int n = 0;
  for (Mesh::Halfedge_index e : CGAL::halfedges_around_face(h, mesh)) {
    (void)e;
    ++n;
  }
  return n;
}

// The vector area |Σ p_i × p_{i+1}| / 2 of a border cycle: about the area
// its filling would take.
double CycleVectorArea(const Mesh& mesh, Mesh::Halfedge_index h) {
  Kernel::Vector_3 sum(0, 0, 0);
  for (Mesh::Halfedge_index e : CGAL::halfedges_around_face(h, mesh)) {
    const Point& a = mesh.point(mesh.source(e));
    const Point& b = mesh.point(mesh.target(e));
    sum = sum + CGAL::cross_product(a - CGAL::ORIGIN, b - CGAL::ORIGIN);
  }
  return 0.5 * std::sqrt(sum.squared_length());
}

}  // namespace

void FillSmallHoles(TriangleMesh& mesh, int max_hole_edges, CleanupStats* stats) {
  CgalMesh m = ToCgal(mesh);
  std::vector<Mesh::Halfedge_index> cycles;
  PMP::extract_boundary_cycles(m.mesh, std::back_inserter(cycles));
  // A short cycle may also be the outer rim of a small or decimated
  // component: filling it would cap the whole component with a second
  // layer. A hole is small against its component's area; a rim is not.
  auto component = m.mesh.add_property_map<Mesh::Face_index, std::size_t>("f:component", 0).first;
  const std::size_t components = PMP::connected_components(m.mesh, component);
  std::vector<double> component_area(components, 0);
  for (Mesh::Face_index f : m.mesh.faces()) component_area[component[f]] += PMP::face_area(f, m.mesh);
  std::int64_t filled = 0, added = 0;
  for (Mesh::Halfedge_index h : cycles) {
    if (CycleLength(m.mesh, h) > max_hole_edges) continue;
    const Mesh::Face_index inside = m.mesh.face(m.mesh.opposite(h));
    if (CycleVectorArea(m.mesh, h) > kMaxHoleAreaFraction * component_area[component[inside]]) continue;
    std::vector<Mesh::Face_index> faces;
    // The plain dynamic programme over the hole's polygon (O(n³), n ≤
    // max_hole_edges): the 3D Delaunay search CGAL tries first was seen to
    // run for minutes on one near-degenerate hole of a volume mesh.
    PMP::triangulate_hole(m.mesh, h, std::back_inserter(faces),
                          CGAL::parameters::use_delaunay_triangulation(false).use_2d_constrained_delaunay_triangulation(false));
    filled += !faces.empty();
    added += static_cast<std::int64_t>(faces.size());
  }
  if (stats) {
    stats->holes += static_cast<std::int64_t>(cycles.size());
    stats->holes_filled += filled;
    stats->hole_faces_added += added;
  }
  mesh = FromCgal(m);
}

}  // namespace v2m::tessellate
