// A surface from the depth maps by a Delaunay tetrahedralisation of their
// points and a visibility graph cut (Labatut, Pons, Keriven 2009; Vu et al.
// 2012; what OpenMVS's ReconstructMesh does): every tetrahedron is labelled
// inside or outside, and the surface is the set of triangles between the two.
// Where the depth maps have holes the tetrahedra are large and so are the
// triangles that close them: one surface without gaps, unlike the volume.
//
// Points (AddFrame): every pixel_stride-th valid depth pixel in x and y (a
// grid of stride × stride cells) is an observation by the frame's camera
// centre. The points gathered so far are projected into the frame: a point
// that falls into a cell whose sample lies within merge_depth (relative) of
// its depth takes that sample (the closest in depth when several do) — its
// position becomes the mean, the frame joins its list of cameras and its
// colour the mean colour; the other samples start new points. Points seen by
// fewer than min_views frames are dropped before the triangulation (a depth
// that no other frame confirms is too often an outlier far behind the
// surface, and its tetrahedra would hang below the scene).
//
// The graph (ExtractSurface): the finite tetrahedra are the nodes; the
// infinite ones are outside (the source). For every (point p, camera c):
//   free space   every triangle crossed by the segment c → p, walking from p
//                towards c, costs α · (1 − exp(−d² / 2σ²)) when the cut
//                passes it with the camera side outside (d = its distance
//                from p, σ = sigma_px footprints: near the point the surface
//                may lie on either side of it, within its noise);
//   camera       the tetrahedron holding c, when c is inside the hull, is
//                tied to outside with α;
//   inside       the tetrahedra behind p along the ray, from the one just
//                behind it to the one reached at inside_px footprints, are
//                tied to inside with α each (not only the first, as in
//                Labatut: on a surface seen from one side the tetrahedra
//                under it are slivers of its noise, and a single cell each
//                leaves a foam of inside and outside slivers);
//   smoothness   every triangle costs λ = smoothness · α when cut: with
//                no evidence either way, fewer triangles win (the foam
//                dissolves; a small constant, not Labatut's quality term).
// α = 1 per observation. The walks (tetrahedra.h) cross each cell with one
// projection and three 2-D cross products. The minimum cut (core/max_flow.h)
// labels the cells; the triangles between an inside cell and an outside or
// infinite one form the mesh, oriented towards the outside. Dropped are:
//   back faces   no camera of their three vertices sees them from the front
//                (a thin layer behind a surface seen from one side has such
//                a back face, and it is not a surface anyone saw);
//   long faces   an edge longer than max_edge_px footprints of their finest
//                vertex (flaps towards far points along the periphery) —
//                except, with keep_gap_faces, those over a gap of the depth
//                maps: a frame that faces the triangle at a cosine above
//                min_view_cos has no depth at its centroid's pixel, and no
//                frame that faces it at such an angle measured a depth
//                beyond it (by more than seen_through, relative: it saw
//                through it). Such a triangle closes what the cameras saw
//                but the matching left empty (the Middlebury temple's
//                plinth and corners: without it 1.1 % of the object's
//                pixels fall through holes); a flap at the periphery or a
//                tent over a hidden side is either off the facing frames'
//                images or behind what they measured;
//   grazing      with an edge longer than grazing_edge_px footprints, not
//                seen by a camera of each vertex at an angle to the normal
//                with a cosine above min_view_cos: the tents that close what
//                no camera saw (the hidden side of a building, the ground
//                behind it) run along the rays that graze the occluding
//                edge, and their corners were seen from different places;
//   misoriented  two faces that are the only ones at an edge and run along
//                it in the same direction (two sheets of a non-manifold edge
//                of the cut, one face of each kept): the clean-up's soup
//                orientation would turn a whole region over to reconcile
//                them.
// Depth pixels within border_px of the image border give no point.
//
// Deterministic: the points come in frame and pixel order, the ray weights
// are integers summed atomically (addition commutes), and the graph is built
// in cell order — the same mesh for any thread count.
#pragma once

