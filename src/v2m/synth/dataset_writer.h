// `video2mesh synth`: renders a synthetic scene along a flight and writes a
// dataset folder with its exact ground truth.
//
//   DIR/dataset.json           what was generated (scene, seed, frames, size,
//                              path, altitude, tilt, noise settings, scene
//                              diagonal, materials, per-frame sky counts,
//                              outlier ids); written last
//   DIR/images/<stem>.png      rendered frames (8-bit RGB)
//   DIR/sparse/                COLMAP text model: the exact cameras and the
//                              SfM-like sparse points (sparse_points.h)
//   DIR/depth/<stem>.depth.bin ground-truth depth (COLMAP float layout,
//                              0 = sky); <stem>.png previews with --previews
//   DIR/gt/mesh.ply            the exact scene surface (interior: the glass
//                              pane included; it is in neither the depth maps
//                              nor gt/points.ply)
//   DIR/gt/labels.txt          material id of every mesh face, one per line
//                              (names in dataset.json "materials")
//   DIR/gt/points.ply          dense surface samples with normals; with
//                              frames, only those seen by ≥ 1 frame, the
//                              confidence holding how many frames see them
//   DIR/gt/weak/<stem>.png     255 where the pixel sees a weakly textured
//                              surface (asphalt, plain flat roofs; interior:
//                              the floor, walls and ceiling)
//   DIR/points.ply             house scene: the noisy, outlier-laden cloud
//                              of the Sec. 6.5.3 experiment (outlier indices
//                              in dataset.json "house.outlier_ids")
//
// Image stems are frame_0000, frame_0001, ... Everything is a function of the
// options (the thread count does not matter).
#pragma once

#include "v2m/synth/flight_path.h"
#include "v2m/synth/point_sampling.h"
#include "v2m/synth/renderer.h"
#include "v2m/synth/scene.h"
#include "v2m/synth/sensor_effects.h"
#include "v2m/synth/sparse_points.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace v2m::synth {

// What a scene uses when --path, --altitude, --tilt or --frames is not given
// (and, in the CLI, --size, --fov and the sensor effects: the interior is a
// handheld phone video, 640 × 360 at 70°, with noise, exposure jitter and
// a mild motion blur; the other scenes are clean 640 × 480 at 60°).
struct SceneDefaults {
  PathKind path = PathKind::kOrbit;
  double altitude = 70;
  double tilt_deg = 40;
  int frames = 60;
  int width = 640, height = 480;
  double fov_deg = 60;
  SensorEffects effects;
};
SceneDefaults DefaultsFor(SceneKind kind);

struct SynthOptions {
  SceneKind scene = SceneKind::kUrban;
  std::uint64_t seed = 1;
  std::optional<int> frames;          // house: 0 = point clouds only
  int width = 640, height = 480;
  double fov_deg = 60;                // horizontal
  std::optional<PathKind> path;
  std::optional<double> altitude, tilt_deg;
  SparseOptions sparse;
  SensorEffects effects;
  RenderOptions render;
  NoisyCloudOptions house;            // house scene: --noise, --outliers, --house-points
  std::int64_t gt_points = 500000;    // dense samples before the visibility filter
  bool previews = false;              // depth/<stem>.png
  std::filesystem::path out;

  int ResolvedFrames() const;
  FlightOptions ResolvedFlight() const;
  // InvalidArgument naming the option: frames < 2 (house: 0 or ≥ 2), size 0,
  // tilt outside [0, 89], no --out, and the checks of the parts.
  void Check() const;
};

struct DatasetSummary {
  int frames = 0;
  std::size_t faces = 0;
  std::size_t sparse_points = 0, sparse_outliers = 0, observations = 0;
  std::size_t gt_points = 0;
  std::int64_t sky_pixels = 0;
  double diagonal = 0;
  double render_seconds = 0;   // rendering + writing the frames
  double total_seconds = 0;
};

std::string ImageStem(int frame);

// Writes the dataset into options.out. Refuses (InvalidArgument) a folder
// that is neither empty nor an earlier (complete or interrupted) synth
// dataset; an earlier dataset's images/, depth/, sparse/ and gt/ are
// replaced. While writing, DIR/.synth-incomplete marks the folder; it goes
// when dataset.json is complete.
DatasetSummary WriteDataset(const SynthOptions& options);

}  // namespace v2m::synth
