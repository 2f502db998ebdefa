#include "v2m/sfm/model_growth.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/eval/pose_alignment.h"
#include "v2m/sfm/absolute_pose.h"
#include "v2m/sfm/bearing_vectors.h"
#include "v2m/sfm/triangulation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace v2m::sfm {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

std::uint64_t MixSeed(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a ^ (b + 0x9e3779b97f4a7c15ull + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// One observation of a track: (track id, index into its observations).
struct TrackRef {
  int track = 0, k = 0;
};

class Grower {
 public:
  Grower(Reconstruction& model, TrackSet& tracks, const ModelGrowthOptions& o, const GreyFrame& grey)
      : model_(model), tracks_(tracks), o_(o), grey_(grey) {
    IndexTracks();
    sigma_ = PixelNoiseToAngle(model.intrinsics, o.noise_px);
  }

  ModelGrowthSummary Run() {
    ModelGrowthSummary s;
    std::set<int> failed;  // frames that failed since the last success
    for (;;) {
      const int f = NextCandidate(failed);
      if (f < 0) break;
      GrownFrame g = TryFrame(f);
      if (g.registered) {
        failed.clear();
        ++s.added;
        s.new_points += TriangulateNewTracks(f);
        AdjustAround(f);
      } else {
        failed.insert(f);
      }
      s.frames.push_back(std::move(g));
    }
    return s;
  }

 private:
  void IndexTracks() {
    frame_refs_.assign(tracks_.frame_names.size(), {});
    for (int t = 0; t < static_cast<int>(tracks_.tracks.size()); ++t) {
      const auto& obs = tracks_.tracks[t].observations;
      for (int k = 0; k < static_cast<int>(obs.size()); ++k) frame_refs_.at(obs[k].frame).push_back({t, k});
    }
  }

  // The pose of f predicted from its registered neighbour n moved on by the
  // motion from n's own neighbour on the same side (when registered).
  Pose Predict(int f) const {
    const int step = Registered(f - 1) ? 1 : -1;
    const Pose& n = model_.poses.at(f - step);
    if (!Registered(f - 2 * step)) return n;
    const Pose motion = n * model_.poses.at(f - 2 * step).Inverse();
    return motion * n;
  }

  int FrameCount() const { return static_cast<int>(tracks_.frame_names.size()); }
  bool Registered(int f) const { return f >= 0 && f < FrameCount() && model_.poses.count(f) > 0; }

  // 2D–3D correspondences of frame f: its tracks with a point.
  int Correspondences(int f, std::vector<Vec3d>* bearings, std::vector<Vec3d>* points,
                      std::vector<TrackRef>* refs) const {
    int n = 0;
    for (const TrackRef& r : frame_refs_[f]) {
      const auto it = model_.points.find(r.track);
      if (it == model_.points.end()) continue;
      ++n;
      if (!bearings) continue;
      bearings->push_back(PixelToBearing(model_.intrinsics, tracks_.tracks[r.track].observations[r.k].pixel));
      points->push_back(it->second.xyz);
      refs->push_back(r);
    }
    return n;
  }

  // The unregistered frame next to a registered one with the most 2D–3D
  // correspondences (the best-determined resection first), -1 when none.
  int NextCandidate(const std::set<int>& failed) const {
    int best = -1, best_count = -1;
    for (int f = 0; f < FrameCount(); ++f) {
      if (Registered(f) || failed.count(f) || !(Registered(f - 1) || Registered(f + 1))) continue;
      const int count = Correspondences(f, nullptr, nullptr, nullptr);
      if (count > best_count) best = f, best_count = count;
    }
    return best;
  }

  GrownFrame TryFrame(int f) {
    GrownFrame g;
    g.frame = f;
    std::vector<Vec3d> bearings, points;
    std::vector<TrackRef> refs;
    Correspondences(f, &bearings, &points, &refs);
    const std::size_t by_tracks = refs.size();
    std::vector<TrackLink> links;
    if (grey_ && static_cast<int>(by_tracks) < o_.bridge_below_correspondences)
      links = FindTrackLinks(tracks_, model_, f, Predict(f), grey_, o_.bridging);
    for (const TrackLink& l : links) {
      bearings.push_back(PixelToBearing(model_.intrinsics, l.pixel));
      points.push_back(model_.points.at(l.point_track).xyz);
    }
    g.links = static_cast<int>(links.size());
    g.correspondences = static_cast<int>(bearings.size());
    if (g.correspondences < std::min(o_.min_inliers, o_.min_inliers_predicted)) {
      g.failure = fmt::format("resection into the model: {} tracks with a 3D point and {} descriptor links (need {})",
                              by_tracks, links.size(), std::min(o_.min_inliers, o_.min_inliers_predicted));
      return g;
    }
    AbsolutePoseOptions ao;
    ao.ransac.noise_angle_rad = sigma_;
    ao.ransac.inlier_sigmas = o_.inlier_sigmas;
    ao.ransac.seed = MixSeed(o_.seed, static_cast<std::uint64_t>(f));
    ao.min_inliers = std::min(o_.min_inliers, o_.min_inliers_predicted);
    const AbsolutePose abs = EstimateAbsolutePose(bearings, points, ao);
    g.inliers = static_cast<int>(abs.inliers.size());
    if (!abs.ok()) {
      g.failure = fmt::format("resection into the model: {} ({})", ToString(abs.status), abs.message);
      return g;
    }
    const bool strong = g.inliers >= o_.min_inliers && g.inliers >= o_.min_inlier_ratio * g.correspondences;
    if (!strong) {
      const std::string why = WeakResectionRejected(f, abs.pose, g);
      if (!why.empty()) {
        g.failure = "resection into the model: " + why;
        return g;
      }
    }
    const int neighbour = Registered(f - 1) ? f - 1 : f + 1;
    const double turn =
        kDegPerRad * eval::RotationAngle(abs.pose.R * model_.poses.at(neighbour).R.transpose());
    if (turn > o_.max_step_rotation_deg) {
      g.failure = fmt::format("resection into the model: turns {:.1f}° from frame {} (at most {:.0f}°)", turn,
                              neighbour, o_.max_step_rotation_deg);
      return g;
    }
    model_.poses[f] = abs.pose;
    for (int i : abs.inliers) {
      if (static_cast<std::size_t>(i) < by_tracks) {
        AddObservation(refs[i].track, tracks_.tracks[refs[i].track].observations[refs[i].k]);
        continue;
      }
      const TrackLink& l = links[i - by_tracks];
      JoinTracks(tracks_, l, f);
      for (const Observation& o : tracks_.tracks[l.point_track].observations)
        if (o.frame == f) AddObservation(l.point_track, o);
      ++g.joined;
    }
    if (g.joined > 0) IndexTracks();
    g.registered = true;
    return g;
  }

  // Why a resection with few inliers is not accepted; empty when its pose
  // agrees with the prediction from the two registered frames next to f.
  std::string WeakResectionRejected(int f, const Pose& pose, const GrownFrame& g) const {
    const int step = Registered(f - 1) ? 1 : -1;
    if (g.inliers < o_.min_inliers_predicted || g.inliers < o_.predicted_inlier_ratio * g.correspondences)
      return fmt::format("{} inliers of {} correspondences (need {}, and {:.0f} % with a predicted pose; or {} and "
                         "{:.0f} %)",
                         g.inliers, g.correspondences, o_.min_inliers_predicted, 100 * o_.predicted_inlier_ratio,
                         o_.min_inliers, 100 * o_.min_inlier_ratio);
    if (!Registered(f - 2 * step))
      return fmt::format("{} inliers (need {} without a predicted pose: frame {} is not registered)", g.inliers,
                         o_.min_inliers, f - 2 * step);
    const Pose predicted = Predict(f);
    const double rotation = kDegPerRad * eval::RotationAngle(pose.R * predicted.R.transpose());
    const double step_length =
        (model_.poses.at(f - step).Center() - model_.poses.at(f - 2 * step).Center()).norm();
    const double centre = (pose.Center() - predicted.Center()).norm();
    if (rotation > o_.max_prediction_rotation_deg || centre > o_.max_prediction_centre * step_length)
      return fmt::format("{} inliers, and the pose is {:.1f}° and {:.2f} steps from the predicted one (at most {:.0f}° "
                         "and {:.2f})",
                         g.inliers, rotation, step_length > 0 ? centre / step_length : 0.0,
                         o_.max_prediction_rotation_deg, o_.max_prediction_centre);
    return "";
  }

  void AddObservation(int track, const Observation& o) {
    std::vector<Observation>& obs = model_.points.at(track).observations;
    obs.insert(std::lower_bound(obs.begin(), obs.end(), o.frame,
                                [](const Observation& a, int frame) { return a.frame < frame; }),
               o);
  }

  // The tracks seen in f without a point, triangulated from their
  // observations in registered frames; returns how many got a point.
  int TriangulateNewTracks(int f) {
    TriangulationOptions to;
    to.min_angle_deg = o_.min_triangulation_angle_deg;
    to.max_error_rad = o_.inlier_sigmas * sigma_;
    int added = 0;
    for (const TrackRef& r : frame_refs_[f]) {
      if (model_.points.count(r.track)) continue;
      const auto& obs = tracks_.tracks[r.track].observations;
      std::vector<ViewRay> rays;
      std::vector<int> ks;
      for (int k = 0; k < static_cast<int>(obs.size()); ++k) {
        const auto pose = model_.poses.find(obs[k].frame);
        if (pose == model_.poses.end()) continue;
        rays.push_back(MakeRay(pose->second, PixelToBearing(model_.intrinsics, obs[k].pixel)));
        ks.push_back(k);
      }
      if (rays.size() < 2) continue;
      const TriangulatedPoint p = TriangulatePoint(rays, to);
      if (!p.ok()) continue;
      ReconstructedPoint& point = model_.points[r.track];
      point.xyz = p.xyz;
      for (int v : p.inlier_views) point.observations.push_back(obs[ks[v]]);
      ++added;
    }
    return added;
  }

  // A few LM iterations on the frames within `window` of f, the rest held.
  void AdjustAround(int f) {
    BundleAdjustmentOptions ba = o_.ba;
    ba.refine_intrinsics = false;
    ba.compute_intrinsics_covariance = false;
    ba.skip_points_of_constant_frames = true;
    ba.constant_frames.clear();
    for (const auto& [frame, pose] : model_.poses)
      if (std::abs(frame - f) > o_.window) ba.constant_frames.insert(frame);
    try {
      BundleAdjust(model_, ba);
    } catch (const GeometryError& e) {
      // The model is unchanged (bundle_adjustment.h): the resection stands on
      // its RANSAC inliers; the final BA adjusts it with everything else.
      V2M_LOG_DEBUG("model growth: local BA around frame {} failed: {}", f, e.what());
    }
  }

  Reconstruction& model_;
  TrackSet& tracks_;
  const ModelGrowthOptions& o_;
  const GreyFrame& grey_;
  std::vector<std::vector<TrackRef>> frame_refs_;
  double sigma_ = 0;
};

}  // namespace

void ModelGrowthOptions::Check() const {
  if (!(noise_px > 0) || !std::isfinite(noise_px))
    throw InvalidArgument(fmt::format("ModelGrowthOptions.noise_px = {}: expected a finite value > 0", noise_px));
  if (!(inlier_sigmas > 0))
    throw InvalidArgument(fmt::format("ModelGrowthOptions.inlier_sigmas = {}: expected > 0", inlier_sigmas));
  if (min_inliers < 6)
    throw InvalidArgument(fmt::format("ModelGrowthOptions.min_inliers = {}: expected >= 6", min_inliers));
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1))
    throw InvalidArgument(fmt::format("ModelGrowthOptions.min_inlier_ratio = {}: expected in [0, 1]", min_inlier_ratio));
  if (min_inliers_predicted < 6)
    throw InvalidArgument(
        fmt::format("ModelGrowthOptions.min_inliers_predicted = {}: expected >= 6", min_inliers_predicted));
  if (!(predicted_inlier_ratio >= 0 && predicted_inlier_ratio <= 1))
    throw InvalidArgument(
        fmt::format("ModelGrowthOptions.predicted_inlier_ratio = {}: expected in [0, 1]", predicted_inlier_ratio));
  if (!(max_prediction_rotation_deg > 0) || !(max_prediction_centre > 0))
    throw InvalidArgument(fmt::format("ModelGrowthOptions.max_prediction_rotation_deg = {}, max_prediction_centre = "
                                      "{}: expected > 0",
                                      max_prediction_rotation_deg, max_prediction_centre));
  if (!(max_step_rotation_deg > 0))
    throw InvalidArgument(
        fmt::format("ModelGrowthOptions.max_step_rotation_deg = {}: expected > 0", max_step_rotation_deg));
  if (!(min_triangulation_angle_deg >= 0))
    throw InvalidArgument(fmt::format("ModelGrowthOptions.min_triangulation_angle_deg = {}: expected >= 0",
                                      min_triangulation_angle_deg));
  if (window < 1) throw InvalidArgument(fmt::format("ModelGrowthOptions.window = {}: expected >= 1", window));
  if (bridge_below_correspondences < 0)
    throw InvalidArgument(fmt::format("ModelGrowthOptions.bridge_below_correspondences = {}: expected >= 0",
                                      bridge_below_correspondences));
  bridging.Check();
  ba.Check();
}

ModelGrowthSummary GrowByResection(Reconstruction& model, TrackSet& tracks, const ModelGrowthOptions& options,
                                   const GreyFrame& grey) {
  options.Check();
  if (model.poses.size() < 2)
    throw InvalidArgument(fmt::format("model growth: the model has {} registered frame(s); expected at least 2",
                                      model.poses.size()));
  if (model.poses.rbegin()->first >= static_cast<int>(tracks.frame_names.size()))
    throw InvalidArgument(fmt::format("model growth: the model registers frame {}, the tracks have {} frames",
                                      model.poses.rbegin()->first, tracks.frame_names.size()));
  return Grower(model, tracks, options, grey).Run();
}

}  // namespace v2m::sfm
