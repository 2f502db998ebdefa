#include "v2m/sfm/sfm_job.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/core/interrupt.h"
#include "v2m/core/logging.h"
#include "v2m/core/progress.h"
#include "v2m/eval/pose_alignment.h"
#include "v2m/io/colmap.h"
#include "v2m/io/image_io.h"
#include "v2m/sfm/bearing_vectors.h"
#include "v2m/sfm/model_growth.h"
#include "v2m/sfm/segments.h"
#include "v2m/sfm/sfm_front_end.h"
#include "v2m/sfm/similarity_merge.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>

namespace v2m::sfm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::vector<std::vector<const SubReconstruction*>> Segments(const LocalReconstruction& local,
                                                             const SegmentOptions& options) {
  Segmentation s = SplitIntoSegments(local, options);
  for (const SubReconstruction& run : local.runs)
    if (!run.ok())
      V2M_LOG_DEBUG("sfm: frames {}–{} not reconstructed: {}", run.first_frame, run.last_frame,
                    run.frames.empty() ? "" : run.frames.front().failure);
  for (const std::string& why : s.breaks) V2M_LOG_INFO("sfm: {}", why);
  return std::move(s.segments);
}

// Chunks of up to `runs` consecutive sub-reconstructions of each segment,
// for the focal-length pilots.
std::vector<std::vector<const Reconstruction*>> PilotChunks(
    const std::vector<std::vector<const SubReconstruction*>>& segments, int runs) {
  std::vector<std::vector<const Reconstruction*>> chunks;
  for (const auto& segment : segments)
    for (std::size_t i = 0; i + 1 < segment.size(); i += static_cast<std::size_t>(runs)) {
      chunks.emplace_back();
      for (std::size_t j = i; j < std::min(segment.size(), i + runs); ++j)
        chunks.back().push_back(&segment[j]->reconstruction);
      if (chunks.back().size() < 2) chunks.pop_back();
    }
  return chunks;
}

struct Segment {
  Reconstruction reconstruction;
  HierarchicalSfmSummary summary;
  int first_frame = 0, last_frame = 0;
};

Segment MergeSegment(const std::vector<const SubReconstruction*>& runs, const HierarchicalSfmOptions& options) {
  std::vector<Reconstruction> parts;
  for (const SubReconstruction* run : runs) parts.push_back(run->reconstruction);
  Segment s;
  s.first_frame = runs.front()->first_frame;
  s.last_frame = runs.back()->last_frame;
  s.reconstruction = HierarchicalSfm(std::move(parts), options, &s.summary);
  return s;
}

// The keyframes in grey for the track bridging, the last few kept (a
// growing model asks for the frames around its frontier, again and again).
GreyFrame KeyframeLoader(const std::vector<fs::path>& frames) {
  auto cache = std::make_shared<std::map<int, cv::Mat>>();
  return [cache, &frames](int f) {
    const auto it = cache->find(f);
    if (it != cache->end()) return it->second;
    constexpr std::size_t kKept = 16;
    while (cache->size() >= kKept) {  // evict the farthest from f
      auto far = cache->begin();
      for (auto c = cache->begin(); c != cache->end(); ++c)
        if (std::abs(c->first - f) > std::abs(far->first - f)) far = c;
      cache->erase(far);
    }
    return cache->emplace(f, io::ReadImage(frames.at(f), cv::IMREAD_GRAYSCALE)).first->second;
  };
}

