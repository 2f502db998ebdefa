// Global colour adjustment (seam levelling; the dissertation's Ch. 7 names
// the luminance steps between triangles textured from different images as
// the first weakness of its texturing).
//
// Model (after Waechter et al. 2014, global seam levelling, here in the log
// domain so that an exposure difference is one constant): every vertex v of
// a patch textured from view l gets an offset g(v, l) per channel, added to
// log(1 + colour) of that view's texels; inside a face the offsets are
// interpolated barycentrically. The offsets minimise
//
//   sum_{seam vertices v, views l != l' meeting at v} w_v (g(v,l) − g(v,l') − (f_l'(v) − f_l(v)))²
//     + smoothness · sum_{edges (u,v) of a patch of view l} (g(u,l) − g(v,l))²
//     + prior · sum (g − G_l)²
//
// G_l is one constant per view (its exposure), fitted first over all seam
// rows of the view (the rows' weights w_v below); the per-vertex offsets
// only correct locally around it. The earlier per-patch start with a 1e-6
// pull let offsets drift along chains of small patches whose seams differ by
// misregistration, not exposure: −6 dB on the demo flight's fused mesh
// (25.3 dB against 31.3 dB without adjustment; now 31.2 dB).
//
// where f_l(v) is log(1 + colour) of view l averaged along the seam edges at
// v (samples about a pixel apart, weighted towards v), and w_v = 1, reduced
// to robust_log_difference/|d| for differences |d| beyond it (seams that
// differ by misregistration rather than exposure). Solved by conjugate
// gradients (Jacobi preconditioner, three channels at once, parallel and
// deterministic) for the corrections g − G_l from 0.
#pragma once

#include "v2m/core/triangle_mesh.h"
#include "v2m/texture/adjacency.h"
#include "v2m/texture/texture_options.h"
#include "v2m/texture/texture_view.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace v2m::texture {

struct ColorAdjustmentStats {
  std::size_t variables = 0;         // (vertex, view) pairs
  std::size_t seam_constraints = 0;  // (seam vertex, view pair) rows
  std::size_t patches = 0;
  int iterations = 0;
  double view_offset_rms = 0;  // RMS of the per-view constants (log units)
  double seam_rms_before = 0;  // RMS of the seam differences (log units, all channels)
  double seam_rms_after = 0;   // ... after the adjustment
  double seconds = 0;
};

struct ColorAdjustment {
  // Three per face (corner order), log-domain offsets per channel in the
  // images' channel order (BGR); zero for untextured faces. Empty = none.
  std::vector<Vec3f> corner_offset;
  ColorAdjustmentStats stats;
};

ColorAdjustment ComputeColorAdjustment(const TriangleMesh& mesh, const std::vector<std::int32_t>& label,
                                       const FaceAdjacency& adjacency, const std::vector<TextureView>& views,
                                       const ColorAdjustmentOptions& options);

// Applies a log-domain offset to an 8-bit value: (c + 1)·exp(g) − 1, rounded, clamped.
inline std::uint8_t AdjustChannel(std::uint8_t c, float g) {
  const float v = (static_cast<float>(c) + 1.0f) * std::exp(g) - 1.0f;
  return static_cast<std::uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
}

}  // namespace v2m::texture
