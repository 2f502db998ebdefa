// Clean-up of an extracted surface before texturing: small disconnected
// fragments removed, small holes filled, decimation to a face budget or an
// error bound, no degenerate faces.
//
//   RemoveSmallComponents   connected components (faces sharing an edge or a
//                           vertex) whose area is below a fraction of the
//                           mesh's, or with fewer than min_component_faces
//                           faces, are dropped — the floating shards of
//                           wrong depth that survive fusion, and the few
//                           large triangles a graph cut spans between far
//                           points (a handful of faces rests on a handful of
//                           measured points, whatever its area);
//   FillSmallHoles          boundary loops of at most max_hole_edges edges
//                           whose vector area is below 1/10 of their
//                           component's area (not a small component's outer
//                           rim) are triangulated (CGAL's hole triangulation,
//                           minimum area with the best dihedral angles);
//   Decimate                quadric edge collapse (Garland & Heckbert 1997;
//                           quadric_decimation.cc) with collapses that would
//                           turn a face over or pinch the surface refused;
//                           stops at the face budget or when the next
//                           collapse's quadric error (a sum of squared
//                           distances to the original faces' planes, so a
//                           bound on the distance to each) exceeds
//                           max_error²;
//   CleanMesh               all three, then the unused vertices dropped.
//
// Vertex colours travel with the vertices that survive (a collapse keeps one
// of its two vertices). Order: components, decimation, holes (on the smaller
// mesh), components once more (splitting non-manifold vertices for the hole
// filling can leave slivers of their own). Deterministic: every step is sequential or orders its
// work by face index.
#pragma once

#include "v2m/core/triangle_mesh.h"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>

namespace v2m::tessellate {

struct CleanupOptions {
  double min_component_fraction = 0.001;  // of the mesh's area; 0 = keep all
  int min_component_faces = 50;           // components with fewer faces go too (after the decimation:
                                          //   in proportion to the faces it left); 0 = no such test
  int max_hole_edges = 64;                // 0 = no hole filling
  std::int64_t max_faces = 150000;        // decimation budget; 0 = no budget
  double max_error = 0;                   // scene units; 0 = no bound (then only the budget stops)
  void Check() const;                     // throws InvalidArgument naming the field
};

struct CleanupStats {
  std::int64_t faces_in = 0, faces_out = 0;
  std::int64_t components_in = 0, components_out = 0, components_removed = 0;
  double area_in = 0, area_removed = 0, smallest_component_area = 0;
  std::int64_t holes = 0, holes_filled = 0, hole_faces_added = 0;
  std::int64_t degenerate_removed = 0;
  double seconds_components = 0, seconds_holes = 0, seconds_decimation = 0;
};

nlohmann::json ToJson(const CleanupStats& stats);

struct ComponentStats {
  std::int64_t count = 0;
  double smallest_area = 0, largest_area = 0;
};
// Components joined by shared vertices (a bow-tie is one piece).
ComponentStats MeasureComponents(const TriangleMesh& mesh);

// Drops the components below min_fraction of the area or with fewer than
// min_faces faces; returns how many; drops unused vertices.
std::int64_t RemoveSmallComponents(TriangleMesh& mesh, double min_fraction, CleanupStats* stats = nullptr,
                                   int min_faces = 0);

// Faces with a repeated vertex or zero area; drops unused vertices.
std::int64_t RemoveDegenerateFaces(TriangleMesh& mesh);

// CGAL (mesh_simplify_cgal.cc): non-manifold vertices are split first.
void FillSmallHoles(TriangleMesh& mesh, int max_hole_edges, CleanupStats* stats = nullptr);
// Borders stay in place; colours follow the surviving vertices; the result's
// vertices are in the order of their first use by a face.
void Decimate(TriangleMesh& mesh, std::int64_t max_faces, double max_error);

TriangleMesh CleanMesh(TriangleMesh mesh, const CleanupOptions& options, CleanupStats* stats);

}  // namespace v2m::tessellate
