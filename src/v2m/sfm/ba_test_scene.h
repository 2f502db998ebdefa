// Test and benchmark helper (header only, not part of the library): a
// synthetic flight over a terrain with relief, with exact ground truth, for
// the bundle adjustment, the merge and the hierarchical SfM. Random points in
// a band under a curved path; each camera looks down and forward (tilted),
// with a small random attitude jitter; the observations are the exact
// projections plus Gaussian pixel noise. Also: the 7-DoF comparison of an
// estimate with the truth (Umeyama on the centres, as eval/pose_alignment.h,
// which the sfm tests do not link), and random perturbations.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/sfm/reconstruction.h"
#include "v2m/synth/random.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace v2m::sfm::testing {

struct BaTestSceneOptions {
  int frames = 40;
  double step = 1.5;             // path length between frames (m)
  double height = 12;            // flight height above z = 0 (world z is up)
  double relief = 6;             // point heights uniform in [0, relief]
  double points_per_m2 = 2;      // ground density of the points
  double path_amplitude = 8;     // the path is y = A sin(x / wavelength)
  double path_wavelength = 20;
  double tilt_deg = 45;          // forward tilt from nadir (30° gives a weak tilt mode)
  double jitter_deg = 5;         // random attitude jitter per frame
  double noise_px = 0.5;
  std::uint64_t seed = 1;
  Intrinsics camera = DefaultCamera();

  static Intrinsics DefaultCamera() {
    Intrinsics in;
    in.width = 640;
    in.height = 480;
    in.fx = in.fy = 500;
    in.cx = 319.5;
    in.cy = 239.5;
    in.distortion.k1 = -0.06;
    in.distortion.k2 = 0.015;
    return in;
  }
};

struct BaTestScene {
  Reconstruction truth;  // exact poses, points, intrinsics; noisy observations
  double trajectory_length = 0;
};

inline Mat3d SmallRotation(synth::Rng& rng, double sigma_deg) {
  const Vec3d w(rng.Normal(), rng.Normal(), rng.Normal());
  const double angle = sigma_deg * M_PI / 180 * w.norm() / std::sqrt(3.0);
  if (w.norm() == 0) return Mat3d::Identity();
  return Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix();
}

inline BaTestScene MakeBaTestScene(const BaTestSceneOptions& o) {
  BaTestScene scene;
  Reconstruction& rec = scene.truth;
  rec.intrinsics = o.camera;
  synth::Rng rng(o.seed, 1);
  const auto path = [&](double x) {
    return Vec3d(x, o.path_amplitude * std::sin(x / o.path_wavelength), o.height);
  };
  // Frames: equal steps in x (near-equal path steps).
  std::vector<Vec3d> centres;
  for (int i = 0; i < o.frames; ++i) centres.push_back(path(i * o.step));
  const double tilt = o.tilt_deg * M_PI / 180;
  for (int i = 0; i < o.frames; ++i) {
    const Vec3d dir = (path(i * o.step + 0.5) - path(i * o.step - 0.5)).normalized();
    const Vec3d forward = (std::sin(tilt) * dir + std::cos(tilt) * Vec3d(0, 0, -1)).normalized();
    const Vec3d right = forward.cross(Vec3d(0, 0, 1)).normalized();
    const Vec3d down = forward.cross(right);
    Mat3d R;
    R.row(0) = right.transpose();
    R.row(1) = down.transpose();
    R.row(2) = forward.transpose();
    R = SmallRotation(rng, o.jitter_deg) * R;
    rec.poses[i] = Pose::FromCenter(R, centres[i]);
    if (i > 0) scene.trajectory_length += (centres[i] - centres[i - 1]).norm();
  }
  // Points in the band the cameras see (the footprint reaches about
  // height·(tan(tilt) + 1) ahead and height to the sides).
  const double margin = o.height * 2.0;
  const double x0 = -margin, x1 = (o.frames - 1) * o.step + margin;
  const double y0 = -o.path_amplitude - margin, y1 = o.path_amplitude + margin;
  const int n = static_cast<int>(o.points_per_m2 * (x1 - x0) * (y1 - y0));
  int id = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3d X(rng.Uniform(x0, x1), rng.Uniform(y0, y1), rng.Uniform(0, o.relief));
    ReconstructedPoint point;
    point.xyz = X;
    for (const auto& [frame, pose] : rec.poses) {
      const Vec3d Xc = pose.Transform(X);
      if (Xc.z() < 1) continue;
      const Vec2d n2(Xc.x() / Xc.z(), Xc.y() / Xc.z());
      if (n2.norm() > 1.0) continue;  // stay where the distortion is monotonic
      const Vec2d pixel = o.camera.Project(Xc);
      if (!o.camera.InImage(pixel, 2)) continue;
      point.observations.push_back(
          {frame, pixel + Vec2d(rng.Normal(0, o.noise_px), rng.Normal(0, o.noise_px))});
    }
    if (point.observations.size() >= 2) rec.points[id++] = std::move(point);
  }
  return scene;
}

