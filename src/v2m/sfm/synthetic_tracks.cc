#include "v2m/sfm/synthetic_tracks.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/synth/point_sampling.h"
#include "v2m/synth/random.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace v2m::sfm {
namespace {

constexpr double kPi = 3.14159265358979323846;

void CheckProbability(double p, const char* name, bool allow_zero) {
  if (!(p <= 1 && (allow_zero ? p >= 0 : p > 0)))
    throw InvalidArgument(std::string("synthetic tracks: ") + name + " " + std::to_string(p) + ": expected a value in " +
                          (allow_zero ? "[0, 1]" : "(0, 1]"));
}

// Whether `frame` observes the surface point (x, normal n), and where.
bool Observe(const Camera& camera, const Vec3d& x, const Vec3d& n, const synth::Renderer& renderer,
             const SyntheticTrackOptions& o, Vec2d& pixel) {
  const Vec3d pc = camera.pose.Transform(x);
  if (!(pc.z() > 0)) return false;
  const Vec2d undistorted(pc.x() / pc.z(), pc.y() / pc.z());
  if (!camera.intrinsics.OnValidBranch(undistorted)) return false;
  pixel = camera.intrinsics.Project(pc);
  if (!camera.intrinsics.InImage(pixel, o.margin_px)) return false;
  const Vec3d centre = camera.pose.Center();
  const Vec3d to_camera = (centre - x).normalized();
  if (to_camera.dot(n) < std::cos(o.max_view_angle_deg * kPi / 180)) return false;
  return renderer.Visible(centre, x);
}

struct PointTracks {
  std::vector<Track> tracks;
  std::vector<int> jump;
};

// The KLT-like tracks of one point from its exact projections (`seen[f]`).
PointTracks SimulateTracks(const std::vector<std::uint8_t>& seen, const std::vector<Vec2d>& exact,
                           const Intrinsics& K, const SyntheticTrackOptions& o, synth::Rng& rng) {
  PointTracks out;
  const int n = static_cast<int>(seen.size());
  int f = 0;
  while (f < n) {
    if (!seen[f]) {
      ++f;
      continue;
    }
    Track track;
    do {
      track.observations.push_back({f, exact[f] + o.noise_px * Vec2d(rng.Normal(), rng.Normal())});
      ++f;
    } while (f < n && seen[f] && !rng.Bernoulli(o.loss_probability));
    // Lost while visible: re-detected after a while.
    while (f < n && seen[f] && !rng.Bernoulli(o.redetect_probability)) ++f;
    int jump = -1;
    const int length = static_cast<int>(track.observations.size());
    if (length >= 2 && rng.Bernoulli(o.outlier_fraction)) {
      jump = rng.UniformInt(1, length - 1);
      const double angle = rng.Uniform(0, 2 * kPi), size = rng.Uniform(4, 30);
      const Vec2d offset = size * Vec2d(std::cos(angle), std::sin(angle));
      std::vector<Observation> kept(track.observations.begin(), track.observations.begin() + jump);
      for (int k = jump; k < length; ++k) {
        const Vec2d moved = track.observations[k].pixel + offset;
        if (!K.InImage(moved, o.margin_px)) break;  // the wrong point left the image: the track ends
        kept.push_back({track.observations[k].frame, moved});
      }
      if (static_cast<int>(kept.size()) == jump) jump = -1;
      track.observations = kept;
    }
    if (static_cast<int>(track.observations.size()) < o.min_track_length) continue;
    track.color = Rgb8(128, 128, 128);
    out.tracks.push_back(std::move(track));
    out.jump.push_back(jump);
  }
  return out;
}

}  // namespace

