#include "v2m/sfm/segments.h"

#include "v2m/core/error.h"
#include "v2m/eval/pose_alignment.h"
#include "v2m/sfm/bearing_vectors.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace v2m::sfm {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

}  // namespace

void SegmentOptions::Check() const {
  if (!(max_rotation_deg > 0))  // infinity: no geometry test
    throw InvalidArgument(fmt::format("SegmentOptions.max_rotation_deg = {}: expected > 0", max_rotation_deg));
  if (!(max_direction_deg > 0))
    throw InvalidArgument(fmt::format("SegmentOptions.max_direction_deg = {}: expected > 0", max_direction_deg));
  if (min_link_points < 0)
    throw InvalidArgument(fmt::format("SegmentOptions.min_link_points = {}: expected >= 0", min_link_points));
}

GeometryAgreement CompareSharedFrames(const Reconstruction& a, const Reconstruction& b) {
  std::vector<int> shared;
  for (const auto& [f, pose] : a.poses)
    if (b.poses.count(f)) shared.push_back(f);
  GeometryAgreement g;
  if (shared.size() < 2) return g;
  const Pose &a1 = a.poses.at(shared[0]), &b1 = b.poses.at(shared[0]);
  for (std::size_t i = 1; i < shared.size(); ++i) {
    const Pose &a2 = a.poses.at(shared[i]), &b2 = b.poses.at(shared[i]);
    const Mat3d ra = a2.R * a1.R.transpose(), rb = b2.R * b1.R.transpose();
    const Vec3d da = a1.R * (a2.Center() - a1.Center()), db = b1.R * (b2.Center() - b1.Center());
    if (da.norm() <= 0 || db.norm() <= 0) continue;
    g.checked = true;
    g.rotation_deg = std::max(g.rotation_deg, kDegPerRad * eval::RotationAngle(ra.transpose() * rb));
    g.direction_deg = std::max(g.direction_deg, kDegPerRad * AngleBetween(da, db));
  }
  return g;
}

int CommonPointsInCommonFrames(const Reconstruction& a, const Reconstruction& b) {
  int count = 0;
  for (const auto& [track, point] : b.points) {
    const auto it = a.points.find(track);
    if (it == a.points.end()) continue;
    bool seen = false;
    for (const Observation& o : point.observations)
      seen |= a.poses.count(o.frame) > 0 && std::any_of(it->second.observations.begin(), it->second.observations.end(),
                                                        [&](const Observation& p) { return p.frame == o.frame; });
    count += seen;
  }
  return count;
}

Segmentation SplitIntoSegments(const LocalReconstruction& local, const SegmentOptions& o) {
  o.Check();
  std::vector<const SubReconstruction*> runs;
  for (const SubReconstruction& r : local.runs)
    if (r.ok()) runs.push_back(&r);
  // Geometry between neighbours: agrees[k] for runs k and k+1.
  std::vector<GeometryAgreement> link(runs.size() > 1 ? runs.size() - 1 : 0);
  for (std::size_t k = 0; k + 1 < runs.size(); ++k)
    link[k] = CompareSharedFrames(runs[k]->reconstruction, runs[k + 1]->reconstruction);
  Segmentation s;
  std::vector<const SubReconstruction*> kept;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    bool disagrees = false, agrees = false;
    for (const GeometryAgreement* g : {k > 0 ? &link[k - 1] : nullptr, k + 1 < runs.size() ? &link[k] : nullptr}) {
      if (!g || !g->checked) continue;
      (g->agrees(o) ? agrees : disagrees) = true;
    }
    if (disagrees && !agrees) {
      s.left_out.push_back(runs[k]);
      s.breaks.push_back(fmt::format("frames {}–{} left out: their poses disagree with both neighbours'",
                                     runs[k]->first_frame, runs[k]->last_frame));
    } else {
      kept.push_back(runs[k]);
    }
  }
  for (const SubReconstruction* run : kept) {
    if (!s.segments.empty()) {
      const SubReconstruction* prev = s.segments.back().back();
      const GeometryAgreement g = CompareSharedFrames(prev->reconstruction, run->reconstruction);
      const int points = CommonPointsInCommonFrames(prev->reconstruction, run->reconstruction);
      if (!g.agrees(o))
        s.breaks.push_back(fmt::format("break between frames {}–{} and {}–{}: relative poses of their shared frames "
                                       "disagree by {:.2f}° and {:.1f}°",
                                       prev->first_frame, prev->last_frame, run->first_frame, run->last_frame,
                                       g.rotation_deg, g.direction_deg));
      else if (points < o.min_link_points)
        s.breaks.push_back(fmt::format("break between frames {}–{} and {}–{}: {} common points in shared frames "
                                       "(need {})",
                                       prev->first_frame, prev->last_frame, run->first_frame, run->last_frame, points,
                                       o.min_link_points));
      else {
        s.segments.back().push_back(run);
        continue;
      }
    }
    s.segments.emplace_back(1, run);
  }
  return s;
}

}  // namespace v2m::sfm
