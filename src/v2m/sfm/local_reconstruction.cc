#include "v2m/sfm/local_reconstruction.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/sfm/bearing_vectors.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace v2m::sfm {
namespace {

std::uint64_t MixSeed(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a ^ (b + 0x9e3779b97f4a7c15ull + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// One observation of a track: (track id, index into its observations).
struct TrackRef {
  int track = 0, k = 0;
};

// What every window reads: the tracks, their bearings, and per frame the
// observations sorted by track id.
struct SequenceView {
  const TrackSet& tracks;
  Intrinsics intrinsics;  // the camera every window's reconstruction starts with
  std::vector<std::vector<Vec3d>> bearings;
  std::vector<std::vector<TrackRef>> frame_refs;
};

SequenceView MakeSequenceView(const TrackSet& tracks, const Intrinsics& intrinsics) {
  SequenceView view{tracks, intrinsics, TrackBearings(tracks, intrinsics), {}};
  view.frame_refs.resize(tracks.frame_names.size());
  for (int t = 0; t < static_cast<int>(tracks.tracks.size()); ++t) {
    const auto& obs = tracks.tracks[t].observations;
    for (int k = 0; k < static_cast<int>(obs.size()); ++k) view.frame_refs[obs[k].frame].push_back({t, k});
  }
  return view;
}

void CheckTracks(const TrackSet& tracks, const Intrinsics& intrinsics) {
  const int n = static_cast<int>(tracks.frame_names.size());
  if (n < 2) throw InvalidArgument("local reconstruction: " + std::to_string(n) + " keyframes: expected at least 2");
  if (tracks.width != intrinsics.width || tracks.height != intrinsics.height)
    throw InvalidArgument("local reconstruction: tracks of " + std::to_string(tracks.width) + "x" +
                          std::to_string(tracks.height) + " images, camera of " + std::to_string(intrinsics.width) +
                          "x" + std::to_string(intrinsics.height));
  for (std::size_t t = 0; t < tracks.tracks.size(); ++t) {
    int previous = -1;
    for (const Observation& o : tracks.tracks[t].observations) {
      if (o.frame < 0 || o.frame >= n || o.frame <= previous)
        throw InvalidArgument("track " + std::to_string(t) + ": observation in frame " + std::to_string(o.frame) +
                              ": expected frames ascending in [0, " + std::to_string(n) + ")");
      previous = o.frame;
    }
  }
}

// The state of one window while it is being reconstructed.
class WindowBuilder {
 public:
  WindowBuilder(const SequenceView& view, const LocalReconstructionOptions& options, int first, int last)
      : view_(view), options_(options) {
    run_.first_frame = first;
    run_.last_frame = last;
    run_.reconstruction.intrinsics = view.intrinsics;
    for (int f = first; f <= last; ++f) {
      FrameRegistration reg;
      reg.frame = f;
      run_.frames.push_back(reg);
    }
  }

  SubReconstruction Build() {
    if (!FindBasePair()) return std::move(run_);
    TriangulateTracks();
    for (FrameRegistration& reg : run_.frames)
      if (!reg.registered && Resect(reg)) TriangulateTracks();
    for (int round = 0; round < options_.refinement_rounds; ++round) {
      RefinePoses();
      TriangulateTracks();
    }
    Summarize();
    RejectIfTooFewPoints();
    return std::move(run_);
  }

 private:
  FrameRegistration& Reg(int frame) { return run_.frames[frame - run_.first_frame]; }
  std::map<int, Pose>& poses() { return run_.reconstruction.poses; }

  // The bearings of the tracks seen in both frames, in corresponding order.
  void Common(int a, int b, std::vector<Vec3d>& ba, std::vector<Vec3d>& bb) const {
    const auto& ra = view_.frame_refs[a];
    const auto& rb = view_.frame_refs[b];
    for (std::size_t i = 0, j = 0; i < ra.size() && j < rb.size();) {
      if (ra[i].track < rb[j].track) ++i;
      else if (rb[j].track < ra[i].track) ++j;
      else {
        ba.push_back(view_.bearings[ra[i].track][ra[i].k]);
        bb.push_back(view_.bearings[rb[j].track][rb[j].k]);
        ++i, ++j;
      }
    }
  }

  bool FindBasePair() {
    std::string reasons;
    for (int a = run_.first_frame; a < run_.last_frame; ++a)
      for (int b = a + 1; b <= std::min(run_.last_frame, a + options_.max_base_gap); ++b) {
        std::vector<Vec3d> ba, bb;
        Common(a, b, ba, bb);
        RelativePoseOptions o = options_.relative;
        o.ransac.seed = MixSeed(options_.seed, static_cast<std::uint64_t>(a) * 7919 + static_cast<std::uint64_t>(b));
        const RelativePose rel = EstimateRelativePose(ba, bb, o);
        if (!rel.ok()) {
          const std::string why = std::to_string(a) + "-" + std::to_string(b) + ": " + ToString(rel.status) + " (" +
                                  rel.message + ")";
          run_.rejected_base_pairs.push_back(why);
          reasons += (reasons.empty() ? "" : "; ") + why;
          continue;
        }
        run_.base_frame1 = a, run_.base_frame2 = b;
        poses()[a] = Pose{};
        poses()[b] = rel.pose;
        for (int f : {a, b}) {
          FrameRegistration& reg = Reg(f);
          reg.registered = true;
          reg.method = "base";
          reg.correspondences = static_cast<int>(ba.size());
          reg.inliers = static_cast<int>(rel.inliers.size());
        }
        return true;
      }
    for (FrameRegistration& reg : run_.frames) reg.failure = "no base pair in frames " + std::to_string(run_.first_frame) +
                                                             "-" + std::to_string(run_.last_frame) + ": " + reasons;
    return false;
  }

  bool Resect(FrameRegistration& reg) {
    std::vector<Vec3d> bearings, points;
    for (const TrackRef& r : view_.frame_refs[reg.frame]) {
      auto it = run_.reconstruction.points.find(r.track);
      if (it == run_.reconstruction.points.end()) continue;
      bearings.push_back(view_.bearings[r.track][r.k]);
      points.push_back(it->second.xyz);
    }
    AbsolutePoseOptions o = options_.absolute;
    o.ransac.seed = MixSeed(options_.seed, 0xabc0000ull + static_cast<std::uint64_t>(reg.frame));
    const AbsolutePose abs = EstimateAbsolutePose(bearings, points, o);
    reg.correspondences = static_cast<int>(bearings.size());
    reg.inliers = static_cast<int>(abs.inliers.size());
    if (!abs.ok()) {
      reg.failure = std::string("resection: ") + ToString(abs.status) + " (" + abs.message + ")";
      return false;
    }
    reg.registered = true;
    reg.method = "resection";
    reg.failure.clear();
    poses()[reg.frame] = abs.pose;
    return true;
  }

  // Every track with ≥ 2 observations in registered frames, from scratch.
  void TriangulateTracks() {
    window_pose_.assign(run_.frames.size(), nullptr);
    for (const auto& [frame, pose] : poses()) window_pose_[frame - run_.first_frame] = &pose;
    std::vector<int> ids;
    for (const auto& [frame, pose] : poses())
      for (const TrackRef& r : view_.frame_refs[frame]) ids.push_back(r.track);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    auto& points = run_.reconstruction.points;
    points.clear();
    for (int t : ids) {
      const auto& obs = view_.tracks.tracks[t].observations;
      std::vector<ViewRay> rays;
      std::vector<int> ks;
      for (int k = 0; k < static_cast<int>(obs.size()); ++k) {
        const int w = obs[k].frame - run_.first_frame;
        if (w < 0 || w >= static_cast<int>(window_pose_.size()) || !window_pose_[w]) continue;
        rays.push_back(MakeRay(*window_pose_[w], view_.bearings[t][k]));
        ks.push_back(k);
      }
      if (rays.size() < 2) continue;
      const TriangulatedPoint p = TriangulatePoint(rays, options_.triangulation);
      if (!p.ok()) continue;
      ReconstructedPoint& rp = points[t];
      rp.xyz = p.xyz;
      for (int v : p.inlier_views) rp.observations.push_back(obs[ks[v]]);
      angle_deg_[t] = p.angle_deg;
    }
  }

  // Each pose but the first base frame's (the gauge) on its inlier points.
  void RefinePoses() {
    for (auto& [frame, pose] : poses()) {
      if (frame == run_.base_frame1) continue;
      std::vector<Vec3d> bearings, points;
      for (const TrackRef& r : view_.frame_refs[frame]) {
        auto it = run_.reconstruction.points.find(r.track);
        if (it == run_.reconstruction.points.end()) continue;
        const auto& o = it->second.observations;
        if (std::none_of(o.begin(), o.end(), [&](const Observation& x) { return x.frame == frame; })) continue;
        bearings.push_back(view_.bearings[r.track][r.k]);
        points.push_back(it->second.xyz);
      }
      pose = RefineAbsolutePose(bearings, points, pose);
    }
  }

  void RejectIfTooFewPoints() {
    const int points = static_cast<int>(run_.reconstruction.points.size());
    if (points >= options_.min_points) return;
    const std::string why = "only " + std::to_string(points) + " point(s) triangulated in frames " +
                            std::to_string(run_.first_frame) + "-" + std::to_string(run_.last_frame) + " (need " +
                            std::to_string(options_.min_points) + "): too little texture or parallax";
    for (FrameRegistration& reg : run_.frames) {
      reg.registered = false;
      reg.method.clear();
      reg.failure = why;
    }
    run_.reconstruction.poses.clear();
    run_.reconstruction.points.clear();
  }

  void Summarize() {
    std::vector<double> angles;
    double sum2 = 0;
    std::int64_t count = 0;
    for (const auto& [t, p] : run_.reconstruction.points) {
      angles.push_back(angle_deg_[t]);
      const auto& obs = view_.tracks.tracks[t].observations;
      for (const Observation& o : p.observations) {
        ++Reg(o.frame).observations;
        const auto k = std::find_if(obs.begin(), obs.end(), [&](const Observation& x) { return x.frame == o.frame; }) -
                       obs.begin();
        sum2 += std::pow(AngularError(MakeRay(poses().at(o.frame), view_.bearings[t][k]), p.xyz), 2);
        ++count;
      }
    }
    run_.median_triangulation_angle_deg = Median(angles);
    run_.rms_error_rad = count > 0 ? std::sqrt(sum2 / static_cast<double>(count)) : 0;
  }

  const SequenceView& view_;
  const LocalReconstructionOptions& options_;
  SubReconstruction run_;
  std::map<int, double> angle_deg_;  // per track, of its last triangulation
  std::vector<const Pose*> window_pose_;  // per window frame: its pose, null when not registered
};

// First frames of the windows: every (frames_per_run − run_overlap) frames,
// plus one that ends at the last frame.
std::vector<int> WindowStarts(int n, int length, int overlap) {
  std::vector<int> starts;
  const int stride = length - overlap;
  int s = 0;
  for (; s + length - 1 < n - 1; s += stride) starts.push_back(s);
  const int last = std::max(0, n - length);
  if (starts.empty() || starts.back() < last) starts.push_back(last);
  return starts;
}

}  // namespace

void LocalReconstructionOptions::Check() const {
  if (!(noise_px > 0) || !std::isfinite(noise_px))
    throw InvalidArgument("local reconstruction noise " + std::to_string(noise_px) + " px: expected a finite value > 0");
  if (!(triangulation_sigmas > 0))
    throw InvalidArgument("triangulation threshold " + std::to_string(triangulation_sigmas) + " sigma: expected > 0");
  if (frames_per_run < 2)
    throw InvalidArgument("frames per run " + std::to_string(frames_per_run) + ": expected at least 2");
  if (run_overlap < 0 || run_overlap >= frames_per_run)
    throw InvalidArgument("run overlap " + std::to_string(run_overlap) + ": expected a value in [0, frames per run " +
                          std::to_string(frames_per_run) + ")");
  if (max_base_gap < 1) throw InvalidArgument("maximum base gap " + std::to_string(max_base_gap) + ": expected >= 1");
  if (refinement_rounds < 0)
    throw InvalidArgument("refinement rounds " + std::to_string(refinement_rounds) + ": expected >= 0");
  if (min_points < 0) throw InvalidArgument("minimum points " + std::to_string(min_points) + ": expected >= 0");
}

LocalReconstruction ReconstructLocally(const TrackSet& tracks, const Intrinsics& intrinsics,
                                       const LocalReconstructionOptions& options) {
  options.Check();
  intrinsics.Validate("local reconstruction camera");
  CheckTracks(tracks, intrinsics);
  LocalReconstructionOptions o = options;
  const double sigma = PixelNoiseToAngle(intrinsics, options.noise_px);
  o.relative.ransac.noise_angle_rad = sigma;
  o.absolute.ransac.noise_angle_rad = sigma;
  o.triangulation.max_error_rad = sigma * options.triangulation_sigmas;
  o.relative.Check(), o.absolute.Check(), o.triangulation.Check();

  const SequenceView view = MakeSequenceView(tracks, intrinsics);
  const int n = static_cast<int>(tracks.frame_names.size());
  const std::vector<int> starts = WindowStarts(n, std::min(o.frames_per_run, n), o.run_overlap);
  LocalReconstruction out;
  out.runs.resize(starts.size());
  ParallelFor(0, static_cast<std::int64_t>(starts.size()), [&](std::int64_t r0, std::int64_t r1) {
    for (std::int64_t r = r0; r < r1; ++r) {
      const int first = starts[r], last = std::min(n - 1, first + o.frames_per_run - 1);
      out.runs[r] = WindowBuilder(view, o, first, last).Build();
    }
  });

  // Frames no run registered, with every run's reason.
  std::vector<FrameRegistration> best(n);
  std::vector<bool> registered(n, false);
  for (int f = 0; f < n; ++f) best[f].frame = f;
  for (const SubReconstruction& run : out.runs)
    for (const FrameRegistration& reg : run.frames) {
      if (reg.registered) registered[reg.frame] = true;
      else best[reg.frame].failure += (best[reg.frame].failure.empty() ? "" : " | ") + reg.failure;
    }
  for (int f = 0; f < n; ++f)
    if (!registered[f]) out.unregistered.push_back(best[f]);
  return out;
}

}  // namespace v2m::sfm
