// Points on the exact scene surface: dense ground-truth samples
// (gt/points.ply) and the noisy house point clouds of the dissertation's
// Sec. 6.5.3 experiment.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/core/depth_map.h"
#include "v2m/core/point_cloud.h"
#include "v2m/synth/scene.h"

#include <cstdint>
#include <vector>

namespace v2m::synth {

struct SurfaceSamples {
  PointCloud cloud;               // positions + unit normals
  std::vector<std::int32_t> face; // face each sample lies on
};

// `count` points distributed over the faces in proportion to area ×
// weight[material] (hidden and transparent materials and faces whose centroid lies outside
// `clip` are skipped). Deterministic for a seed.
SurfaceSamples SampleSurface(const Scene& scene, std::int64_t count, const std::vector<double>& material_weight,
                             const BoundingBox& clip, std::uint64_t seed);

class Renderer;

// Adds 1 to counts[i] for each sample the frame sees: in front, inside the
// image and not occluded. The frame's depth map decides the clear cases (a
// depth pixel around the projection within 0.1 % of the sample's depth:
// seen; all four nearer by more than 5 %: hidden); the others are decided by
// an exact ray cast. Called once per frame, so the depth maps need not be
// kept; samples seen by no frame can then be dropped with KeepVisible.
void AddViews(const SurfaceSamples& samples, const Camera& camera, const DepthMap& depth, const Renderer& renderer,
              std::vector<int>& counts);
// Keeps the samples with count ≥ 1 and stores the count as their confidence.
SurfaceSamples KeepVisible(const SurfaceSamples& samples, const std::vector<int>& counts);

struct NoisyCloudOptions {
  std::int64_t count = 30000;     // points before outliers replace some
  double noise = 0.05;            // σ of N(0, σ²) per coordinate (and per normal component)
  double outlier_fraction = 0.01; // replaced by uniform points in the bounding box
  // InvalidArgument naming the option when out of range.
  void Check() const;
};

struct NoisyCloud {
  PointCloud cloud;                      // positions + (noisy) unit normals
  std::vector<std::uint32_t> outliers;   // indices into cloud, sorted
  std::vector<std::int32_t> face;        // true face of each inlier, −1 for outliers
};

// The house experiment: area-proportional samples with a per-region density
// (material_weight, e.g. 1:4 between regions), Gaussian noise on every
// coordinate, and round(fraction·count) points replaced by uniform points
// in the bounding box of the scene's ROI.
NoisyCloud MakeNoisyCloud(const Scene& scene, const NoisyCloudOptions& options,
                          const std::vector<double>& material_weight, std::uint64_t seed);

// Density weights of the house regions: ground 1, walls 2, roof 4,
// underside 1, edges 2 (by material name; 1 for anything else).
std::vector<double> HouseDensityWeights(const Scene& scene);

}  // namespace v2m::synth
