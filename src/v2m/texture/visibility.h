// Which views may texture a triangle (dissertation Sec. 5.4 steps 1-4, made
// exact by ray casting), and the subdivision of faces that no view sees
// wholly.
//
// A view k sees face T wholly when
//   1. the three vertices lie in front of the camera and project inside the
//      image (at least image_margin_px from its border);
//   2. the face turns towards the camera at a reasonable angle:
//      cos(alpha) = n_T · (C_k − G) / |C_k − G| >= min_cos_angle
//      (|cos| with two_sided); a face that no view sees so gets the views
//      down to fallback_min_cos instead;
//   3. no surface of the mesh lies between C_k and any of a lattice of
//      points on T (the vertices, the centroid and, for faces larger than
//      sample_spacing_px in the image, interior points at most that far
//      apart): one Embree occlusion ray per point, stopped
//      occlusion_margin of its length short of the face;
//   4. when the view has a depth map, the dissertation's 2·eps test passes
//      (texture_options.h; nearest depth pixel) over the samples that have a
//      depth; with none (the map has no depth under the face), step 3 decides,
//      but only when no other view's depth map confirms the face.
// Candidates that pass are then checked for photo-consistency (mean face
// colour against the median of the candidates) and capped at
// max_candidates (the largest projections).
//
// Partial views: a view in which the face's part inside the view frustum
// (the triangle clipped in 3D against the near plane and the four image
// planes) faces the camera and at least one of a few sample points of that
// part is unoccluded.
//
// Refinement (RefineOptions): a face with no whole view but a partial one
// larger than min_face_px, or whose best partial view has more than
// resolution_ratio times the resolution (pixels per metre) of its best whole
// view, is split 1→4 (subdivision.h, conforming) and its pieces are tested
// again, up to max_level times. Rays are cast against the input mesh: the
// pieces lie on it. Faces still seen by no view wholly are left untextured
// (grey or vertex colours); partly_seen marks those some view sees in part.
#pragma once

#include "v2m/core/triangle_mesh.h"
#include "v2m/texture/ray_caster.h"
#include "v2m/texture/texture_options.h"
#include "v2m/texture/texture_view.h"

#include <cstdint>
#include <span>
#include <vector>

namespace v2m::texture {

// One view that sees a face wholly, with what view selection needs.
struct ViewCandidate {
  std::uint32_t view = 0;
  float area_px = 0;  // projected area of the face in the view (pixels²)
  float c1 = 0;       // the dissertation's score |G C_k|·(1 − cos alpha) (scene units)
};

// Candidate lists of all faces, compressed (CSR), each sorted by view.
struct FaceCandidates {
  std::vector<std::uint64_t> offsets{0};  // faces + 1
  std::vector<ViewCandidate> entries;

  std::size_t faces() const { return offsets.size() - 1; }
  std::span<const ViewCandidate> of(std::size_t face) const {
    return {entries.data() + offsets[face], static_cast<std::size_t>(offsets[face + 1] - offsets[face])};
  }
  std::size_t bytes() const { return offsets.size() * sizeof(std::uint64_t) + entries.size() * sizeof(ViewCandidate); }
};

struct VisibilityStats {
  std::size_t input_faces = 0, faces = 0;     // before / after refinement
  std::size_t split_faces = 0;                // faces replaced by pieces
  int levels = 0;                             // refinement rounds that split something
  bool budget_reached = false;                // refinement stopped by max_growth
  std::size_t wholly_seen = 0;                // faces with >= 1 candidate
  std::size_t partly_seen = 0;                // no candidate, but seen in part
  std::size_t unseen = 0;                     // seen by no view at all
  std::size_t candidates = 0;                 // (face, view) pairs kept
  std::size_t rejected_occluded = 0;          // whole-view tests failed by occlusion rays
  std::size_t rejected_depth = 0;             // ... by the depth test
  std::size_t rejected_photo = 0;             // ... by photo-consistency
  std::size_t rejected_capped = 0;            // beyond max_candidates
  std::size_t without_depth = 0;              // candidates whose view's depth map has no depth under the face
  std::size_t rejected_unconfirmed = 0;       // views without depth under a face that another view's depth confirms
  std::size_t grazing = 0;                    // candidates at the fallback angle (no view at min_cos_angle)
  std::uint64_t rays = 0;                     // occlusion rays cast
  double seconds = 0;
};

struct VisibleMesh {
  TriangleMesh mesh;                       // the input mesh, refined (no UVs)
  std::vector<std::uint32_t> source_face;  // per face: the input face it lies in
  std::vector<std::uint8_t> partly_seen;   // per face: no candidate but seen in part
  FaceCandidates candidates;               // per face: the views that see it wholly
  VisibilityStats stats;
};

// The visibility test of one face against every view (exposed for tests and
// for ComputeVisibility's workers). Thread-safe; keeps no per-call state.
class FaceViewTester {
 public:
  // `views` and `caster` must outlive the tester; `scene_scale` (e.g. the
  // mesh's bounding-box diagonal) sets the near-plane distance 1e-6·scale.
  FaceViewTester(const std::vector<TextureView>& views, const RayCaster& caster, const VisibilityOptions& options,
                 double scene_scale);
  ~FaceViewTester();

  struct Result {
    std::vector<ViewCandidate> candidates;  // sorted by view
    bool partly_seen = false;               // some view sees part of the face (whole views included)
    float max_partial_extent_px = 0;        // largest extent (px) among views that see only part of it
    // Largest extent (px) among views that see only part of the face at more
    // than resolution_ratio times its best whole resolution.
    float sharper_partial_extent_px = 0;
    std::uint32_t rays = 0, rejected_occluded = 0, rejected_depth = 0, rejected_photo = 0, rejected_capped = 0;
    std::uint32_t without_depth = 0;         // candidates accepted on the rays alone (no depth under the face)
    std::uint32_t rejected_unconfirmed = 0;  // no depth under the face, and another view's depth confirms it
    std::uint32_t grazing = 0;               // candidates at the fallback angle
  };
  // Reuses `result`'s storage. `resolution_ratio` as in RefineOptions.
  void Test(const Vec3d& a, const Vec3d& b, const Vec3d& c, double resolution_ratio, Result* result) const;

 private:
  struct Impl;
  Impl* impl_;
};

// The views that see each face wholly, with refinement of faces that no view
// sees wholly. Throws GeometryError for a mesh without faces; views are
// checked with CheckViews.
VisibleMesh ComputeVisibility(const TriangleMesh& mesh, const std::vector<TextureView>& views,
                              const RayCaster& caster, const VisibilityOptions& visibility,
                              const RefineOptions& refine);

}  // namespace v2m::texture
