// Geometry of consecutive keyframes (§A.3 step 1 of
// spec/sfm-and-range-denoising.md): short sub-reconstructions of the
// keyframe sequence, each in its own frame and scale, which the hierarchical
// merge (§A.3 step 2) joins by their common frames and tracks.
//
// Runs. The sequence is cut into windows of frames_per_run consecutive
// frames, consecutive windows sharing run_overlap frames (default: 4 frames
// i .. i+3 for every i, the base pair up to 3 frames apart; consecutive
// windows share three frames, whose poses the segments check against each
// other, segments.h). The last window ends at the last frame. Triplets (the
// paper's 3-view geometries, the earlier default) fail where a walking
// camera turns more than it moves: on the lab's interior (0.1 m and up to
// 12° per keyframe) their base pairs of 1–2 frames had median triangulation
// angles of 0.3–1°; with 4-frame windows the largest correct segment grew
// from 22 to 29 frames. On the urban flights the errors are the same
// (0.026 / 0.012° against 0.028 / 0.012°); with the lower corner threshold
// (corner_grid.h) the run costs about 20 % more CPU.
// Longer windows are cheaper per frame but, with no BA inside a window,
// less accurate: on the 80-frame urban orbit with the focal length 10 % off,
// 4-frame windows sharing 2 frames gave a median rotation error of 0.27°
// against 0.24° for triplets (centres 0.050 m against 0.029 m), at 15
// against 24 ms of CPU per keyframe.
// Windows are independent (reconstructed in parallel, each with its own
// seed), so the output does not depend on the thread count.
//
// One window:
//   1. base pair: the first pair (i, j), i ascending, then j − i ascending
//      up to max_base_gap, whose relative pose is not degenerate — when
//      (i, i+1) is a pure rotation or too short a baseline, (i, i+2) is
//      tried, and frame i+1 is resected afterwards. Frame i is the identity
//      and |c_j| = 1;
//   2. the tracks seen in the registered frames are triangulated (angle test
//      and angular error test, triangulation.h);
//   3. every other frame of the window is resected (absolute_pose.h) from
//      its tracks that have a point, in window order, and the tracks are
//      triangulated again with the new views;
//   4. refinement_rounds rounds of: each pose but the first base frame's
//      refined on its inlier points, then every track re-triangulated.
// A frame that cannot be registered keeps the reason (the failed base pairs
// or the resection's failure).
#pragma once

#include "v2m/core/camera.h"
#include "v2m/sfm/absolute_pose.h"
#include "v2m/sfm/feature_tracks.h"
#include "v2m/sfm/reconstruction.h"
#include "v2m/sfm/relative_pose.h"
#include "v2m/sfm/triangulation.h"

#include <cstdint>
#include <string>
#include <vector>

namespace v2m::sfm {

struct LocalReconstructionOptions {
  // σ of the pixel observations. Every threshold is a multiple of the
  // angular noise PixelNoiseToAngle(intrinsics, noise_px): RANSAC inliers at
  // relative.ransac.inlier_sigmas / absolute.ransac.inlier_sigmas, points
  // at triangulation_sigmas. The default 1 px leaves room for an initial
  // focal length that is off by ~10 % (a model error the BA removes later).
  double noise_px = 1.0;
  double triangulation_sigmas = 3;
  int frames_per_run = 4;
  int run_overlap = 3;
  int max_base_gap = 3;
  int refinement_rounds = 1;
  // A window that ends with fewer triangulated points is not a
  // reconstruction (its frames are reported unregistered): the merges need
  // common points for the scale and the BA points to adjust, and a pose
  // resting on a handful of points is not one to build on (the lab's
  // interior had windows with 0 and 4 points, on which the merge BA failed).
  int min_points = 20;
  // The noise angles and seeds of these are set from noise_px and seed.
  RelativePoseOptions relative;
  AbsolutePoseOptions absolute;
  TriangulationOptions triangulation;  // max_error_rad set from noise_px × triangulation_sigmas
  std::uint64_t seed = 1;
  // InvalidArgument naming the option when out of range.
  void Check() const;
};

struct FrameRegistration {
  int frame = 0;
  bool registered = false;
  std::string method;       // "base" or "resection"
  int correspondences = 0;  // base: tracks shared with the other base frame; resection: 2D–3D
  int inliers = 0;          // of the relative or absolute pose
  int observations = 0;     // inlier observations of the final points in this frame
  std::string failure;      // why the frame is not registered
};

struct SubReconstruction {
  Reconstruction reconstruction;  // arbitrary frame and scale
  int first_frame = 0, last_frame = 0;  // the window, inclusive
  int base_frame1 = -1, base_frame2 = -1;
  std::vector<std::string> rejected_base_pairs;  // "i-j: reason", in the order tried
  std::vector<FrameRegistration> frames;         // every frame of the window, ascending
  double median_triangulation_angle_deg = 0;     // over the points
  double rms_error_rad = 0;  // angular error of the inlier observations (× focal length ≈ pixels)
  bool ok() const { return reconstruction.poses.size() >= 2; }
};

struct LocalReconstruction {
  std::vector<SubReconstruction> runs;          // ascending first_frame
  std::vector<FrameRegistration> unregistered;  // frames registered in no run, with the reasons
};

// `intrinsics`: the initial camera (InitialIntrinsics). InvalidArgument for
// fewer than 2 frames, an image size that differs from the camera's, or an
// observation whose frame is out of range or out of order.
LocalReconstruction ReconstructLocally(const TrackSet& tracks, const Intrinsics& intrinsics,
                                       const LocalReconstructionOptions& options);

}  // namespace v2m::sfm
