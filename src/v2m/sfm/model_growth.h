// Growing a reconstruction frame by frame by resection (absolute pose of a
// new frame from its tracks that already have a 3D point), the incremental
// step that window merges lack.
//
// Why: a window of 4 frames needs its own relative pose, so it fails where
// the camera turns more than it moves or sees few points (the lab's
// interior: turns of 10–12.6° per keyframe for 0.1 m of travel over plain
// walls and floor at frames 27–37 and 60–72), and the sequence breaks there.
// A frame of such a stretch may still see points that the model triangulated
// from the frames before it, and its pose follows from those 2D–3D matches
// alone: no parallax is needed. (On the interior the correspondences
// themselves run out at 60–65, ~20 per frame pair by KLT or SIFT, so growth
// adds the frames at a segment's edges but does not cross that stretch.)
//
// Of the unregistered frames next to a registered one, the one with the most
// 2D–3D correspondences is tried first (the best-determined resection); a
// frame that fails is tried again after the next success:
//   1. the frame's tracks with a point in the model (2D–3D) are resected by
//      P3P in RANSAC (absolute_pose.h);
//   2. it is accepted only with at least min_inliers inliers making at least
//      min_inlier_ratio of the correspondences, and a turn from its
//      neighbour's pose below max_step_rotation_deg; or, with fewer inliers
//      (down to min_inliers_predicted, at least predicted_inlier_ratio of
//      them), when the pose also agrees with the one predicted by the motion
//      of the two registered frames next to it (rotation within
//      max_prediction_rotation_deg, centre within max_prediction_centre of
//      that step's length) — an independent check a wrong P3P solution from
//      a dozen points does not pass. Otherwise that side stops (the frame
//      stays unregistered with the reason): a wrong pose is never added;
//   3. its inlier observations join their points, the tracks seen in two or
//      more registered frames without a point are triangulated (angle and
//      error tests, triangulation.h), and a bundle adjustment of the frames
//      within `window` of it (the others held constant) makes them agree.
// Deterministic: the RANSAC seed is a function of the seed and the frame.
#pragma once

#include "v2m/sfm/bundle_adjustment.h"
#include "v2m/sfm/feature_tracks.h"
#include "v2m/sfm/reconstruction.h"
#include "v2m/sfm/track_bridging.h"

#include <cstdint>
#include <string>
#include <vector>

namespace v2m::sfm {

struct ModelGrowthOptions {
  double noise_px = 1.0;         // σ of a pixel observation: the RANSAC and triangulation thresholds
  double inlier_sigmas = 3;      // resection inliers within this many σ
  int min_inliers = 20;          // of the resection (the interior's frame 69: 27 of 30)
  double min_inlier_ratio = 0.5;  // inliers / 2D–3D correspondences
  // Fewer inliers, confirmed by the predicted pose (the interior's frame 65:
  // 18 correspondences by tracks and descriptors, 20 SIFT matches with 66).
  int min_inliers_predicted = 12;
  double predicted_inlier_ratio = 0.7;
  double max_prediction_rotation_deg = 3;  // the interior's turn rate changes by ≤ 1.5° per keyframe
  double max_prediction_centre = 0.5;      // × the length of the predicting step
  // Largest turn between a new frame and the registered frame next to it
  // (the interior turns up to 12.6° per keyframe).
  double max_step_rotation_deg = 30;
  double min_triangulation_angle_deg = 1.5;
  int window = 8;  // frames within this distance of a new frame adjusted after its resection
  // With frame images: a frame with fewer 2D–3D correspondences by its
  // tracks than this also gets candidate links between the model's points
  // and its own tracks (track_bridging.h); the links among the resection's
  // inliers join their tracks.
  int bridge_below_correspondences = 150;
  TrackBridgingOptions bridging;
  BundleAdjustmentOptions ba;  // the local BA (window and constant frames set per step)
  std::uint64_t seed = 1;
  void Check() const;  // InvalidArgument naming the field
};

struct GrownFrame {
  int frame = 0;
  int correspondences = 0, inliers = 0;  // 2D–3D, with the candidate links
  int links = 0, joined = 0;             // candidate links; those among the inliers (tracks joined)
  bool registered = false;
  std::string failure;  // why not, when not
};

struct ModelGrowthSummary {
  std::vector<GrownFrame> frames;  // in the order visited
  int added = 0, new_points = 0;
};

// Adds to `model` (its intrinsics, poses and points keyed by track id of
// `tracks`) every frame of `tracks` it can reach by resection. With `grey`
// (the keyframes), tracks are bridged into the frames that have too few
// (JoinTracks: the joined track keeps the point's id, the other is left
// empty). Returns what it tried. InvalidArgument for bad options or a model
// with fewer than two registered frames.
ModelGrowthSummary GrowByResection(Reconstruction& model, TrackSet& tracks, const ModelGrowthOptions& options,
                                   const GreyFrame& grey = {});

}  // namespace v2m::sfm
