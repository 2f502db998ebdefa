// Structure from motion of a keyframe sequence, end to end (spec
// §A.3): KLT tracks (klt_tracker.h), or descriptor tracks for an image set
// that is not a video (sfm_front_end.h) → geometry of consecutive keyframes
// (local_reconstruction.h) → hierarchical merge with bundle adjustment and
// self-calibration (hierarchical_sfm.h) → a COLMAP text model in the sparse
// stage's layout, so that `depth` and every later stage read it unchanged.
//
// Breaks: sub-reconstructions that share no frame with the previous ones, or
// fewer than 5 points seen in a shared frame (a cut, a stretch without
// texture or parallax), start a new segment; a segment whose bundle
// adjustment fails (sub-reconstructions too weak to adjust) is left out, its
// frames unregistered with the reason. Each
// segment is merged on its own; the one with the most registered frames is
// the model (OUT/cameras.txt, images.txt, points3D.txt), the others go to
// OUT/segments/<k>/ with a warning — never silently joined into one wrong
// model. Frames registered in no segment are listed in sfm.json with the
// reason.
//
// Scale: monocular SfM fixes the model only up to a similarity; the model is
// in the first sub-reconstruction's frame, with the distance between its two
// base cameras as the unit (sfm.json says so).
#pragma once

#include "v2m/core/sparse_model.h"
#include "v2m/sfm/hierarchical_sfm.h"
#include "v2m/sfm/focal_search.h"
#include "v2m/sfm/klt_tracker.h"
#include "v2m/sfm/segments.h"
#include "v2m/sfm/local_reconstruction.h"
#include "v2m/sfm/model_growth.h"
#include "v2m/sfm/sfm_front_end.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <optional>
#include <vector>

namespace v2m::sfm {

struct SfmJobOptions {
  SfmJobOptions() { HoldIntrinsics(false, false); }
  // Which of the camera's parameters self-calibration refines besides f: the
  // principal point stays at the image centre by default, as in COLMAP
  // (refine_principal_point = false): on a flight at constant tilt it trades
  // off against the focal length and the tilt (on the demo orbit, refining
  // it moved cy by 120 px, σ 11 px, and the focal length by 35 %). k1, k2
  // stay 0 by default because the later stages (tessellate) need pinhole
  // frames and the keyframes are not undistorted yet.
  void HoldIntrinsics(bool refine_principal_point, bool refine_distortion);
  TrackerOptions tracker;
  // KLT along a video or descriptor matches between the images of a set
  // (auto by default: sfm_front_end.h).
  FrontEndOptions front_end;
  LocalReconstructionOptions local;
  // Which sub-reconstructions are merged, where the sequence breaks.
  SegmentOptions segments;
  HierarchicalSfmOptions global;
  // After the merges, the largest segment grows by resecting the frames next
  // to it (model_growth.h), through the stretches where windows failed and
  // into the other segments' frames; then steps 3–4 run again on it. A
  // segment all of whose frames the model then registers is absorbed.
  bool grow = true;
  ModelGrowthOptions growth;
  // The focal length guess in pixels that self-calibration starts from;
  // empty = kDefaultFocalFactor × the larger image side (COLMAP's prior).
  std::optional<double> focal_px;
  // Without focal_px (and with the intrinsics refined), the initial focal
  // length is searched on the tracks first (focal_search.h).
  FocalSearchOptions focal_search;
  // Poses known for some frames, by frame file name (ground truth, or a
  // survey): the model is moved onto them by the 7-DoF similarity of the
  // camera centres (which also gives it their scale), and sfm.json reports
  // the pose errors after the alignment. At least 3 registered frames with
  // non-collinear centres must have one.
  std::map<std::string, Pose> reference_poses;
  // Or a known distance between the camera centres of two frames (by file
  // name; a baseline measured on site, or from two GPS fixes): the model is
  // scaled about its origin so that the two centres are `distance` apart, in
  // the user's unit. Exclusive with reference_poses.
  struct KnownDistance {
    std::string frame_a, frame_b;
    double distance = 0;
  };
  std::optional<KnownDistance> known_distance;
  void Check() const;  // InvalidArgument naming the field
};

// `frames`: the keyframes in sequence order (at least two, all of one size).
// Writes OUT/cameras.txt, images.txt, points3D.txt (COLMAP text; image names
// are the frames' file names), OUT/sfm.json (returned) and OUT/segments/<k>/
// for the other segments. InvalidArgument for fewer than two frames,
// GeometryError (naming the frames and the reasons) when no two keyframes can
// be reconstructed: no motion, no texture.
nlohmann::json RunSfmJob(const std::vector<std::filesystem::path>& frames, const SfmJobOptions& options,
                         const std::filesystem::path& out);

// The reconstruction as a COLMAP model: camera 1 (the simplest COLMAP model
// for the intrinsics), image id = frame index + 1 named frame_names[frame],
// point id = track id + 1 with its inlier observations and the track's colour.
SparseModel ToSparseModel(const Reconstruction& reconstruction, const TrackSet& tracks);

}  // namespace v2m::sfm
