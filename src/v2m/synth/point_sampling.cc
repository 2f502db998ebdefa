#include "v2m/synth/point_sampling.h"

#include "v2m/core/error.h"
#include "v2m/synth/format.h"
#include "v2m/core/parallel.h"
#include "v2m/synth/random.h"
#include "v2m/synth/renderer.h"

#include <algorithm>
#include <cmath>

namespace v2m::synth {

namespace {

bool InsideBox(const BoundingBox& box, const Vec3d& p, double tol) {
  return (p.array() >= box.min.array() - tol).all() && (p.array() <= box.max.array() + tol).all();
}

}  // namespace

SurfaceSamples SampleSurface(const Scene& scene, std::int64_t count, const std::vector<double>& weight,
                             const BoundingBox& clip, std::uint64_t seed) {
  SurfaceSamples out;
  if (count <= 0) return out;
  const auto& mesh = scene.mesh;
  const std::size_t nf = mesh.faces.size();
  std::vector<double> cdf(nf, 0.0);
  double total = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const Material& m = scene.materials[scene.face_material[f]];
    const double w = scene.face_material[f] < static_cast<int>(weight.size()) ? weight[scene.face_material[f]] : 1.0;
    const Vec3d a = mesh.vertices[mesh.faces[f][0]].cast<double>(), b = mesh.vertices[mesh.faces[f][1]].cast<double>(),
                c = mesh.vertices[mesh.faces[f][2]].cast<double>();
    const bool inside = clip.empty() || InsideBox(clip, (a + b + c) / 3.0, 1e-6);
    if (!m.hidden && !m.transparent() && inside && w > 0) total += w * 0.5 * (b - a).cross(c - a).norm();
    cdf[f] = total;
  }
  if (total <= 0) throw GeometryError("scene " + scene.name + ": no surface to sample");
  Rng rng(seed, 0x5a3e);
  out.cloud.positions.reserve(count);
  out.cloud.normals.reserve(count);
  out.face.reserve(count);
  for (std::int64_t i = 0; i < count; ++i) {
    const double r = rng.Uniform() * total;
    std::size_t f = static_cast<std::size_t>(std::upper_bound(cdf.begin(), cdf.end(), r) - cdf.begin());
    f = std::min(f, nf - 1);
    const Vec3d a = mesh.vertices[mesh.faces[f][0]].cast<double>(), b = mesh.vertices[mesh.faces[f][1]].cast<double>(),
                c = mesh.vertices[mesh.faces[f][2]].cast<double>();
    double s = rng.Uniform(), t = rng.Uniform();
    if (s + t > 1) {
      s = 1 - s;
      t = 1 - t;
    }
    out.cloud.positions.push_back((a + s * (b - a) + t * (c - a)).cast<float>());
    out.cloud.normals.push_back(scene.face_normal[f]);
    out.face.push_back(static_cast<std::int32_t>(f));
  }
  return out;
}

void AddViews(const SurfaceSamples& samples, const Camera& camera, const DepthMap& d, const Renderer& renderer,
              std::vector<int>& counts) {
  const std::int64_t n = static_cast<std::int64_t>(samples.cloud.size());
  counts.resize(n, 0);
  const Mat3d R = camera.pose.R;
  const Vec3d t = camera.pose.t;
  const Intrinsics& k = camera.intrinsics;
  const bool pinhole = k.distortion.IsZero();
  ParallelFor(0, n, [&](std::int64_t i0, std::int64_t i1) {
    for (std::int64_t i = i0; i < i1; ++i) {
      const Vec3d pc = R * samples.cloud.positions[i].cast<double>() + t;
      if (pc.z() <= 0) continue;
      const Vec2d uv = pinhole ? Vec2d(k.fx * pc.x() / pc.z() + k.skew * pc.y() / pc.z() + k.cx, k.fy * pc.y() / pc.z() + k.cy)
                               : k.Project(pc);
      if (!(uv.x() >= 0 && uv.y() >= 0 && uv.x() <= d.width() - 1 && uv.y() <= d.height() - 1)) continue;
      const int x0 = static_cast<int>(uv.x()), y0 = static_cast<int>(uv.y());
      bool seen = false, hidden = true;
      for (int dy = 0; dy < 2 && !seen; ++dy)
        for (int dx = 0; dx < 2 && !seen; ++dx) {
          const int x = std::min(x0 + dx, d.width() - 1), y = std::min(y0 + dy, d.height() - 1);
          const double z = d.at(x, y);
          seen = z > 0 && std::abs(z - pc.z()) <= 1e-3 * pc.z();
          hidden = hidden && z > 0 && z < 0.95 * pc.z();
        }
      if (!seen && !hidden) seen = renderer.Visible(camera.pose.Center(), samples.cloud.positions[i].cast<double>());
      counts[i] += seen;
    }
  }, 1024);
}