// Grows segment `chosen` by resection (model_growth.h), refines it again
// (steps 3–4) when it grew, and drops the other segments whose frames it now
// registers. Returns sfm.json's "growth" and updates `chosen`.
json GrowModel(std::vector<Segment>& segments, std::size_t& chosen, TrackSet& tracks, const GreyFrame& grey,
               const SfmJobOptions& options, std::map<int, std::string>& failed_frames) {
  Segment& s = segments[chosen];
  const std::size_t before = s.reconstruction.poses.size();
  ModelGrowthOptions growth = options.growth;
  growth.ba.loss = options.global.ba.loss;
  growth.ba.camera_model = options.global.ba.camera_model;
  const ModelGrowthSummary g = GrowByResection(s.reconstruction, tracks, growth, grey);
  json tried = json::array();
  for (const GrownFrame& f : g.frames) {
    tried.push_back({{"frame", f.frame}, {"correspondences", f.correspondences}, {"links", f.links},
                     {"inliers", f.inliers}, {"joined", f.joined}, {"registered", f.registered}});
    if (!f.registered && !s.reconstruction.poses.count(f.frame)) failed_frames[f.frame] = f.failure;
  }
  if (g.added > 0) {
    try {
      RefineWholeSequence(s.reconstruction, options.global, options.global.seed + 0x9e37u, s.summary);
    } catch (const GeometryError& e) {  // the grown model stands, as its local BAs left it
      V2M_LOG_WARN("sfm: the bundle adjustment after the growth by resection failed: {}", e.what());
    }
    s.first_frame = s.reconstruction.poses.begin()->first;
    s.last_frame = s.reconstruction.poses.rbegin()->first;
  }
  V2M_LOG_INFO("sfm: resection grew the model from {} to {} frames ({} new points)", before,
               s.reconstruction.poses.size(), g.new_points);
  // Segments the model now covers add nothing.
  Segment model = std::move(segments[chosen]);
  std::vector<Segment> kept;
  int absorbed = 0;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    if (k == chosen) continue;
    bool covered = true;
    for (const auto& [f, pose] : segments[k].reconstruction.poses) covered &= model.reconstruction.poses.count(f) > 0;
    if (covered) ++absorbed;
    else kept.push_back(std::move(segments[k]));
  }
  kept.insert(kept.begin(), std::move(model));
  segments = std::move(kept);
  chosen = 0;
  return {{"frames_before", before}, {"frames_after", segments[0].reconstruction.poses.size()},
          {"new_points", g.new_points}, {"segments_absorbed", absorbed}, {"tried", tried}};
}

// Per-observation reprojection errors (pixels) of a reconstruction.
std::vector<double> ReprojectionErrors(const Reconstruction& r) {
  std::vector<double> errors;
  for (const auto& [id, point] : r.points)
    for (const Observation& o : point.observations) {
      const Pose& pose = r.poses.at(o.frame);
      const Vec3d x = pose.Transform(point.xyz);
      if (x.z() <= 0) continue;
      errors.push_back((r.intrinsics.Project(x) - o.pixel).norm());
    }
  return errors;
}

json ErrorStats(std::vector<double> e) {
  if (e.empty()) return {{"observations", 0}};
  std::sort(e.begin(), e.end());
  double sum = 0;
  for (double v : e) sum += v;
  const auto at = [&](double q) { return e[std::min(e.size() - 1, static_cast<std::size_t>(q * e.size()))]; };
  return {{"observations", e.size()}, {"mean_px", sum / e.size()}, {"median_px", at(0.5)},
          {"p95_px", at(0.95)}, {"max_px", e.back()}};
}

json IntrinsicsJson(const Intrinsics& k) {
  return {{"width", k.width}, {"height", k.height}, {"f", k.fx}, {"cx", k.cx}, {"cy", k.cy},
          {"k1", k.distortion.k1}, {"k2", k.distortion.k2}};
}

json CalibrationJson(const SelfCalibration& c) {
  json params = json::object();
  for (std::size_t i = 0; i < c.names.size(); ++i)
    params[c.names[i]] = {{"value", c.values[i]}, {"stddev", i < c.stddev.size() ? c.stddev[i] : 0.0}};
  return {{"parameters", params}, {"focal", c.focal}, {"focal_stddev", c.focal_stddev},
          {"focal_well_determined", c.focal_well_determined}, {"note", c.note}};
}

