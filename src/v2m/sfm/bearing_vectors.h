// Pixels → bearing vectors: the unit ray of an observation in the camera
// frame. Everything after this file (relative and absolute pose,
// triangulation, local reconstruction) works on bearings only, so that
// another central camera model plugs in here and nowhere else.
//
// Also the initial camera of self-calibration: a focal length guess, the
// principal point at the image centre, no distortion.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/core/types.h"
#include "v2m/sfm/feature_tracks.h"

#include <optional>
#include <vector>

namespace v2m::sfm {

// Unit ray through `pixel` (undistorted through the Brown model).
// GeometryError when the undistortion does not converge.
Vec3d PixelToBearing(const Intrinsics& intrinsics, const Vec2d& pixel);

// The angular noise of a pixel noise σ_px (§A.2: σ_ang = σ_px / (dρ/dθ)):
// σ_px / f with f = √(fx·fy), the angle a pixel subtends at the principal
// point (off-axis pixels subtend less, so this is the larger value).
double PixelNoiseToAngle(const Intrinsics& intrinsics, double sigma_px);

// Angle between two vectors in radians, accurate near 0 and π.
double AngleBetween(const Vec3d& a, const Vec3d& b);

// COLMAP's prior focal length for a camera without EXIF data
// (ImageReaderOptions::default_focal_length_factor): 1.2 × the larger
// image side, i.e. a horizontal field of view of about 45° for a landscape
// image.
constexpr double kDefaultFocalFactor = 1.2;

// The initial intrinsics: fx = fy = focal_px (default kDefaultFocalFactor ×
// max(width, height)), principal point at the image centre ((w−1)/2,
// (h−1)/2 in this project's pixel convention), no skew, no distortion.
// InvalidArgument for a non-positive size or a focal length that is not
// finite and positive.
Intrinsics InitialIntrinsics(int width, int height, std::optional<double> focal_px = std::nullopt);

// bearings[t][k] = the bearing of tracks[t].observations[k].
// GeometryError naming the track and frame when a pixel cannot be undistorted.
std::vector<std::vector<Vec3d>> TrackBearings(const TrackSet& tracks, const Intrinsics& intrinsics);

}  // namespace v2m::sfm
