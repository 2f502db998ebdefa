// Feature tracks with exact ground truth, as a KLT tracker would deliver
// them on a synthetic flight (test data for the SfM stages):
//
//   points      samples on the scene surface (synth::SampleSurface), fewer
//               on weakly textured materials (a corner detector finds few
//               corners on asphalt or plain roofs);
//   visibility  a point is observed in a frame when it is in front, projects
//               inside the image (with the camera's distortion), faces the
//               camera, and nothing lies between (Embree ray cast,
//               synth::Renderer::Visible);
//   tracks      a point's visible frames are followed as a KLT tracker does:
//               a track starts where the point comes into view (or is
//               re-detected), is lost in each following frame with
//               probability loss_probability (mean length ≈ 1/p), and after a
//               loss the point is re-detected as a new track after a
//               geometric number of frames (mean 1/redetect_probability);
//               tracks shorter than min_track_length are dropped;
//   noise       every observation is the exact projection + N(0, σ²) per
//               coordinate;
//   outliers    a fraction of the tracks jump onto a wrong point: from a
//               random observation on (not the first), all observations are
//               offset by a fixed 4–30 px vector (inconsistent with any
//               3D point once the camera moves).
// Deterministic for a seed (per-point random streams), whatever the thread
// count.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/sfm/feature_tracks.h"
#include "v2m/synth/flight_path.h"
#include "v2m/synth/renderer.h"
#include "v2m/synth/scene.h"

#include <cstdint>
#include <vector>

namespace v2m::sfm {

struct SyntheticTrackOptions {
  std::int64_t surface_points = 5000;   // samples before the visibility test
  double noise_px = 0.5;
  double outlier_fraction = 0.05;       // of the tracks
  double loss_probability = 0.08;
  double redetect_probability = 0.5;
  int min_track_length = 2;
  double margin_px = 2;
  double weak_texture_weight = 0.1;     // sampling weight of weak materials (others: 1)
  double max_view_angle_deg = 80;       // between the surface normal and the ray to the camera
  // InvalidArgument naming the option when out of range.
  void Check() const;
};

struct SyntheticTracks {
  TrackSet tracks;
  Intrinsics intrinsics;             // exact, with distortion
  std::vector<Pose> poses;           // exact world→camera pose per frame
  std::vector<Vec3d> points;         // per track: its true scene point
  std::vector<std::uint8_t> outlier; // per track: 1 when it jumps onto a wrong point
  std::vector<int> jump;             // per track: index of the first wrong observation (−1 = none)
};

// `poses` (≥ 2) seen through `intrinsics`; `renderer` casts the rays of
// `scene`.
SyntheticTracks MakeSyntheticTracks(const synth::Scene& scene, const synth::Renderer& renderer,
                                    const std::vector<Pose>& poses, const Intrinsics& intrinsics,
                                    const SyntheticTrackOptions& options, std::uint64_t seed);

// A whole synthetic flight: scene, path, camera and tracks.
struct SyntheticFlightOptions {
  synth::SceneKind scene = synth::SceneKind::kUrban;
  std::uint64_t scene_seed = 1;
  synth::FlightOptions flight;  // frames, path, altitude, tilt
  int width = 640, height = 480;
  double fov_deg = 60;          // horizontal
  double k1 = 0, k2 = 0;        // radial distortion of the camera
  SyntheticTrackOptions tracks;
};
SyntheticTracks MakeSyntheticFlight(const SyntheticFlightOptions& options, std::uint64_t seed);

}  // namespace v2m::sfm