#include "v2m/core/depth_map.h"
#include "v2m/core/triangle_mesh.h"
#include "v2m/tessellate/frame.h"

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace v2m::tessellate {

struct GraphCutOptions {
  int pixel_stride = 3;             // every k-th pixel in x and y becomes a point
  double merge_depth = 0.01;        // a sample joins an older point within this relative depth (0 = never)
  int min_views = 2;                // points seen by fewer frames are dropped
  std::int64_t max_points = 600000; // beyond it, a uniform deterministic subset of the merged points
  double sigma_px = 3.0;            // free-space weights fade within this many footprints of the point
  double inside_px = 6.0;           // the inside weights reach this many footprints behind the point
  double smoothness = 0.05;         // λ per cut triangle, in observations
  double max_edge_px = 40;          // drop triangles with a longer edge (in footprints); 0 = keep all
  bool visible_faces_only = true;   // drop triangles that no camera of their vertices sees from the front
  double min_view_cos = 0.2;        // drop triangles not seen by a camera of each vertex at an angle to the normal
  double grazing_edge_px = 10;      //   with a larger cosine (0 = no such test), of those with an edge longer
                                    //   than grazing_edge_px footprints
  int border_px = 0;                // depth pixels this close to the image border give no point
  bool keep_gap_faces = true;       // a long triangle stays over a gap of the depth maps ("long faces" above)
  double seen_through = 0.02;       //   unless a frame facing it measured a depth beyond it by this (relative)
  void Check() const;               // throws InvalidArgument naming the field
};

struct GraphCutStats {
  std::int64_t frames = 0;
  std::int64_t samples = 0;   // depth pixels taken (before merging)
  std::int64_t points = 0;    // after merging
  std::int64_t confirmed_points = 0;  // seen by at least min_views frames
  std::int64_t points_used = 0;  // after the budget (vertices of the triangulation)
  std::int64_t cells = 0;     // finite tetrahedra
  std::int64_t rays = 0;      // (point, camera) pairs
  std::int64_t facets_crossed = 0, lost_rays = 0;  // lost: the walk found no way on (degenerate geometry)
  std::int64_t inside_cells = 0;
  std::int64_t cut_facets = 0, back_facets = 0, long_facets = 0, grazing_facets = 0, misoriented_facets = 0;
  std::int64_t gap_facets = 0;  // long ones not dropped as such: over a gap of the depth maps (keep_gap_faces)
  std::int64_t faces = 0;
  double seconds_points = 0, seconds_delaunay = 0, seconds_rays = 0, seconds_max_flow = 0, seconds_extract = 0;
};

nlohmann::json ToJson(const GraphCutStats& stats);

// Faces that meet along an edge in the same direction, where that edge has
// no other face: two sheets of a non-manifold edge of the cut (four faces
// around it) of which the filters kept one each. No orientation makes both
// agree, and the clean-up's soup orientation would turn over a whole region
// of the surface to reconcile them: both are dropped, until no such edge is
// left. Returns the number of faces dropped; keeps the others' order.
std::int64_t DropMisorientedPairs(std::vector<TriangleMesh::Face>* faces);

class DelaunayGraphCut {
 public:
  explicit DelaunayGraphCut(const GraphCutOptions& options);
  ~DelaunayGraphCut();
  DelaunayGraphCut(const DelaunayGraphCut&) = delete;
  DelaunayGraphCut& operator=(const DelaunayGraphCut&) = delete;

  // One depth map (same size as the geometry's image; 0 = no depth) and its
  // frame's colours (8-bit BGR of that size, or empty for grey).
  void AddFrame(const FrameGeometry& geometry, const DepthMap& depth, const cv::Mat& image);

  // The cut surface with vertex colours; releases the points. Throws
  // GeometryError when the points span no volume (fewer than 4, or all on
  // one plane): there is no tetrahedron to label.
  TriangleMesh ExtractSurface();

  const GraphCutStats& stats() const { return stats_; }

 private:
  struct Points;
  GraphCutOptions o_;
  std::unique_ptr<Points> points_;
  GraphCutStats stats_;
};

}  // namespace v2m::tessellate
