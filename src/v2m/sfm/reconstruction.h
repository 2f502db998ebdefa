// The state of structure from motion: one camera shared by every frame of
// the sequence (self-calibrated), the poses of the registered frames, and the
// triangulated tracks. Sub-sequence reconstructions and the whole-sequence
// result have the same type, so the hierarchical merge (§A.3 step 2 of
// spec/sfm-and-range-denoising.md) takes two and returns one.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/core/pose.h"
#include "v2m/sfm/feature_tracks.h"

#include <map>
#include <vector>

namespace v2m::sfm {

struct ReconstructedPoint {
  Vec3d xyz = Vec3d::Zero();  // world coordinates
  // The track's observations that agree with the point (inliers), in
  // registered frames only; a subset of TrackSet::tracks[id].observations.
  std::vector<Observation> observations;
};

struct Reconstruction {
  Intrinsics intrinsics;       // shared by all frames (constant over the sequence)
  std::map<int, Pose> poses;   // frame index → world→camera pose; registered frames only
  std::map<int, ReconstructedPoint> points;  // track id → point
};

}  // namespace v2m::sfm