// X' = s·R·X + t applied to poses (x_cam scales by s) and points.
struct TestSimilarity {
  double s = 1;
  Mat3d R = Mat3d::Identity();
  Vec3d t = Vec3d::Zero();
};

inline TestSimilarity RandomSimilarity(synth::Rng& rng) {
  TestSimilarity sim;
  sim.s = std::exp(rng.Uniform(-1.5, 1.5));
  sim.R = SmallRotation(rng, 120);
  sim.t = Vec3d(rng.Uniform(-50, 50), rng.Uniform(-50, 50), rng.Uniform(-50, 50));
  return sim;
}

inline void ApplyTestSimilarity(const TestSimilarity& sim, Reconstruction& rec) {
  for (auto& [frame, pose] : rec.poses) {
    const Mat3d R = pose.R * sim.R.transpose();
    pose = Pose::FromCenter(R, sim.s * (sim.R * pose.Center()) + sim.t);
  }
  for (auto& [id, p] : rec.points) p.xyz = sim.s * (sim.R * p.xyz) + sim.t;
}

// Noise on the poses (rotation, centre) and points, in the estimate's units.
inline void Perturb(Reconstruction& rec, double rotation_deg, double centre_sigma, double point_sigma,
                    std::uint64_t seed) {
  synth::Rng rng(seed, 2);
  for (auto& [frame, pose] : rec.poses) {
    const Vec3d c = pose.Center() + centre_sigma * Vec3d(rng.Normal(), rng.Normal(), rng.Normal());
    pose = Pose::FromCenter(SmallRotation(rng, rotation_deg) * pose.R, c);
  }
  for (auto& [id, p] : rec.points) p.xyz += point_sigma * Vec3d(rng.Normal(), rng.Normal(), rng.Normal());
}

struct TruthComparison {
  int frames = 0;                  // frames in both
  double median_rotation_deg = 0;
  double max_rotation_deg = 0;
  double median_centre_fraction = 0;  // of the truth's trajectory length
  double max_centre_fraction = 0;
  double focal_ratio = 0;          // estimate fx / truth fx
};

inline double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Umeyama (7 DoF) of the estimate's centres onto the truth's, then per-frame
// errors over the frames the two share.
inline TruthComparison CompareToTruth(const Reconstruction& est, const Reconstruction& truth,
                                      double trajectory_length) {
  std::vector<int> frames;
  for (const auto& [f, p] : est.poses)
    if (truth.poses.count(f)) frames.push_back(f);
  TruthComparison c;
  c.frames = static_cast<int>(frames.size());
  c.focal_ratio = est.intrinsics.fx / truth.intrinsics.fx;
  if (frames.size() < 3) return c;
  Eigen::Matrix3Xd src(3, frames.size()), dst(3, frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    src.col(i) = est.poses.at(frames[i]).Center();
    dst.col(i) = truth.poses.at(frames[i]).Center();
  }
  const Mat4d T = Eigen::umeyama(src, dst, true);
  const double s = T.block<3, 3>(0, 0).col(0).norm();
  const Mat3d R = T.block<3, 3>(0, 0) / s;
  std::vector<double> rot, cen;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Mat3d Ra = est.poses.at(frames[i]).R * R.transpose();
    const Mat3d D = truth.poses.at(frames[i]).R * Ra.transpose();
    const double cosang = std::clamp((D.trace() - 1) / 2, -1.0, 1.0);
    rot.push_back(std::acos(cosang) * 180 / M_PI);
    const Vec3d aligned = T.block<3, 3>(0, 0) * src.col(i) + T.block<3, 1>(0, 3);
    cen.push_back((aligned - dst.col(i)).norm() / trajectory_length);
  }
  c.median_rotation_deg = Median(rot);
  c.max_rotation_deg = *std::max_element(rot.begin(), rot.end());
  c.median_centre_fraction = Median(cen);
  c.max_centre_fraction = *std::max_element(cen.begin(), cen.end());
  return c;
}

// The frames [first, last] of the scene as a sub-reconstruction: their poses
// and the points seen in at least two of them (observations restricted).
inline Reconstruction SubReconstruction(const Reconstruction& rec, int first, int last) {
  Reconstruction sub;
  sub.intrinsics = rec.intrinsics;
  for (int f = first; f <= last; ++f) sub.poses[f] = rec.poses.at(f);
  for (const auto& [id, p] : rec.points) {
    ReconstructedPoint q;
    q.xyz = p.xyz;
    for (const Observation& o : p.observations)
      if (o.frame >= first && o.frame <= last) q.observations.push_back(o);
    if (q.observations.size() >= 2) sub.points[id] = std::move(q);
  }
  return sub;
}

}  // namespace v2m::sfm::testing