json FramesJson(const TrackSet& tracks, const std::vector<FrameTrackStats>& stats, const LocalReconstruction& local,
                const Reconstruction& model, const std::vector<Segment>& segments, std::size_t chosen,
                const std::map<int, std::string>& failed_frames) {
  std::map<int, int> observations;
  for (const auto& [id, p] : model.points)
    for (const Observation& o : p.observations) ++observations[o.frame];
  std::map<int, std::string> failure;
  for (const FrameRegistration& f : local.unregistered) failure[f.frame] = f.failure;
  json frames = json::array();
  for (std::size_t i = 0; i < tracks.frame_names.size(); ++i) {
    const int f = static_cast<int>(i);
    json j = {{"name", tracks.frame_names[i]}, {"registered", model.poses.count(f) > 0},
              {"points", observations.count(f) ? observations[f] : 0}};
    if (model.poses.count(f)) {
      const Vec3d c = model.poses.at(f).Center();
      j["centre"] = {c.x(), c.y(), c.z()};
    }
    if (i < stats.size())
      j["tracks"] = {{"alive", stats[i].alive}, {"tracked", stats[i].tracked}, {"created", stats[i].created},
                     {"lost", stats[i].lost}, {"reacquired", stats[i].reacquired}};
    if (!model.poses.count(f)) {
      // The last attempt first: growth by resection or the segment's BA,
      // then the windows, then the segment that holds the frame instead.
      std::string why = failed_frames.count(f) ? failed_frames.at(f) : "";
      if (why.empty() && failure.count(f)) why = failure[f];
      for (std::size_t s = 0; s < segments.size() && why.empty(); ++s)
        if (s != chosen && segments[s].reconstruction.poses.count(f))
          why = fmt::format("in segment {} (the sequence breaks; segments/{}/)", s, s);
      j["reason"] = why.empty() ? "no sub-reconstruction registered it" : why;
    }
    frames.push_back(j);
  }
  return frames;
}

// Moves the model onto the reference poses (similarity of the centres) and
// returns the pose errors after the alignment.
json AlignToReference(Reconstruction& model, const TrackSet& tracks, const std::map<std::string, Pose>& reference) {
  std::vector<Pose> estimate, truth;
  for (const auto& [frame, pose] : model.poses) {
    const auto it = reference.find(tracks.frame_names.at(frame));
    if (it == reference.end()) continue;
    estimate.push_back(pose);
    truth.push_back(it->second);
  }
  if (estimate.size() < 3)
    throw InvalidArgument(fmt::format("sfm: {} registered frames have a reference pose; the alignment needs 3",
                                      estimate.size()));
  eval::PoseEvalOptions options;
  options.robust = true;
  const eval::PoseEvaluation e = eval::EvaluatePoses(estimate, truth, options);
  TransformReconstruction(e.alignment, model);
  return eval::ToJson(e);
}

// Scales the model about its origin so that the centres of the two named
// frames are `known.distance` apart; returns what sfm.json records.
json ScaleToKnownDistance(Reconstruction& model, const TrackSet& tracks, const SfmJobOptions::KnownDistance& known) {
  const auto centre = [&](const std::string& name) {
    for (const auto& [frame, pose] : model.poses)
      if (tracks.frame_names.at(frame) == name) return pose.Center();
    throw InvalidArgument(fmt::format("sfm: known distance: frame {} is not registered, so it cannot carry the scale",
                                      name));
  };
  const Vec3d a = centre(known.frame_a);
  const double d = (a - centre(known.frame_b)).norm();
  double extent = 0;  // of the trajectory: "coincide" is relative to it
  for (const auto& [frame, pose] : model.poses) extent = std::max(extent, (pose.Center() - a).norm());
  if (!(d > 1e-6 * extent))
    throw GeometryError(fmt::format("sfm: known distance: the centres of {} and {} coincide in the model (the camera "
                                    "did not move between them), so they cannot carry the scale",
                                    known.frame_a, known.frame_b));
  Similarity scale;
  scale.scale = known.distance / d;
  TransformReconstruction(scale, model);
  return {{"frames", {known.frame_a, known.frame_b}}, {"distance", known.distance}, {"model_distance", d},
          {"scale", scale.scale}};
}

// sfm.json's "scale": where the model's unit comes from.
std::string ScaleText(const json& pose_errors, const json& known_scale) {
  if (!pose_errors.is_null())
    return "that of the reference poses (the model is aligned to them by a similarity of the camera centres)";
  if (!known_scale.is_null())
    return fmt::format("the known distance: the centres of {} and {} are {} apart",
                       known_scale["frames"][0].get<std::string>(), known_scale["frames"][1].get<std::string>(),
                       known_scale["distance"].get<double>());
  return "arbitrary: monocular structure from motion fixes the model up to a similarity (the unit is the distance "
         "between the first sub-reconstruction's base cameras)";
}

