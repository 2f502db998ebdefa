// The triangulation prior of a reference frame (dissertation Sec. 4.3.2–4.3.3,
// 4.5.1, 4.5.3; spec §6.2–6.3, §8.1, §8.3.4–8.3.5).
//
// The sparse points visible in I_0 are Delaunay-triangulated in the image
// (OpenCV Subdiv2D). Every pixel inside the convex hull gets the index of its
// triangle (−1 outside; exact edge-function test, top-left fill rule), its
// barycentric coordinates, the interpolated depth
//
//   d_T(x) = U·d_a + V·d_b + W·d_c                                       (4.9)
//
// (or the interpolated inverse depth, exactly planar in 3D, as an option),
// and g(x, T), the distance to the nearest vertex of T. From them:
//
//   E_T(x, j) = A·exp(−g(x, T)/σ) · (−1 + min(|j − j_T(x)| / j0, 1))   (4.21, 4.22)
//
// measured in label units (spec §15 item 17, j0 = 2) and on the integer cost
// scale of the plane sweep (item 16, A = 50 on a 2048 scale ≈ 25 on 1024).
//
// Triangle consistency (§8.3.5): a pixel is consistent when its label is
// ⌊j_T⌋ or ⌊j_T⌋ + 1 (global optimisers; spec item 14) or when
// r(x) = c(x, j*) / min(c(x, ⌊j_T⌋), c(x, ⌊j_T⌋ + 1)) > 0.8 on the data costs
// (local optimiser); a triangle whose share of consistent pixels exceeds γ
// is consistent, and all its pixels take d_T when `snap` is on. Off by
// default: on the synthetic flight (0.5 px noise on the sparse points)
// snapping lowers the textured pixels within 1 % from 94.9 to 94.0 %, and
// snapping only the inconsistent pixels of consistent triangles still
// costs 0.2 points (docs/dense_multiview.md).
//
// Colour correction (§8.1.2): an inconsistent triangle T1 takes the plane of
// the consistent neighbour T2 (sharing a vertex) of smallest RGB-histogram
// distance (4.16) when area(T2) > min_area and dst < max_distance.
#pragma once

#include "v2m/core/projection.h"
#include "v2m/core/types.h"
#include "v2m/dense/cost_volume.h"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace v2m::dense {

struct PriorOptions {
  double amplitude = 25;  // A, cost units of the sweep (cost_scale 1024)
  double sigma = 50;      // σ in pixels; ∞ (inf) = A everywhere in the hull
  double j0 = 2;          // saturation distance in labels
  double gamma = 0.75;    // γ
  bool snap = false;      // consistent triangles take d_T (else they are only counted)
  double r_local = 0.8;   // pixel consistency threshold of the local decision
  bool inverse_depth = false;  // interpolate 1/d (planar) instead of d (4.9)
  // Colour correction of inconsistent triangles (§8.1.2).
  bool colour_correction = false;
  int histogram_bins = 16;
  double correction_min_area = 30;
  double correction_max_distance = 2;  // dst ∈ [0, 2]; the thesis' "< 2" accepts nearly all

  void Check() const;  // InvalidArgument naming the field
};

struct Triangulation {
  int width = 0, height = 0;
  std::vector<Vec2d> vertices;  // image positions in I_0
  std::vector<double> depths;   // vertex depths (4.1)
  std::vector<std::array<int, 3>> triangles;
  // Per pixel (row-major): triangle index (−1 outside the hull), d_T, g.
  std::vector<std::int32_t> label;
  std::vector<float> depth;
  std::vector<float> vertex_distance;

  int Triangle(int x, int y) const { return label[static_cast<std::size_t>(y) * width + x]; }
  double Area(int t) const;
  // d at image point p under the depth plane of triangle t (extrapolates outside t).
  double PlaneDepth(int t, const Vec2d& p, bool inverse_depth) const;
};

// points: image positions and depths of the sparse points seen by I_0 (inside
// the image, depth > 0). Duplicate positions (closer than 0.5 px) keep the
// first. Fewer than 3 distinct points give an empty triangulation (no prior).
Triangulation TriangulateInImage(const std::vector<Vec2d>& points, const std::vector<double>& depths, int width,
                                 int height, bool inverse_depth);

// Adds E_T to the volume in place: costs below kMaxCost get
// max(0, c + round(E_T)). The plane sweep's offset must be ≥ A so that no
// cost is clipped.
void AddPriorTerm(const Triangulation& tri, const PriorOptions& options, const InverseDepthLabels& labels,
                  CostVolume& volume);
// The same on image rows y0 … y1 − 1 held by `rows` (its row 0 is image row
// y0): one band of a source that recomputes its costs.
void AddPriorTermRows(const Triangulation& tri, const PriorOptions& options, const InverseDepthLabels& labels, int y0,
                      int y1, CostVolume& rows);
// The same on the stored labels of a banded volume (banded_volume.h).
class BandedCostVolume;
void AddPriorTerm(const Triangulation& tri, const PriorOptions& options, const InverseDepthLabels& labels,
                  BandedCostVolume& volume);

// Triangle consistency and snapping. labels: the optimiser's integer labels
// (W × H); data: the volume (for the local ratio test; may be null for the
// global label test; when it includes E_T, E_T is subtracted again for r(x)).
// colour: CV_8UC3 of I_0 for the colour correction (may be empty). depth: the depth map (0 = none) to overwrite
// with d_T in consistent triangles (options.snap). Returns the per-triangle flags.
struct ConsistencyResult {
  std::vector<std::uint8_t> consistent;  // per triangle
  long long snapped_pixels = 0;
  int consistent_triangles = 0, corrected_triangles = 0;
};
ConsistencyResult ApplyTriangleConsistency(const Triangulation& tri, const PriorOptions& options,
                                           const std::vector<std::int16_t>& labels, const CostVolume* data,
                                           const InverseDepthLabels& depth_labels, const cv::Mat& colour,
                                           std::vector<float>& depth);

// E_T of one pixel and label (for tests and the ratio test).
double PriorTerm(const PriorOptions& options, double vertex_distance, double label, double prior_label);

}  // namespace v2m::dense

