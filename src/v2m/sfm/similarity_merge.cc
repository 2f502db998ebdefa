#include "v2m/sfm/similarity_merge.h"

#include "v2m/core/error.h"

#include <Eigen/SVD>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace v2m::sfm {
namespace {

// The rotation nearest (Frobenius) to a sum of rotations.
Mat3d ProjectToRotation(const Mat3d& M) {
  const Eigen::JacobiSVD<Mat3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3d D = Mat3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

double Median(std::vector<double> v) {
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::vector<int> CommonFrames(const Reconstruction& a, const Reconstruction& b) {
  std::vector<int> common;
  for (const auto& [f, pose] : a.poses)
    if (b.poses.count(f)) common.push_back(f);
  return common;
}

// RMS reprojection error of `xyz` over `observations` in the cameras of `rec`.
double PointRms(const Reconstruction& rec, const CameraModel& model, const std::vector<double>& camera,
                const Vec3d& xyz, const std::vector<Observation>& observations) {
  double sum = 0;
  for (const Observation& o : observations) {
    const double e = model.ReprojectionError(camera, rec.poses.at(o.frame).Transform(xyz), o.pixel);
    sum += e * e;
  }
  return std::sqrt(sum / observations.size());
}

// The frames of `rec` more than `window` positions (in frame order) from every
// common frame.
std::vector<int> FramesOutsideWindow(const Reconstruction& rec, const std::vector<int>& common, int window) {
  std::vector<int> frames;
  for (const auto& [f, pose] : rec.poses) frames.push_back(f);
  std::vector<int> common_positions;
  for (int c : common)
    common_positions.push_back(static_cast<int>(std::lower_bound(frames.begin(), frames.end(), c) - frames.begin()));
  std::vector<int> outside;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    int nearest = std::numeric_limits<int>::max();
    for (int p : common_positions) nearest = std::min(nearest, std::abs(i - p));
    if (nearest > window) outside.push_back(frames[i]);
  }
  return outside;
}

}  // namespace

void TransformReconstruction(const Similarity& sim, Reconstruction& rec) {
  for (auto& [frame, pose] : rec.poses) pose = Pose::FromCenter(pose.R * sim.R.transpose(), sim.Apply(pose.Center()));
  for (auto& [id, point] : rec.points) point.xyz = sim.Apply(point.xyz);
}

SimilarityEstimate EstimateSimilarity(const Reconstruction& a, const Reconstruction& b) {
  const std::vector<int> common = CommonFrames(a, b);
  if (common.empty())
    throw GeometryError(fmt::format("merge: the reconstructions share no frame (A: {} frames from {}, B: {} from {})",
                                    a.poses.size(), a.poses.empty() ? -1 : a.poses.begin()->first, b.poses.size(),
                                    b.poses.empty() ? -1 : b.poses.begin()->first));
  SimilarityEstimate e;
  e.common_frames = static_cast<int>(common.size());
  Mat3d sum = Mat3d::Zero();
  for (int f : common) sum += a.poses.at(f).R.transpose() * b.poses.at(f).R;
  e.b_to_a.R = ProjectToRotation(sum);

  std::vector<double> ratios;
  const std::set<int> common_set(common.begin(), common.end());
  for (const auto& [id, pb] : b.points) {
    const auto pa = a.points.find(id);
    if (pa == a.points.end()) continue;
    for (const Observation& o : pb.observations) {
      if (!common_set.count(o.frame)) continue;
      const double da = (pa->second.xyz - a.poses.at(o.frame).Center()).norm();
      const double db = (pb.xyz - b.poses.at(o.frame).Center()).norm();
      if (da > 0 && db > 0 && std::isfinite(da / db)) ratios.push_back(da / db);
    }
  }
  e.scale_samples = static_cast<int>(ratios.size());
  if (ratios.empty()) {
    // Two common centres: the ratio of their distances.
    for (std::size_t i = 0; i < common.size(); ++i)
      for (std::size_t j = i + 1; j < common.size(); ++j) {
        const double da = (a.poses.at(common[i]).Center() - a.poses.at(common[j]).Center()).norm();
        const double db = (b.poses.at(common[i]).Center() - b.poses.at(common[j]).Center()).norm();
        if (da > 0 && db > 0) ratios.push_back(da / db);
      }
    if (ratios.empty())
      throw GeometryError(fmt::format(
          "merge: the scale between the reconstructions is undetermined: {} common frame(s), no common point "
          "observed in them, and no two distinct common camera centres",
          common.size()));
  }
  e.b_to_a.scale = Median(ratios);
  Vec3d t = Vec3d::Zero();
  for (int f : common)
    t += a.poses.at(f).Center() - e.b_to_a.scale * (e.b_to_a.R * b.poses.at(f).Center());
  e.b_to_a.t = t / static_cast<double>(common.size());
  return e;
}

Reconstruction MergeReconstructions(const Reconstruction& a, const Reconstruction& b, const MergeOptions& options,
                                    MergeSummary* summary) {
  MergeSummary local;
  MergeSummary& s = summary ? *summary : local;
  s = MergeSummary{};
  s.similarity = EstimateSimilarity(a, b);
  Reconstruction bt = b;
  TransformReconstruction(s.similarity.b_to_a, bt);

  const auto model = MakeCameraModel(options.ba.camera_model);
  Reconstruction m = a;
  const std::vector<double> camera = model->ParamsFromIntrinsics(m.intrinsics);
  for (const auto& [f, pose] : bt.poses) m.poses.emplace(f, pose);  // keeps A's where both
  for (const auto& [id, pb] : bt.points) {
    const auto it = m.points.find(id);
    if (it == m.points.end()) {
      m.points.emplace(id, pb);
      continue;
    }
    ++s.common_points;
    ReconstructedPoint& pa = it->second;
    std::vector<Observation> all = pa.observations;
    for (const Observation& o : pb.observations)
      if (std::none_of(all.begin(), all.end(), [&](const Observation& x) { return x.frame == o.frame; }))
        all.push_back(o);
    std::sort(all.begin(), all.end(), [](const Observation& x, const Observation& y) { return x.frame < y.frame; });
    const bool b_better = PointRms(m, *model, camera, pb.xyz, all) < PointRms(m, *model, camera, pa.xyz, all);
    const Vec3d xyz = b_better ? pb.xyz : pa.xyz;
    pa.observations = std::move(all);
    pa.xyz = xyz;
  }
  if (options.bundle_adjust) {
    BundleAdjustmentOptions ba = options.ba;
    if (options.window > 0) {
      for (int f : FramesOutsideWindow(m, CommonFrames(a, b), options.window)) ba.constant_frames.insert(f);
      ba.skip_points_of_constant_frames = true;
    }
    s.ba = BundleAdjust(m, ba);
  }
  return m;
}

}  // namespace v2m::sfm