void SyntheticTrackOptions::Check() const {
  if (surface_points < 1) throw InvalidArgument("synthetic tracks: surface points must be at least 1");
  if (!(noise_px >= 0) || !std::isfinite(noise_px))
    throw InvalidArgument("synthetic tracks: noise " + std::to_string(noise_px) + " px: expected a finite value >= 0");
  CheckProbability(outlier_fraction, "outlier fraction", true);
  CheckProbability(loss_probability, "loss probability", true);
  CheckProbability(redetect_probability, "re-detection probability", false);
  if (min_track_length < 2) throw InvalidArgument("synthetic tracks: minimum track length must be at least 2");
  if (!(margin_px >= 0)) throw InvalidArgument("synthetic tracks: margin must be >= 0");
  if (!(weak_texture_weight >= 0)) throw InvalidArgument("synthetic tracks: weak texture weight must be >= 0");
  if (!(max_view_angle_deg > 0 && max_view_angle_deg <= 90))
    throw InvalidArgument("synthetic tracks: view angle must lie in (0, 90]");
}

SyntheticTracks MakeSyntheticTracks(const synth::Scene& scene, const synth::Renderer& renderer,
                                    const std::vector<Pose>& poses, const Intrinsics& intrinsics,
                                    const SyntheticTrackOptions& options, std::uint64_t seed) {
  options.Check();
  intrinsics.Validate("synthetic tracks camera");
  if (poses.size() < 2) throw InvalidArgument("synthetic tracks: " + std::to_string(poses.size()) + " poses: expected at least 2");
  std::vector<double> weight(scene.materials.size(), 1.0);
  for (std::size_t m = 0; m < weight.size(); ++m)
    if (scene.materials[m].weak) weight[m] = options.weak_texture_weight;
  const synth::SurfaceSamples samples =
      synth::SampleSurface(scene, options.surface_points, weight, scene.roi, synth::HashCombine(seed, 0x5a3d1e));
  const auto m = static_cast<std::int64_t>(samples.cloud.positions.size());
  const int n = static_cast<int>(poses.size());

  std::vector<PointTracks> per_point(m);
  ParallelFor(0, m, [&](std::int64_t i0, std::int64_t i1) {
    for (std::int64_t i = i0; i < i1; ++i) {
      const Vec3d x = samples.cloud.positions[i].cast<double>();
      const Vec3d normal = samples.cloud.normals[i].cast<double>();
      std::vector<std::uint8_t> seen(n, 0);
      std::vector<Vec2d> exact(n, Vec2d::Zero());
      for (int f = 0; f < n; ++f) seen[f] = Observe({intrinsics, poses[f]}, x, normal, renderer, options, exact[f]);
      synth::Rng rng(seed, synth::HashCombine(0x7acc5, static_cast<std::uint64_t>(i)));
      per_point[i] = SimulateTracks(seen, exact, intrinsics, options, rng);
    }
  }, 64);

  SyntheticTracks out;
  out.intrinsics = intrinsics;
  out.poses = poses;
  out.tracks.width = intrinsics.width;
  out.tracks.height = intrinsics.height;
  for (int f = 0; f < n; ++f) {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%04d.png", f);
    out.tracks.frame_names.push_back(name);
  }
  for (std::int64_t i = 0; i < m; ++i)
    for (std::size_t k = 0; k < per_point[i].tracks.size(); ++k) {
      out.tracks.tracks.push_back(std::move(per_point[i].tracks[k]));
      out.points.push_back(samples.cloud.positions[i].cast<double>());
      out.jump.push_back(per_point[i].jump[k]);
      out.outlier.push_back(per_point[i].jump[k] >= 0 ? 1 : 0);
    }
  return out;
}

SyntheticTracks MakeSyntheticFlight(const SyntheticFlightOptions& options, std::uint64_t seed) {
  options.flight.Check();
  const synth::Scene scene = synth::BuildScene(options.scene, options.scene_seed);
  const synth::Renderer renderer(scene);
  Intrinsics K = synth::MakeIntrinsics(options.width, options.height, options.fov_deg);
  const std::vector<Pose> poses = synth::MakeFlightPath(options.flight, scene.hints, K);
  K.distortion.k1 = options.k1;
  K.distortion.k2 = options.k2;
  return MakeSyntheticTracks(scene, renderer, poses, K, options.tracks, seed);
}

}  // namespace v2m::sfm