void WriteModel(const Reconstruction& r, const TrackSet& tracks, const fs::path& dir) {
  io::WriteColmapModel(ToSparseModel(r, tracks), dir, io::ColmapFormat::kText);
}

}  // namespace

void SfmJobOptions::HoldIntrinsics(bool refine_principal_point, bool refine_distortion) {
  global.constant_intrinsics.clear();
  if (!refine_principal_point) global.constant_intrinsics.insert(global.constant_intrinsics.end(), {"cx", "cy"});
  if (!refine_distortion) global.constant_intrinsics.insert(global.constant_intrinsics.end(), {"k1", "k2"});
}

void SfmJobOptions::Check() const {
  tracker.Check();
  front_end.Check();
  local.Check();
  segments.Check();
  focal_search.Check();
  growth.Check();
  if (focal_px && !(std::isfinite(*focal_px) && *focal_px > 0))
    throw InvalidArgument(fmt::format("sfm: focal_px must be a positive number of pixels, got {}", *focal_px));
  if (known_distance) {
    if (!reference_poses.empty())
      throw InvalidArgument("sfm: give either reference poses or a known distance for the scale, not both");
    if (!(std::isfinite(known_distance->distance) && known_distance->distance > 0))
      throw InvalidArgument(fmt::format("sfm: the known distance must be a positive number, got {}",
                                        known_distance->distance));
    if (known_distance->frame_a == known_distance->frame_b)
      throw InvalidArgument("sfm: the known distance needs two different frames, got " + known_distance->frame_a +
                            " twice");
  }
}

SparseModel ToSparseModel(const Reconstruction& r, const TrackSet& tracks) {
  SparseModel m;
  SparseCamera camera;
  camera.id = 1;
  camera.intrinsics = r.intrinsics;
  camera.model = SimplestCameraModel(r.intrinsics);
  m.cameras.emplace(1, camera);
  for (const auto& [frame, pose] : r.poses) {
    SparseImage image;
    image.id = static_cast<std::uint32_t>(frame + 1);
    image.camera_id = 1;
    image.name = tracks.frame_names.at(frame);
    image.set_pose(pose);
    m.images.emplace(image.id, std::move(image));
  }
  for (const auto& [track, point] : r.points) {
    SparsePoint p;
    p.id = static_cast<std::uint64_t>(track) + 1;
    p.xyz = point.xyz;
    p.color = tracks.tracks.at(track).color;
    double error = 0;
    for (const Observation& o : point.observations) {
      SparseImage& image = m.images.at(static_cast<std::uint32_t>(o.frame + 1));
      p.track.push_back({image.id, static_cast<std::uint32_t>(image.points2d.size())});
      image.points2d.push_back(o.pixel);
      image.point3d_ids.push_back(p.id);
      error += (r.intrinsics.Project(r.poses.at(o.frame).Transform(point.xyz)) - o.pixel).norm();
    }
    p.error = point.observations.empty() ? -1 : error / point.observations.size();
    m.points.emplace(p.id, std::move(p));
  }
  return m;
}

