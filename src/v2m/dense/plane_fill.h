// Piecewise-planar fill of a depth map (issue 12, the interior's plain walls
// and glossy floor): where the image has too little texture for matching, the
// plane sweep's depths are noisy or wrong, but the depths that the neighbours'
// maps confirm mostly lie on the true surface. Per image segment (the graph
// segmentation of Felzenszwalb & Huttenlocher, OpenCV ximgproc, on the colour
// image) the confirmed depths — of the segment and of its rim, boundary_px
// outside it — are fitted by up to max_planes planes, found one
// after another by RANSAC in the form
//
//   1 / d(x, y) = a·x + b·y + c        (d along the optical axis: a plane in
//                                        space is affine in inverse depth)
//
// an inlier lying within inlier_tolerance (relative) of the plane's depth.
// The first plane must explain at least min_share of the segment's confirmed
// pixels (else the segment is not planar and stays as it is), every further
// plane min_share of those still left. Each pixel of a planar segment then
// takes the plane of the nearest inlier reached inside the segment (a
// breadth-first flood from the inliers, 4-neighbours; the first plane when
// no inlier lies inside the segment) — a confirmed pixel that no plane
// explains only when keep_off_plane is off. Pixels moved off their own depth
// (not confirmed, or confirmed off the plane) get fill_confidence × the mean
// confidence of their plane's inliers: they are an interpolation, not a
// measurement. Plane depths outside [0.5, 2] × the inliers' depth range are
// not used (a grazing plane extrapolated far from its support).
//
// Deterministic: the segmentation is sequential, and each segment's RANSAC
// draws from its own generator seeded by the segment's index.
#pragma once

#include "v2m/core/depth_map.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace v2m::dense {

struct PlaneFillOptions {
  int min_confirmations = 2;      // a depth is reliable when this many neighbours confirm it
  double segment_k = 1000;        // graph segmentation: threshold scale k (larger: larger segments)
  double segment_sigma = 0.8;     // graph segmentation: Gaussian pre-smoothing
  int min_segment = 100;          // graph segmentation: smallest segment (pixels)
  int boundary_px = 2;            // confirmed pixels this far outside a segment support its planes too
  // Planes per segment. More than one lets a segment hold e.g. a table top
  // and the floor, but on the interior's walls the further planes were wrong
  // depths that the neighbours confirm (their maps share the error), and the
  // flood spread them: walls within 5 % 0.60 (3 planes) vs 0.61 (1), frames
  // 12, 45, 88 (docs/dense_multiview.md, "Plain walls").
  int max_planes = 1;
  double inlier_tolerance = 0.01; // relative depth
  int min_inliers = 30;           // confirmed pixels a plane needs
  // Share of the (remaining) confirmed pixels a plane must explain. Interior,
  // frames 12, 45, 88, within 5 % walls / floor / objects (off-plane depths
  // replaced): 0.62 / 0.69 / 0.95 at 0.5, 0.74 / 0.69 / 0.93 at 0.3, 0.82 /
  // 0.65 / 0.93 at 0.2.
  double min_share = 0.3;
  // Confirmed pixels that no plane explains keep their depth (real structure
  // off the plane) — or, false, take the plane too. Interior end to end
  // (graph cut), completeness all 1 / 5 cm, objects 2 / 5 cm, PSNR: kept
  // 0.534 / 0.838, 0.872 / 0.939, 29.5 dB; replaced 0.540 / 0.824, 0.798 /
  // 0.871, 27.2 dB (a table top in the floor's segment is flattened); demo
  // flight (volume fusion) F 0.970 kept vs 0.778 replaced (main 0.963).
  bool keep_off_plane = true;
  // Pixels without a depth take the plane too — or, false, stay empty and
  // the fill only corrects depths. The depth job turns it off when
  // min_contrast declares textureless pixels no data (a black background,
  // a saturated sky): on the Middlebury temple (min_contrast 4, graph cut)
  // planes spread into the background took the object pixels textured from
  // 95.7 % to 85.5 %; kept empty, 97.1 %.
  bool fill_holes = true;
  int iterations = 150;           // RANSAC samples per plane
  double fill_confidence = 0.5;   // confidence of a filled pixel, relative to its plane's inliers
  void Check() const;             // InvalidArgument naming the field
};

struct PlaneFillStats {
  long long segments = 0, planar_segments = 0, planes = 0;
  long long filled = 0;      // pixels that were not confirmed and took a plane's depth
  long long overridden = 0;  // confirmed pixels off the plane that took it (keep_off_plane off)
  long long snapped = 0;     // confirmed inliers moved onto their plane
};

// The graph segmentation FillPlanes uses (segment_sigma, segment_k,
// min_segment): CV_32S labels 0 … n − 1, the image's size.
cv::Mat SegmentImage(const cv::Mat& image, const PlaneFillOptions& options);

// A pixel of a plane's support with its depth before the fill.
struct PixelDepth {
  int x = 0, y = 0;
  float depth = 0;
};

// image: the frame, CV_8UC3 (or CV_8UC1), the depth map's size; confirmations:
// per pixel, how many neighbours confirm its depth (depth_consistency.h).
// filled (optional): set to 1 where a pixel left its own depth for a plane's
// (filled or overridden). plane_support (optional): per plane found, up to
// `support_samples` of its inliers inside its segment, evenly spaced in
// raster order (the world planes of world_plane.h are fitted to them).
PlaneFillStats FillPlanes(const cv::Mat& image, const std::vector<std::uint8_t>& confirmations, DepthMap& depth,
                          const PlaneFillOptions& options, std::vector<std::uint8_t>* filled = nullptr,
                          std::vector<std::vector<PixelDepth>>* plane_support = nullptr, int support_samples = 200);

}  // namespace v2m::dense
