// Camera trajectories over a synthetic scene: orbit, lawnmower and line, at
// a given altitude with a given tilt of the optical axis away from the nadir
// (0 = straight down), and the pinhole intrinsics of the synthetic camera.
//
//   orbit      circle around hints.centre, every camera turned to the centre;
//              radius = altitude·tan(tilt), so that the optical axes meet
//              the ground at the centre (at least 20 % of the extent).
//   lawnmower  parallel strips along x over the hinted extent, joined by
//              half circles; the camera looks ahead (tilted forward).
//   line       a straight line along x through the extent, at a horizontal
//              distance hints.line_offset (or altitude·tan(tilt)) before the
//              centre in −y, looking sideways towards +y.
//   walk       a handheld walk (indoors): once around an ellipse of radii
//              hints.half_extent about hints.centre at eye height `altitude`
//              above it, counter-clockwise, with a swaying step; the camera
//              looks around — its heading swings ±45° about 35° inwards
//              of the direction of walking (three times a loop: from the
//              wall ahead to across the room), its tilt from the nadir
//              varies by ±8° about `tilt`, and it rolls by ±2°.
// Frames are evenly spaced along the path (orbit: by angle).
#pragma once

#include "v2m/core/camera.h"
#include "v2m/synth/scene.h"

#include <string>
#include <vector>

namespace v2m::synth {

enum class PathKind { kOrbit, kLawnmower, kLine, kWalk };
// "orbit", "lawnmower", "line", "walk"; InvalidArgument otherwise.
PathKind ParsePathKind(const std::string& name);
const char* ToString(PathKind kind);

struct FlightOptions {
  PathKind path = PathKind::kOrbit;
  int frames = 60;
  double altitude = 70;       // camera height above the ground (m)
  double tilt_deg = 40;       // optical axis from the nadir, [0, 89]
  double strip_spacing = 0;   // lawnmower: metres between strips (0 = half the image footprint)

  // InvalidArgument naming the option: frames < 2, altitude ≤ 0, tilt
  // outside [0, 89], negative spacing.
  void Check() const;
};

// Square pixels, principal point at the image centre, no distortion.
// InvalidArgument for a non-positive size or a field of view outside (1, 170).
Intrinsics MakeIntrinsics(int width, int height, double horizontal_fov_deg);

// World→camera pose of a camera at `centre` whose optical axis points to the
// horizontal direction `heading_rad` (from +x, counter-clockwise), tilted
// `tilt_rad` from the nadir; image x to the right, y down.
Pose LookPose(const Vec3d& centre, double heading_rad, double tilt_rad);

// Linear in the centre, spherical-linear in the rotation; t ∈ [0, 1].
Pose InterpolatePose(const Pose& a, const Pose& b, double t);

std::vector<Pose> MakeFlightPath(const FlightOptions& options, const ViewHints& hints,
                                 const Intrinsics& intrinsics);

}  // namespace v2m::synth
