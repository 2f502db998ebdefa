// Options of the texturing stage (dissertation Sec. 5.4 and the remedies of
// its Ch. 7), grouped by step. Every field has the default used by
// `video2mesh texture`; TextureOptions::Check() validates all of them.
#pragma once

#include <cstdint>
#include <string>

namespace v2m::texture {

// Which cameras may texture a triangle (visibility.h).
struct VisibilityOptions {
  // The dissertation's "reasonable angle": cos(alpha) >= min_cos_angle, alpha
  // between the face normal and the ray to the camera (spec §6 step 4).
  double min_cos_angle = 0.2;
  // A face that no view sees wholly at min_cos_angle takes the views that
  // see it down to this angle (cos; >= min_cos_angle: off): the texture is
  // stretched, but it is the colour that was seen, where the fill could only
  // guess it from the neighbours (the temple's steep facets, which the ring
  // of cameras sees only at grazing angles).
  double fallback_min_cos = 0.05;
  // Accept faces seen from their back side (for meshes whose orientation
  // is not consistent). Off: the normal must face the camera.
  bool two_sided = false;
  // Occlusion rays: a lattice of points on the face, at most this many
  // pixels apart in the image, plus the centroid (3 vertices + centroid for
  // small faces).
  double sample_spacing_px = 8;
  int max_samples_per_edge = 24;
  // Occlusion rays stop this fraction of their length short of the face: a
  // surface must not occlude itself or its own near copy. The fused mesh
  // sits within the depth maps' uncertainty of the true surface, so a
  // neighbouring face on a curved or noisy patch may rise a little above the
  // ray to a sample point; anything nearer than this margin in front of the
  // face counts as the same surface. 0.005 is the 95th percentile of the
  // demo flight's fused-mesh depth error (median 0.04 %; its depth maps:
  // median 0.08 %, 95th percentile 1 %).
  double occlusion_margin = 0.005;
  // Projections must stay this far inside the image (bilinear look-ups).
  double image_margin_px = 1.0;
  // Depth test against depth maps, when given (spec §6 step 3):
  //   min(min_i |D(P X_i) − d(X_i)|, |D(P G) − d(G)|) < 2·eps·D(P G)
  // eps is LIFT's threshold (dissertation: mostly 0.05).
  double depth_eps = 0.05;
  // The stricter variant: every vertex and the centroid must pass.
  bool depth_strict = false;
  // Photo-consistency (goes beyond the dissertation; against wrong cameras
  // when the geometry misses an occluder): with at least 3 candidate views,
  // drop those whose mean face colour is farther than
  // max(outlier_min_distance, outlier_mad_factor · 1.4826 · MAD) from the
  // per-channel median (grey levels, 0..255).
  bool reject_outliers = true;
  double outlier_min_distance = 40;
  double outlier_mad_factor = 4;
  // At most this many candidate views per face (the largest projections).
  int max_candidates = 24;
};

// Subdivision of faces that no view sees wholly (visibility.h).
struct RefineOptions {
  bool enabled = true;
  // A face that no camera sees wholly, but some camera sees in part, is
  // split 1→4 (neighbours split conformingly) while it is larger than this
  // in a view that sees part of it.
  double min_face_px = 6;
  // A face seen wholly only at a resolution below 1/resolution_ratio of a
  // view that sees part of it is split too (huge faces: the near views
  // texture the pieces they see), while larger than resolution_min_face_px.
  double resolution_ratio = 1.5;
  double resolution_min_face_px = 24;
  int max_level = 16;
  // Refinement stops adding faces beyond input_faces · (1 + max_growth) + 50000,
  // and beyond max_faces in all when max_faces > 0 (the model's face budget:
  // `run` decimates below it and leaves the difference to these splits).
  double max_growth = 4;
  std::int64_t max_faces = 0;
};

enum class ViewSelectionMethod {
  kBest,   // the dissertation: min |G C_k|·(1 − cos alpha) (+ optional neighbour bonus)
  kGraph,  // MRF labelling on the face adjacency graph, alpha-expansion graph cuts
};
// "best" or "graph"; InvalidArgument otherwise.
ViewSelectionMethod ParseViewSelectionMethod(const std::string& text);
const char* ToString(ViewSelectionMethod method);

struct ViewSelectionOptions {
  ViewSelectionMethod method = ViewSelectionMethod::kGraph;
  // kBest: the dissertation's clustering bonus A_tex = neighbour_bonus ·
  // median(c1), applied by region growing (spec §6 step 6). 0 = off.
  double neighbour_bonus = 0;
  // kGraph: energy = sum_f (a_max(f) − a_k(f)) + smoothness · sum_seams len_px(e),
  // a_k = projected area of f in view k (pixels), len_px = seam edge length
  // in pixels of the sharper of the two faces' best views.
  double smoothness = 2;
  int max_cycles = 4;
  // Stop when a whole cycle over the views relabels fewer than this fraction
  // of the textured faces (later cycles change little energy; 0 = until a
  // cycle changes nothing or max_cycles).
  double min_change_fraction = 1e-3;
};

struct ColorAdjustmentOptions {
  bool enabled = true;
  // Weight of the smoothness rows (adjacent vertices of one patch) relative
  // to the seam rows; the seam rows ask the two sides of a seam to agree.
  double smoothness = 0.1;
  // Seam colour differences beyond this (log units) are down-weighted
  // (misregistration rather than exposure).
  // 0.1 (it was 0.5): on the demo flight's fused mesh the seams at rounded
  // roof edges differ by 0.1 ... 0.5 and shifted whole roofs (31.18 ->
  // 31.36 dB; exposure-jitter flight 24.90 -> 25.01 dB).
  double robust_log_difference = 0.1;
  // Weight pulling each vertex's local correction (beyond its view's
  // constant offset) towards 0, relative to a seam row's weight of 1.
  double prior = 1;
  int max_iterations = 400;
  double tolerance = 1e-4;  // relative residual of the conjugate gradients
};

struct AtlasOptions {
  int max_page_size = 8192;  // texture pages are at most this wide and high
  int padding = 4;           // texels of real image content around every patch
  int align = 4;             // patch origins and sizes are multiples of this (mip-friendly)
  double texel_scale = 1.0;  // texels per source pixel (≤ 1 shrinks the atlas)
  // Patches whose faces cover less than this fraction of their rectangle are
  // split (less wasted atlas space).
  double min_fill = 0.3;
};

enum class UntexturedMode {
  kGrey,          // neutral grey, alpha 0.5 (the dissertation)
  kVertexColors,  // per-vertex colours from the views that see the vertex
  kFill,          // textured from a fill page: colours of the views, else pushed from the neighbours (fill.h)
};
// "fill", "grey" or "vertex-colors"; InvalidArgument otherwise.
UntexturedMode ParseUntexturedMode(const std::string& text);
const char* ToString(UntexturedMode mode);

struct TextureOptions {
  VisibilityOptions visibility;
  RefineOptions refine;
  ViewSelectionOptions selection;
  ColorAdjustmentOptions color;
  AtlasOptions atlas;
  UntexturedMode untextured = UntexturedMode::kFill;
  // The texture job (texture_job.h) fails when less than this fraction of the
  // mesh's area is textured from the views: a model that is mostly filled or
  // grey means poses that do not match the images or a mesh where the
  // cameras do not look, and must not pass for a result (0 = no test).
  double min_textured_area = 0.5;

  // Throws InvalidArgument naming the first field outside its range.
  void Check() const;
};

}  // namespace v2m::texture
