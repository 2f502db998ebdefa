#include "v2m/sfm/track_bridging.h"

#include "v2m/core/error.h"
#include "v2m/sfm/track_reacquisition.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace v2m::sfm {
namespace {

bool HasFrame(const Track& t, int f) {
  const auto it = std::lower_bound(t.observations.begin(), t.observations.end(), f,
                                   [](const Observation& a, int frame) { return a.frame < frame; });
  return it != t.observations.end() && it->frame == f;
}

bool ShareAFrame(const Track& a, const Track& b) {
  for (std::size_t i = 0, j = 0; i < a.observations.size() && j < b.observations.size();) {
    if (a.observations[i].frame == b.observations[j].frame) return true;
    a.observations[i].frame < b.observations[j].frame ? ++i : ++j;
  }
  return false;
}

const Observation* ObservationIn(const std::vector<Observation>& obs, int f) {
  for (const Observation& o : obs)
    if (o.frame == f) return &o;
  return nullptr;
}

// The registered frames nearest to f, at most n.
std::vector<int> ReferenceFrames(const Reconstruction& model, int f, int n) {
  std::vector<int> frames;
  for (const auto& [frame, pose] : model.poses) frames.push_back(frame);
  std::stable_sort(frames.begin(), frames.end(), [f](int a, int b) { return std::abs(a - f) < std::abs(b - f); });
  frames.resize(std::min<std::size_t>(frames.size(), static_cast<std::size_t>(n)));
  return frames;
}

// The tracks of frame f without a point and fresh corners (track −1),
// their pixels in f, described.
struct FrameSide {
  std::vector<int> track;
  std::vector<Vec2d> pixel;
  cv::Mat descriptors;  // row i ↔ track[i]
};

FrameSide DescribeFrame(const TrackSet& tracks, const Reconstruction& model, int f, const cv::Mat& grey,
                        const TrackBridgingOptions& o) {
  std::vector<int> ids;
  std::vector<cv::Point2f> points;
  std::vector<Vec2d> pixels;
  for (int t = 0; t < static_cast<int>(tracks.tracks.size()); ++t) {
    if (model.points.count(t)) continue;
    const Observation* o = ObservationIn(tracks.tracks[t].observations, f);
    if (!o) continue;
    ids.push_back(t);
    pixels.push_back(o->pixel);
    points.emplace_back(static_cast<float>(o->pixel.x()), static_cast<float>(o->pixel.y()));
  }
  if (o.fresh_corners > 0) {
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(grey, corners, o.fresh_corners, o.min_corner_quality, 4);
    const std::size_t tracked = points.size();
    for (const cv::Point2f& c : corners) {
      bool near_a_track = false;  // the same image point twice would be two tracks of one point
      for (std::size_t i = 0; i < tracked && !near_a_track; ++i)
        near_a_track = std::abs(points[i].x - c.x) < 2 && std::abs(points[i].y - c.y) < 2;
      if (near_a_track) continue;
      ids.push_back(-1);
      pixels.emplace_back(c.x, c.y);
      points.push_back(c);
    }
  }
  FrameSide side;
  std::vector<int> described;
  side.descriptors = DescribePoints(grey, points, &described);
  for (int i : described) side.track.push_back(ids[i]), side.pixel.push_back(pixels[i]);
  return side;
}

}  // namespace

void TrackBridgingOptions::Check() const {
  if (reference_frames < 1)
    throw InvalidArgument(fmt::format("TrackBridgingOptions.reference_frames = {}: expected >= 1", reference_frames));
  if (!(search_radius_px > 0))
    throw InvalidArgument(fmt::format("TrackBridgingOptions.search_radius_px = {}: expected > 0", search_radius_px));
  if (!(ratio > 0 && ratio <= 1))
    throw InvalidArgument(fmt::format("TrackBridgingOptions.ratio = {}: expected in (0, 1]", ratio));
  if (max_hamming_distance < 0 || max_hamming_distance > 256)
    throw InvalidArgument(
        fmt::format("TrackBridgingOptions.max_hamming_distance = {}: expected in [0, 256]", max_hamming_distance));
}

