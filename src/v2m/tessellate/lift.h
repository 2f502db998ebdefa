// LIFT — local incremental fusion of tessellations (dissertation Sec. 5.1.2,
// Alg. 8.4 with errata E2, E4, E5; spec/shape-reconstruction.md §3.2).
//
// A LiftFuser keeps the last `window` reference frames (2–5 in the thesis):
// their camera, the label image of their tessellation, the inverse-depth
// plane of every triangle and whether the triangle may be tested against
// (surface-consistent and not deleted as inconsistent; triangles deleted as
// redundant stay testable — they are consistent with the surface, only not
// needed). AddFrame(T_m) then, for every pixel x of I_m covered by a surface
// triangle j of T_m:
//
//   d := depth of T_j at x (the 3D triangle along the pixel's ray: exact
//        inverse-depth interpolation, ENG instead of the barycentric depth
//        (4.9), which is not exact for planes)
//   X := d · M_m⁻¹ x̌ + C_m;  a(j) += 1
//   for the window frames k, oldest first, until one decides:
//     x_k := P_k X; skip k unless x_k is in I_k on a testable triangle t
//     d_k := d_k(X);  δ := D_k(x_k) − d_k with D_k the depth of T_k's
//            triangle t at x_k (ENG default of the spec)
//     |δ| < ε·d_k  → r(j) += 1 (already reconstructed), stop
//      δ > ε·d_k  → o(j) += 1 (X lies in front of the old surface seen from
//                   k, "X blocks T"), stop
//     otherwise X is hidden from k behind its surface: try the next frame.
//
// and deletes triangle j when o(j) > τ_occ·a(j) (inconsistent: "occluded" in
// the summary) or o(j) + r(j) > τ_red·a(j) (redundant). Defaults: ε = 0.05,
// τ_occ = 0.1, τ_red = 0.99 (thesis). Cost per frame: O(pixels · window).
//
// Dominant planes (optional, §3.2.3 item 1): planes are fitted to the 3D
// vertices of the new tessellation; inlier vertices move along their rays
// onto their plane (ENG: along the ray instead of the orthogonal projection
// (3.3), so that the label image stays valid — as the view-centred model's
// 3D vertices are ray–plane intersections); a triangle whose three vertices
// are inliers of one plane is "in plane". Erratum E5: with the default
// preference kOld, new pixels that land on old in-plane triangles are counted
// separately and delete the new triangle already above the lower thresholds
// plane_tau_occluded / plane_tau_redundant (old plane triangles are
// preferred); with kNew, new in-plane triangles use these thresholds instead
// of τ_occ / τ_red (set them higher to protect new plane triangles).
//
// Layers: a triangle is deleted only when nearly all its pixels are
// redundant, so copies of one surface within ε survive side by side (3.2
// layers on the demo flight); with `consolidate` (default) the tessellate job
// merges them afterwards (layer_consolidation.h) into one layer.
#pragma once

#include "v2m/tessellate/frame.h"
#include "v2m/tessellate/layer_consolidation.h"
#include "v2m/tessellate/planes.h"
#include "v2m/tessellate/rtdqt.h"

#include <cstdint>
#include <deque>
#include <vector>

namespace v2m::tessellate {

enum class PlanePreference { kOld, kNew };

struct LiftOptions {
  int window = 3;               // previous tessellations tested against (thesis 2..5)
  double eps = 0.05;            // ε of Alg. 8.4
  double tau_occluded = 0.1;    // o/a above: inconsistent
  double tau_redundant = 0.99;  // (o + r)/a above: redundant
  int pixel_stride = 1;         // test every stride-th pixel in x and y ("fewer test points")
  bool dominant_planes = false;
  PlaneOptions planes;
  PlanePreference plane_preference = PlanePreference::kOld;
  double plane_tau_occluded = 0.05;
  double plane_tau_redundant = 0.9;
  // Single-layer output (issue 12): the fused mesh's coincident layers are
  // merged once the frames are fused, keeping the most accurate copy
  // (layer_consolidation.h; done by the tessellate job, RunTessellateJob).
  bool consolidate = true;
  LayerConsolidationOptions consolidation;
  void Check() const;  // throws InvalidArgument
};

enum class TriangleFate : std::uint8_t {
  kKept,
  kRedundant,   // removed: already reconstructed
  kOccluded,    // removed: inconsistent (blocks old surfaces; "occluded" counter o)
  kUnreliable,  // removed by the view-centred filter's reliability test
  kUncertain,   // removed by the view-centred filter's uncertainty test
  kNotSurface,  // never part of the mesh (RTDQT dropped it)
};
const char* ToString(TriangleFate fate);

struct LiftCounts {
  std::int32_t area = 0, redundant = 0, occluded = 0;
  std::int32_t redundant_on_plane = 0, occluded_on_plane = 0;  // on old in-plane triangles
};

struct LiftResult {
  std::vector<TriangleFate> fate;   // per triangle of the tessellation
  std::vector<LiftCounts> counts;   // per triangle
  std::vector<std::uint8_t> in_plane;  // per triangle
  std::int64_t kept = 0, redundant = 0, occluded = 0;
  int planes = 0;
  std::int64_t plane_vertices = 0;  // vertices moved onto a dominant plane
};

class LiftFuser {
 public:
  explicit LiftFuser(const LiftOptions& options);

  // Tests `tessellation` (of the frame seen by `geometry`) against the window,
  // then adds it to the window (dropping the oldest). With dominant planes
  // the tessellation's in-plane vertices are moved (hence non-const).
  LiftResult AddFrame(Tessellation& tessellation, const FrameGeometry& geometry, std::uint64_t frame_seed = 0);

  std::size_t window_size() const { return window_.size(); }

 private:
  struct WindowFrame {
    FrameGeometry geometry;
    int width = 0, height = 0;
    std::vector<std::int32_t> labels;
    std::vector<Eigen::Vector3f> planes;  // inverse-depth plane per triangle
    std::vector<std::uint8_t> testable, in_plane;
  };
  LiftOptions o_;
  std::deque<WindowFrame> window_;
};

// Snaps the vertices of surface triangles onto dominant planes (see above);
// returns per triangle 1 when in plane. Used by LiftFuser.
std::vector<std::uint8_t> ApplyDominantPlanes(Tessellation& tessellation, const FrameGeometry& geometry,
                                              const PlaneOptions& options, std::uint64_t seed, int* planes,
                                              std::int64_t* moved);

}  // namespace v2m::tessellate
