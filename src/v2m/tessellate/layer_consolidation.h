// Consolidation of stacked layers: LIFT's fused mesh made single-layer
// (issue 12, "one surface").
//
// LIFT deletes a new triangle only when ≥ τ_red = 99 % of its pixels are
// already reconstructed, and tests against the window frames' own
// tessellations rather than against what was emitted, so near-coincident
// copies of one surface pile up (3.2 layers on the demo flight). The
// consolidator takes the fused mesh one layer (one reference frame's kept
// triangles) at a time, in stream order, and keeps one copy wherever layers
// coincide — the most accurate one.
//
//   uncertainty   a face f of frame m has σ_f = depth_uncertainty · ‖c_f − C_m‖
//                 (c_f its centroid, C_m the frame's centre): the depth error
//                 of stereo grows with distance;
//   accuracy      q_f = cos θ_f / ‖c_f − C_m‖² (θ_f between its normal and the
//                 ray): its pixel footprint, larger = sampled more finely and
//                 more frontally;
//   coincident    a point p of f is covered by face g of another layer when
//                 their normals are within max_angle of each other (up to
//                 sign) and the line p + t·n_f meets g with |t| ≤ σ_f + σ_g;
//   coverage      of f by a set of faces: the share of 16 area-uniform points
//                 of f (the centroids of its 4×4 midpoint subdivision) that
//                 are covered.
//
// AddLayer(m), with gain = 1 + min_gain: (1) every new face is tested
// against the accepted faces of the earlier layers that are not `gain` times
// less accurate (gain · q_g ≥ q_f: the old copy stays unless the new one is
// clearly better, LIFT's own preference); coverage ≥ `cover` drops it,
// ≤ `keep` keeps it whole, in between it is split into four at its edge
// midpoints and each quarter decided again, down to `max_splits` levels in
// all (the last level keeps a quarter covered less than half). (2) The faces
// of earlier layers near the new faces are tested the same way against the
// new layer's kept faces that are more than `gain` times more accurate, and
// dropped or split in turn — so a much finer copy wins whichever frame came
// first. The margin keeps frames of about equal accuracy (an orbit) from
// replacing each other's faces back and forth, which leaves seams. Splits
// share their midpoint vertices along an edge, so a layer's mesh stays
// connected; vertices shared between layers (LIFT's vertex fusion) are not
// shared in the result.
//
// Streaming: a layer is compared with the accepted mesh only (the fused mesh
// that the sequence keeps anyway, in a hash grid); no depth map, image or
// label image of any frame is held. Deterministic for any thread count: the
// tests of one step run in parallel but read only the state before the step
// and write one slot per face; the results are applied in face order.
#pragma once

#include "v2m/core/triangle_mesh.h"
#include "v2m/core/types.h"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace v2m::tessellate {

struct LayerConsolidationOptions {
  double depth_uncertainty = 0.01;  // σ / distance to the camera (two copies coincide within σ_f + σ_g)
  double max_angle_deg = 30;        // normals closer than this are copies of one surface
  double cover = 0.8;               // coverage from which a face is dropped
  double keep = 0.05;               // coverage up to which a face is kept whole
  int max_splits = 2;               // subdivision levels of partly covered faces, in all (0 = none)
  double min_gain = 1;              // a later copy replaces an earlier one when its q is (1 + this)× larger
  void Check() const;               // throws InvalidArgument naming the field
};

struct LayerConsolidationStats {
  std::int64_t layers = 0;
  std::int64_t faces_in = 0, faces_out = 0;
  std::int64_t new_dropped = 0, new_split = 0;  // new faces dropped / split (step 1)
  std::int64_t old_dropped = 0, old_split = 0;  // earlier faces replaced by more accurate ones (step 2)
  double area_in = 0, area_out = 0;
  double seconds = 0;
};
nlohmann::json ToJson(const LayerConsolidationStats& stats);

class LayerConsolidator {
 public:
  explicit LayerConsolidator(const LayerConsolidationOptions& options);
  ~LayerConsolidator();

  // Adds one layer: `mesh` (its faces; colours optional, all layers alike)
  // seen from the camera centre `center`. `layer` is the id the result's
  // faces carry; layers must come in increasing id. Throws InvalidArgument
  // for a layer id out of order or a mesh with bad indices.
  void AddLayer(const TriangleMesh& mesh, std::int32_t layer, const Vec3d& center);

  // The accepted faces (unused vertices dropped) with their layer ids.
  TriangleMesh Mesh(std::vector<std::int32_t>* face_layer) const;
  LayerConsolidationStats stats() const;  // faces_out / area_out: the accepted faces now

 private:
  struct State;
  LayerConsolidationOptions o_;
  std::unique_ptr<State> s_;
  LayerConsolidationStats stats_;
};

// A fused mesh whose faces carry their layer (face_layer[i] ≥ 0, the frame's
// index into `layer_center`): the layers fed to a LayerConsolidator in
// increasing id. Throws InvalidArgument on a size mismatch or a layer id
// without a centre.
TriangleMesh ConsolidateLayers(const TriangleMesh& mesh, const std::vector<std::int32_t>& face_layer,
                               const std::vector<Vec3d>& layer_center, const LayerConsolidationOptions& options,
                               std::vector<std::int32_t>* out_face_layer, LayerConsolidationStats* stats);

}  // namespace v2m::tessellate
