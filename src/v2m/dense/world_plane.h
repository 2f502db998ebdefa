// World planes shared by the frames that see them (issue 12, the interior's
// plain walls). The per-frame plane fill (plane_fill.h) finds each segment's
// plane from that frame's confirmed depths alone; on a plain wall those
// include coherent wrong patches that the neighbours share, and a segment
// whose own plane fails the share test keeps its noisy depths. A wall is one
// plane in space, found by many frames from many viewpoints, so:
//
// 1. ClusterWorldPlanes: every frame's planes, back-projected to world
//    points (their inliers), are clustered — normals within max_angle_deg,
//    the support's median distance within tolerance × its median depth —
//    and each cluster refitted (least squares, orthogonal distances) on the
//    points of all its members that lie within that distance. Clusters found
//    by fewer than min_frames frames are dropped: a wrong patch is shared by
//    a few neighbouring views, a wall by the frames all round the room.
// 2. ApplyWorldPlanes, per frame: a segment whose depths the best world
//    plane explains by min_share (within assign_tolerance, seen from its
//    front) gets as candidates every plane explaining candidate_share of
//    them; each of its pixels where the image is flat (grey-level deviation
//    over contrast_window² pixels below flat_contrast) takes the candidate
//    whose agreeing depths in the segment are nearest in the image — snapped
//    when its own depth agreed, replaced otherwise. Nearest support, since
//    the planes are unbounded: a table top's plane passes over the whole
//    floor, the back wall's continues behind the side wall where one plain
//    segment spans a corner (taking the first hit along the ray instead
//    made the interior's floor too near: within 1 % 0.69 → 0.40). Only flat
//    pixels: on the interior's walls the wrong depths are flat (the plaster
//    is at the noise level), while an object in front of a wall or on the
//    floor has texture, and its matched depth stands. The pixels that took
//    a plane are exempt from the fill's neighbour check (depth_job.cc).
//
// Deterministic: the clustering is sequential over the hypotheses in the
// order given (sorted by support, ties by that order), the per-frame step
// reads only its own frame.
#pragma once

#include "v2m/core/depth_map.h"
#include "v2m/core/types.h"
#include "v2m/dense/plane_fill.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace v2m::dense {

struct WorldPlaneOptions {
  double max_angle_deg = 3;        // a frame's plane joins a world plane: normals within this angle …
  double tolerance = 0.01;         // … and its support's median distance within this × its median depth
  int min_frames = 5;              // a world plane is used when this many frames found it
  double assign_tolerance = 0.02;  // a pixel's depth agrees with a plane within this (relative)
  double min_share = 0.3;          // share of a segment's depths its best world plane must explain
  double candidate_share = 0.05;   // share that makes a plane one of the segment's candidates
  int min_pixels = 30;             // and at least this many of them
  double flat_contrast = 2;        // grey-level deviation below which a pixel takes its plane
  int contrast_window = 11;        // … over this many pixels square
  int support_samples = 200;       // inliers per frame plane kept for the clustering
  void Check() const;              // InvalidArgument naming the field
};

struct WorldPlane {
  Vec3d normal = Vec3d::UnitZ();  // unit, towards the cameras that found it
  double offset = 0;              // normal · X = offset
  int frames = 0;                 // distinct frames whose planes joined it
  long long points = 0;           // support points it was refitted on
  double SignedDistance(const Vec3d& X) const { return normal.dot(X) - offset; }
};

// One frame's plane: its support in world coordinates.
struct PlaneHypothesis {
  int frame = 0;
  Vec3d camera = Vec3d::Zero();  // the frame's camera centre
  double depth = 0;              // median depth of the support in that frame
  std::vector<Vec3d> points;
};

// The hypothesis of a plane FillPlanes found in a frame of camera P (its
// plane_support); empty points when the support has fewer than 3 pixels.
PlaneHypothesis HypothesisFromSupport(int frame, const Mat34d& P, const std::vector<PixelDepth>& support);

// The world planes found by at least min_frames frames, most supported first.
std::vector<WorldPlane> ClusterWorldPlanes(const std::vector<PlaneHypothesis>& hypotheses,
                                           const WorldPlaneOptions& options);

struct WorldFillStats {
  long long segments = 0, assigned_segments = 0;
  long long snapped = 0;   // depths within assign_tolerance moved onto the plane
  long long replaced = 0;  // flat pixels off the plane (or without a depth, with fill_holes) that took it
};

// Gives the flat pixels of each segment of the frame (SegmentImage with
// `segmentation`) their world plane as above. `segmentation.fill_holes` off: pixels without a depth
// stay empty; replaced pixels get segmentation.fill_confidence × the mean
// confidence of the segment's agreeing pixels. on_plane (optional, the map's
// size): set to 1 where a pixel now lies on its world plane (snapped or
// replaced), else left as it is.
WorldFillStats ApplyWorldPlanes(const cv::Mat& image, const Mat34d& P, const std::vector<WorldPlane>& planes,
                                DepthMap& depth, const WorldPlaneOptions& options,
                                const PlaneFillOptions& segmentation, std::vector<std::uint8_t>* on_plane = nullptr);

}  // namespace v2m::dense