json RunSfmJob(const std::vector<fs::path>& frames, const SfmJobOptions& options, const fs::path& out) {
  options.Check();
  if (frames.size() < 2)
    throw InvalidArgument(fmt::format("sfm: structure from motion needs at least 2 frames, got {}{}", frames.size(),
                                      frames.empty() ? "" : " (" + frames[0].string() + ")"));
  if (fs::exists(out) && !fs::is_directory(out)) throw IoError(out.string() + ": exists and is not a folder");
  const auto start = std::chrono::steady_clock::now();

  const io::ImageSize size = io::ReadImageSize(frames.front());
  const Intrinsics guess = InitialIntrinsics(size.width, size.height, options.focal_px);
  FrontEndResult front_end = TrackFrames(frames, options.tracker, options.front_end, guess);
  TrackSet& tracks = front_end.tracks;  // the model's growth joins tracks (model_growth.h)
  const std::vector<FrameTrackStats>& track_stats = front_end.stats;
  const double tracking_s = SecondsSince(start);

  auto t = std::chrono::steady_clock::now();
  LocalReconstruction local = ReconstructLocally(tracks, guess, options.local);
  double local_s = SecondsSince(t);

  // The initial focal length from pilots on chunks of the guess's
  // sub-reconstructions (focal_search.h); with a new one, the
  // sub-reconstructions again.
  t = std::chrono::steady_clock::now();
  FocalSearchOptions search = options.focal_search;
  search.enabled &= !options.focal_px && options.global.refine_intrinsics;
  // The pilots' chunks by the link test only: at a wrong focal length the
  // poses of correct neighbours disagree too.
  SegmentOptions link_only = options.segments;
  link_only.max_rotation_deg = link_only.max_direction_deg = std::numeric_limits<double>::infinity();
  const FocalSearchResult focal =
      search.enabled ? SearchInitialFocal(PilotChunks(SplitIntoSegments(local, link_only).segments, search.chunk_runs),
                                          guess.fx, options.global, search)
                     : SearchInitialFocal({}, guess.fx, options.global, search);
  if (search.enabled) V2M_LOG_INFO("sfm: {}", focal.note);
  const double focal_search_s = SecondsSince(t);
  const Intrinsics initial = InitialIntrinsics(size.width, size.height, focal.focal);
  if (focal.changed) {
    t = std::chrono::steady_clock::now();
    local = ReconstructLocally(tracks, initial, options.local);
    local_s += SecondsSince(t);
  }
  const auto groups = Segments(local, options.segments);
  if (groups.empty()) {
    std::string reasons;
    for (std::size_t i = 0; i < local.runs.size() && i < 3; ++i)
      for (const std::string& r : local.runs[i].rejected_base_pairs) reasons += "; " + r;
    throw GeometryError(fmt::format("sfm: no two of the {} frames ({} … {}) could be reconstructed — the camera "
                                    "does not move, or the frames have too little texture{}",
                                    frames.size(), frames.front().filename().string(),
                                    frames.back().filename().string(), reasons));
  }

  t = std::chrono::steady_clock::now();
  HierarchicalSfmOptions global = options.global;
  std::unique_ptr<Progress> progress;
  std::int64_t reported = 0;
  std::vector<Segment> segments;
  std::map<int, std::string> failed_frames;  // frame → why its segment was left out
  for (std::size_t s = 0; s < groups.size(); ++s) {
    ThrowIfInterrupted();
    progress = std::make_unique<Progress>(fmt::format("sfm: bundle adjustment{}", groups.size() > 1 ? fmt::format(
                                              " (segment {} of {})", s + 1, groups.size()) : ""), 1000);
    reported = 0;
    global.progress = [&](double fraction) {
      const auto now = static_cast<std::int64_t>(std::clamp(fraction, 0.0, 1.0) * 1000);
      if (now > reported) progress->Advance(now - reported);
      reported = std::max(reported, now);
    };
    // A segment whose bundle adjustments fail (sub-reconstructions too weak
    // to adjust: two frames, a few points at small angles) is left out with
    // the reason; the other segments stand.
    try {
      segments.push_back(MergeSegment(groups[s], global));
    } catch (const GeometryError& e) {
      const int first = groups[s].front()->first_frame, last = groups[s].back()->last_frame;
      V2M_LOG_WARN("sfm: frames {}–{} could not be adjusted and are left out: {}", first, last, e.what());
      for (int f = first; f <= last; ++f) failed_frames.emplace(f, fmt::format("segment of frames {}–{} could not be "
                                                                                "adjusted: {}", first, last, e.what()));
    }
    progress->Finish();
  }
  if (segments.empty())
    throw GeometryError(fmt::format("sfm: no part of the {} frames could be adjusted: {}", frames.size(),
                                    failed_frames.begin()->second));
  const double global_s = SecondsSince(t);
  std::size_t chosen = 0;
  for (std::size_t s = 1; s < segments.size(); ++s)
    if (segments[s].reconstruction.poses.size() > segments[chosen].reconstruction.poses.size()) chosen = s;
  json growth = nullptr;
  if (options.grow) {
    const auto grow_start = std::chrono::steady_clock::now();
    growth = GrowModel(segments, chosen, tracks, KeyframeLoader(frames), options, failed_frames);
    growth["seconds"] = SecondsSince(grow_start);
  }
  Reconstruction& model = segments[chosen].reconstruction;
  json pose_errors = nullptr;
  if (!options.reference_poses.empty()) pose_errors = AlignToReference(model, tracks, options.reference_poses);
  json known_scale = nullptr;
  if (options.known_distance) known_scale = ScaleToKnownDistance(model, tracks, *options.known_distance);
  if (segments.size() > 1)
    V2M_LOG_WARN("sfm: the sequence breaks into {} segments (sub-reconstructions without a common frame, with too few "
                 "common points, or whose poses disagree); the model "
                 "is segment {} (frames {}–{}, {} registered), the others are in {}",
                 segments.size(), chosen, segments[chosen].first_frame, segments[chosen].last_frame,
                 model.poses.size(), (out / "segments").string());

  fs::create_directories(out);
  WriteModel(model, tracks, out);
  json segments_json = json::array();
  for (std::size_t s = 0; s < segments.size(); ++s) {
    if (s != chosen) WriteModel(segments[s].reconstruction, tracks, out / "segments" / std::to_string(s));
    segments_json.push_back({{"first_frame", segments[s].first_frame}, {"last_frame", segments[s].last_frame},
                             {"registered", segments[s].reconstruction.poses.size()},
                             {"points", segments[s].reconstruction.points.size()},
                             {"folder", s == chosen ? "." : "segments/" + std::to_string(s)}});
  }
  std::size_t track_observations = 0;
  for (const Track& tr : tracks.tracks) track_observations += tr.observations.size();
  const HierarchicalSfmSummary& g = segments[chosen].summary;
  const json summary = {
      {"frames", frames.size()},
      {"registered", model.poses.size()},
      {"points", model.points.size()},
      {"tracks", {{"count", tracks.tracks.size()},
                  {"mean_length", tracks.tracks.empty() ? 0.0 : double(track_observations) / tracks.tracks.size()}}},
      {"front_end", front_end.summary},
      {"sub_reconstructions", local.runs.size()},
      {"segments", segments_json},
      {"model_segment", chosen},
      {"initial_intrinsics", IntrinsicsJson(initial)},
      {"focal_search", focal.ToJson()},
      {"growth", growth},
      {"intrinsics", IntrinsicsJson(model.intrinsics)},
      {"self_calibration", CalibrationJson(g.calibration)},
      {"reprojection_error", ErrorStats(ReprojectionErrors(model))},
      {"bundle_adjustment", {{"merges", g.merges.size()}, {"levels", g.levels},
                             {"final_rms_px", g.refine_all.final_rms_px}, {"iterations", g.refine_all.iterations},
                             {"termination", g.refine_all.termination}}},
      {"scale", ScaleText(pose_errors, known_scale)},
      {"reference", pose_errors},
      {"known_distance", known_scale},
      {"per_frame", FramesJson(tracks, track_stats, local, model, segments, chosen, failed_frames)},
      {"seconds", {{"tracking", tracking_s}, {"focal_search", focal_search_s}, {"local", local_s}, {"bundle_adjustment", global_s},
                   {"total", SecondsSince(start)}}}};
  WriteFileAtomically(out / "sfm.json", [&](std::ostream& s) { s << summary.dump(2) << "\n"; }, false);
  V2M_LOG_INFO("sfm: {} of {} frames registered, {} points, reprojection error {:.3f} px (mean), f = {:.1f} px ({}), "
               "in {:.1f} s",
               model.poses.size(), frames.size(), model.points.size(),
               summary["reprojection_error"].value("mean_px", 0.0), model.intrinsics.fx,
               g.calibration.focal_well_determined ? "well determined" : "not well determined",
               SecondsSince(start));
  return summary;
}

}  // namespace v2m::sfm
