// Candidate links between a model's points and the tracks of a frame that
// lost them: guided descriptor matching for resection (model_growth.h).
//
// Why: where the camera moves fast or sees little texture, KLT loses almost
// every track (the lab's interior: 23 of 200 tracks continued from frame 64
// to 65, 20 from 65 to 66, with the sofa in view all along), and the
// descriptor front end matches each image with its next 3 only; a frame
// there has too few tracks with a 3D point to be resected, although its own
// tracks see the same surfaces as the model's points.
//
// How: each model point seen in a reference frame r (registered frames near
// the new frame f) is described there (upright ORB at its observed pixel,
// track_reacquisition.h's DescribePoints); so are the observations in f of
// the tracks that have no point, and fresh Shi–Tomasi corners of f (the
// tracker keeps one corner per grid cell, and the corner it re-detects after
// a loss is rarely the one it lost). A point is matched to the closest track of
// f within search_radius_px of where the predicted pose of f projects it
// (the nearest registered frame's pose moved on by its neighbour's motion),
// if the closest is below max_hamming_distance and below ratio × the second
// closest within the radius. Each track of f and each point is used once
// (the nearest reference frame first). The links are candidates only: the
// resection's RANSAC decides which are right, and only those are joined.
#pragma once

#include "v2m/core/pose.h"
#include "v2m/sfm/feature_tracks.h"
#include "v2m/sfm/reconstruction.h"

#include <opencv2/core.hpp>

#include <functional>
#include <vector>

namespace v2m::sfm {

struct TrackBridgingOptions {
  int reference_frames = 3;        // registered frames described, nearest to f first
  double search_radius_px = 120;   // around the predicted projection (the interior turns ≤ 12.6° ≈ 100 px)
  double ratio = 0.8;              // Lowe's ratio within the radius
  int max_hamming_distance = 70;   // of 256 bits
  int fresh_corners = 1500;        // Shi–Tomasi corners of f besides its tracks (0: none)
  double min_corner_quality = 0.001;  // of the strongest response (corner_grid.h's level for weak texture)
  void Check() const;              // InvalidArgument naming the field
};

struct TrackLink {
  int point_track = 0;   // track id of the model point
  int frame_track = -1;  // track observed in the new frame, without a point; -1: a fresh corner
  Vec2d pixel = Vec2d::Zero();  // in the new frame
  int distance = 0;      // Hamming
};

// The greyscale (CV_8UC1) keyframe of a frame index.
using GreyFrame = std::function<cv::Mat(int frame)>;

// Candidate links for frame f of `tracks` (not registered in `model`), whose
// predicted pose is `predicted`; reference frames are the registered frames
// of `model` nearest to f. A link's two tracks never share a frame.
std::vector<TrackLink> FindTrackLinks(const TrackSet& tracks, const Reconstruction& model, int f,
                                      const Pose& predicted, const GreyFrame& grey,
                                      const TrackBridgingOptions& options);

// Moves the observations of link.frame_track into link.point_track (sorted by
// frame); the frame track is left empty. A fresh corner (frame_track −1)
// becomes the point track's observation in `frame`. InvalidArgument if the
// tracks share a frame.
void JoinTracks(TrackSet& tracks, const TrackLink& link, int frame);

}  // namespace v2m::sfm