std::vector<TrackLink> FindTrackLinks(const TrackSet& tracks, const Reconstruction& model, int f,
                                      const Pose& predicted, const GreyFrame& grey, const TrackBridgingOptions& o) {
  o.Check();
  if (model.poses.count(f)) throw InvalidArgument(fmt::format("track bridging: frame {} is registered already", f));
  const FrameSide side = DescribeFrame(tracks, model, f, grey(f), o);
  std::vector<TrackLink> links;
  if (side.track.empty()) return links;
  std::set<int> used_points;
  std::vector<bool> used(side.track.size(), false);
  const double r2 = o.search_radius_px * o.search_radius_px;
  for (int r : ReferenceFrames(model, f, o.reference_frames)) {
    // The model's points seen in r whose tracks lost frame f.
    std::vector<int> ids;
    std::vector<cv::Point2f> at;
    for (const auto& [t, p] : model.points) {
      if (used_points.count(t) || HasFrame(tracks.tracks[t], f)) continue;
      const Observation* obs = ObservationIn(p.observations, r);
      if (!obs) continue;
      ids.push_back(t);
      at.emplace_back(static_cast<float>(obs->pixel.x()), static_cast<float>(obs->pixel.y()));
    }
    std::vector<int> described;
    const cv::Mat query = DescribePoints(grey(r), at, &described);
    for (int q = 0; q < static_cast<int>(described.size()); ++q) {
      const int t = ids[described[q]];
      const Vec3d x = predicted.Transform(model.points.at(t).xyz);
      if (x.z() <= 0) continue;
      const Vec2d expected = model.intrinsics.Project(x);
      int best = -1, d1 = std::numeric_limits<int>::max(), d2 = std::numeric_limits<int>::max();
      for (int i = 0; i < static_cast<int>(side.track.size()); ++i) {
        if ((side.pixel[i] - expected).squaredNorm() > r2 || used[i]) continue;
        const int d = static_cast<int>(cv::norm(query.row(q), side.descriptors.row(i), cv::NORM_HAMMING));
        if (d < d1) d2 = d1, d1 = d, best = i;
        else if (d < d2) d2 = d;
      }
      if (best < 0 || d1 > o.max_hamming_distance || !(d1 < o.ratio * d2)) continue;
      const int other = side.track[best];
      if (other >= 0 && ShareAFrame(tracks.tracks[t], tracks.tracks[other])) continue;
      links.push_back({t, other, side.pixel[best], d1});
      used_points.insert(t);
      used[best] = true;
    }
  }
  return links;
}

void JoinTracks(TrackSet& tracks, const TrackLink& link, int frame) {
  Track& a = tracks.tracks.at(link.point_track);
  if (link.frame_track < 0) {
    if (HasFrame(a, frame))
      throw InvalidArgument(fmt::format("track bridging: track {} is already observed in frame {}", link.point_track,
                                        frame));
    a.observations.insert(std::lower_bound(a.observations.begin(), a.observations.end(), frame,
                                           [](const Observation& x, int f) { return x.frame < f; }),
                          Observation{frame, link.pixel});
    return;
  }
  Track& b = tracks.tracks.at(link.frame_track);
  if (link.point_track == link.frame_track || ShareAFrame(a, b))
    throw InvalidArgument(fmt::format("track bridging: tracks {} and {} share a frame and cannot be joined",
                                      link.point_track, link.frame_track));
  std::vector<Observation> merged;
  std::merge(a.observations.begin(), a.observations.end(), b.observations.begin(), b.observations.end(),
             std::back_inserter(merged), [](const Observation& x, const Observation& y) { return x.frame < y.frame; });
  a.observations = std::move(merged);
  b.observations.clear();
}

}  // namespace v2m::sfm