SurfaceSamples KeepVisible(const SurfaceSamples& samples, const std::vector<int>& counts) {
  SurfaceSamples out;
  for (std::size_t i = 0; i < samples.cloud.size(); ++i) {
    if (counts[i] < 1) continue;
    out.cloud.positions.push_back(samples.cloud.positions[i]);
    out.cloud.normals.push_back(samples.cloud.normals[i]);
    out.cloud.confidences.push_back(static_cast<float>(counts[i]));
    out.face.push_back(samples.face[i]);
  }
  return out;
}

void NoisyCloudOptions::Check() const {
  if (count < 10) throw InvalidArgument("--house-points " + std::to_string(count) + ": expected at least 10");
  if (!(noise >= 0) || !std::isfinite(noise))
    throw InvalidArgument("--noise " + Num(noise) + ": expected a standard deviation >= 0");
  if (!(outlier_fraction >= 0 && outlier_fraction <= 1))
    throw InvalidArgument("--outliers " + Num(outlier_fraction) + ": expected a fraction in [0, 1]");
}

NoisyCloud MakeNoisyCloud(const Scene& scene, const NoisyCloudOptions& o, const std::vector<double>& weight,
                          std::uint64_t seed) {
  o.Check();
  const SurfaceSamples clean = SampleSurface(scene, o.count, weight, scene.roi, HashCombine(seed, 1));
  NoisyCloud out;
  out.cloud = clean.cloud;
  out.face = clean.face;
  Rng noise_rng(seed, 2);
  for (std::size_t i = 0; i < out.cloud.size(); ++i) {
    Vec3d p = out.cloud.positions[i].cast<double>();
    Vec3d n = out.cloud.normals[i].cast<double>();
    for (int k = 0; k < 3; ++k) p[k] += o.noise * noise_rng.Normal();
    for (int k = 0; k < 3; ++k) n[k] += o.noise * noise_rng.Normal();
    out.cloud.positions[i] = p.cast<float>();
    out.cloud.normals[i] = (n.norm() > 0 ? Vec3d(n.normalized()) : Vec3d::UnitZ()).cast<float>();
  }
  // Replace a random subset by uniform points in the box.
  const auto n = static_cast<std::int64_t>(out.cloud.size());
  const auto k = static_cast<std::int64_t>(std::llround(o.outlier_fraction * static_cast<double>(n)));
  std::vector<std::uint32_t> order(n);
  for (std::int64_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  Rng pick(seed, 3);
  for (std::int64_t i = 0; i < k; ++i) std::swap(order[i], order[i + static_cast<std::int64_t>(pick.Next() % (n - i))]);
  out.outliers.assign(order.begin(), order.begin() + k);
  std::sort(out.outliers.begin(), out.outliers.end());
  const BoundingBox& box = scene.roi;
  for (std::uint32_t idx : out.outliers) {
    Vec3d p;
    for (int c = 0; c < 3; ++c) p[c] = pick.Uniform(box.min[c], box.max[c]);
    Vec3d nrm(pick.Normal(), pick.Normal(), pick.Normal());
    if (nrm.norm() == 0) nrm = Vec3d::UnitZ();
    out.cloud.positions[idx] = p.cast<float>();
    out.cloud.normals[idx] = nrm.normalized().cast<float>();
    out.face[idx] = -1;
  }
  return out;
}

std::vector<double> HouseDensityWeights(const Scene& scene) {
  std::vector<double> w;
  for (const Material& m : scene.materials) {
    double v = 1;
    if (m.name == "walls" || m.name == "roof_edges") v = 2;
    if (m.name == "roof") v = 4;
    w.push_back(v);
  }
  return w;
}

}  // namespace v2m::synth
