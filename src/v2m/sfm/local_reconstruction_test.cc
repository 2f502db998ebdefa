#include "v2m/sfm/local_reconstruction.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/eval/pose_alignment.h"
#include "v2m/sfm/bearing_vectors.h"
#include "v2m/sfm/synthetic_tracks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace v2m::sfm {
namespace {

// The measured flight: 80 frames of the urban orbit at 640×480, σ = 0.5 px,
// 5 % outlier tracks.
const SyntheticTracks& Flight() {
  static const SyntheticTracks flight = [] {
    SyntheticFlightOptions o;
    o.flight.frames = 80;
    o.tracks.noise_px = 0.5;
    o.tracks.outlier_fraction = 0.05;
    return MakeSyntheticFlight(o, 1);
  }();
  return flight;
}

// The frames [first, last] of a track set, renumbered from 0.
TrackSet Cut(const TrackSet& in, int first, int last) {
  TrackSet out;
  out.width = in.width, out.height = in.height;
  out.frame_names.assign(in.frame_names.begin() + first, in.frame_names.begin() + last + 1);
  for (const Track& t : in.tracks) {
    Track c;
    for (Observation o : t.observations)
      if (o.frame >= first && o.frame <= last) o.frame -= first, c.observations.push_back(o);
    out.tracks.push_back(c);  // keep the ids (possibly empty)
  }
  return out;
}

struct Accuracy {
  double rotation_deg = 0, centre_percent = 0;  // medians over every frame of every run
};

// Each run aligned to the truth by a 7-DoF similarity (orientations, then
// scale and translation from the centres: 3 centres on an arc are too close
// to collinear for Umeyama on the centres alone).
Accuracy Evaluate(const LocalReconstruction& lr, const std::vector<Pose>& truth) {
  std::vector<double> rot, cen;
  double length = 0;
  for (std::size_t i = 1; i < truth.size(); ++i) length += (truth[i].Center() - truth[i - 1].Center()).norm();
  for (const SubReconstruction& run : lr.runs) {
    EXPECT_TRUE(run.ok()) << "run " << run.first_frame;
    std::vector<Pose> est, tru;
    for (const auto& [f, p] : run.reconstruction.poses) est.push_back(p), tru.push_back(truth[f]);
    eval::PoseEvalOptions o;
    o.alignment = eval::PoseAlignment::kOrientations;
    const eval::PoseEvaluation e = eval::EvaluatePoses(est, tru, o);
    for (const eval::FramePoseError& f : e.per_frame) rot.push_back(f.rotation_deg), cen.push_back(100 * f.centre / length);
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  return {median(rot), median(cen)};
}

LocalReconstruction Reconstruct(const TrackSet& tracks, double focal, const LocalReconstructionOptions& o = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  LocalReconstruction lr = ReconstructLocally(tracks, InitialIntrinsics(tracks.width, tracks.height, focal), o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("local reconstruction: %zu frames, %zu runs, %.1f ms per keyframe (wall, %d threads)\n",
              tracks.frame_names.size(), lr.runs.size(), 1e3 * s / tracks.frame_names.size(), ThreadCount());
  return lr;
}

TEST(LocalReconstruction, UrbanFlightExactFocal) {
  const SyntheticTracks& st = Flight();
  const LocalReconstruction lr = Reconstruct(st.tracks, st.intrinsics.fx);
  EXPECT_TRUE(lr.unregistered.empty());
  EXPECT_EQ(lr.runs.size(), 77u);  // windows i .. i+3 of the 80 frames
  for (const SubReconstruction& run : lr.runs) {  // the camera they start from, for the merge's BA
    EXPECT_EQ(run.reconstruction.intrinsics.width, st.tracks.width);
    EXPECT_EQ(run.reconstruction.intrinsics.fx, st.intrinsics.fx);
  }
  const Accuracy a = Evaluate(lr, st.poses);
  std::printf("exact focal: median rotation error %.4f deg, median centre error %.5f %% of the trajectory\n",
              a.rotation_deg, a.centre_percent);
  EXPECT_LT(a.rotation_deg, 0.06);
  EXPECT_LT(a.centre_percent, 0.03);
}

TEST(LocalReconstruction, UrbanFlightFocalTenPercentOff) {
  const SyntheticTracks& st = Flight();
  const LocalReconstruction lr = Reconstruct(st.tracks, 1.1 * st.intrinsics.fx);
  EXPECT_TRUE(lr.unregistered.empty());
  const Accuracy a = Evaluate(lr, st.poses);
  std::printf("focal +10 %%: median rotation error %.4f deg, median centre error %.5f %% of the trajectory\n",
              a.rotation_deg, a.centre_percent);
  EXPECT_LT(a.rotation_deg, 0.5);  // the wrong focal length, which the final BA refines
  EXPECT_LT(a.centre_percent, 0.05);
}

TEST(LocalReconstruction, ReportsAndRejectsOutliers) {
  const SyntheticTracks& st = Flight();
  const TrackSet tracks = Cut(st.tracks, 0, 11);
  LocalReconstructionOptions o;
  o.noise_px = 0.5;  // the true noise (the default leaves room for a wrong focal length)
  const LocalReconstruction lr = Reconstruct(tracks, st.intrinsics.fx, o);
  ASSERT_EQ(lr.runs.size(), 9u);  // windows i .. i+3 of the 12 frames
  std::int64_t straddling = 0, mixed = 0;
  for (const SubReconstruction& run : lr.runs) {
    EXPECT_EQ(run.base_frame1, run.first_frame);
    EXPECT_EQ(run.base_frame2, run.first_frame + 1);
    EXPECT_GT(run.median_triangulation_angle_deg, 1.5);
    EXPECT_GT(run.reconstruction.points.size(), 300u);
    // σ = 0.5 px per coordinate: an RMS angular error of about 0.7 px / f.
    EXPECT_GT(run.rms_error_rad * st.intrinsics.fx, 0.4);
    EXPECT_LT(run.rms_error_rad * st.intrinsics.fx, 0.9);
    for (const FrameRegistration& f : run.frames) {
      EXPECT_TRUE(f.registered) << f.failure;
      EXPECT_GT(f.inliers, 0.7 * f.correspondences);
      EXPECT_LE(f.inliers, f.correspondences);
      EXPECT_GT(f.observations, 300);
    }
    // A track that jumps onto a wrong point inside the window: its point
    // must not mix observations from both sides of the jump. (A track wholly
    // after its jump in the window is a consistent track of a wrong point
    // and cannot be told apart within three frames; the merge and the BA see
    // the longer track.)
    for (const auto& [id, p] : run.reconstruction.points) {
      if (!st.outlier[id]) continue;
      const int jump_frame = st.tracks.tracks[id].observations[st.jump[id]].frame;
      if (jump_frame <= run.first_frame || jump_frame > run.last_frame) continue;
      ++straddling;
      bool before = false, after = false;
      for (const Observation& o : p.observations) (o.frame < jump_frame ? before : after) = true;
      mixed += before && after;
    }
  }
  std::printf("points of tracks that jump inside their window: %lld, mixing both sides: %lld\n",
              static_cast<long long>(straddling), static_cast<long long>(mixed));
  EXPECT_GT(straddling, 20);
  // Without the outlier test every such point would mix; what stays are
  // small jumps and jumps along the epipolar line (measured: 20 %).
  EXPECT_LT(mixed, 0.3 * straddling);
}

TEST(LocalReconstruction, SameSeedSameResultAnyThreadCount) {
  const TrackSet tracks = Cut(Flight().tracks, 20, 27);
  const double f = Flight().intrinsics.fx;
  SetThreadCount(1);
  const LocalReconstruction a = Reconstruct(tracks, f);
  SetThreadCount(2);
  const LocalReconstruction b = Reconstruct(tracks, f);
  SetThreadCount(0);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t r = 0; r < a.runs.size(); ++r) {
    const Reconstruction &x = a.runs[r].reconstruction, &y = b.runs[r].reconstruction;
    ASSERT_EQ(x.poses.size(), y.poses.size());
    for (const auto& [frame, pose] : x.poses) {
      EXPECT_EQ(pose.R, y.poses.at(frame).R);
      EXPECT_EQ(pose.t, y.poses.at(frame).t);
    }
    ASSERT_EQ(x.points.size(), y.points.size());
    for (const auto& [id, p] : x.points) EXPECT_EQ(p.xyz, y.points.at(id).xyz);
  }
}

TEST(LocalReconstruction, DuplicateFrameSkipsToTheNextForTheBasePair) {
  // Frame 3 repeats frame 2 (a duplicate frame of a video): the window
  // starting at 2 takes the base pair 2–4 and resects 3.
  const SyntheticTracks& st = Flight();
  TrackSet tracks = Cut(st.tracks, 0, 7);
  for (Track& t : tracks.tracks) {
    std::vector<Observation> kept;
    Observation at2;
    bool has2 = false;
    for (const Observation& o : t.observations) {
      if (o.frame == 2) at2 = o, has2 = true;
      if (o.frame != 3) kept.push_back(o);
      if (o.frame == 3 && has2) kept.push_back({3, at2.pixel});
    }
    t.observations = kept;
  }
  const LocalReconstruction lr = Reconstruct(tracks, st.intrinsics.fx);
  const SubReconstruction& run = lr.runs.at(2);
  ASSERT_EQ(run.first_frame, 2);
  EXPECT_EQ(run.base_frame1, 2);
  EXPECT_EQ(run.base_frame2, 4);
  ASSERT_FALSE(run.rejected_base_pairs.empty());
  EXPECT_EQ(run.rejected_base_pairs[0].rfind("2-3: pure rotation", 0), 0u) << run.rejected_base_pairs[0];
  EXPECT_TRUE(run.frames[1].registered) << run.frames[1].failure;
  EXPECT_EQ(run.frames[1].method, "resection");
  EXPECT_TRUE(lr.unregistered.empty());
}

TEST(LocalReconstruction, PureRotationIsReportedNotReconstructed) {
  // The camera turns on the spot: every frame has the centre of frame 0.
  static const synth::Scene scene = synth::BuildUrbanScene(1);
  const synth::Renderer renderer(scene);
  const Intrinsics K = synth::MakeIntrinsics(640, 480, 60);
  std::vector<Pose> poses;
  for (int i = 0; i < 6; ++i) poses.push_back(synth::LookPose(Vec3d(0, -60, 70), 1.5 + 0.05 * i, 0.7));
  const SyntheticTracks st = MakeSyntheticTracks(scene, renderer, poses, K, SyntheticTrackOptions(), 3);
  const LocalReconstruction lr = Reconstruct(st.tracks, K.fx);
  for (const SubReconstruction& run : lr.runs) EXPECT_FALSE(run.ok());
  ASSERT_EQ(lr.unregistered.size(), 6u);
  for (const FrameRegistration& f : lr.unregistered) {
    EXPECT_FALSE(f.registered);
    EXPECT_NE(f.failure.find("pure rotation"), std::string::npos) << f.failure;
  }
}

TEST(LocalReconstruction, TooFewTracksIsAReportedFailure) {
  TrackSet tracks = Cut(Flight().tracks, 0, 4);
  tracks.tracks.resize(40);  // a handful of observations per frame
  const LocalReconstruction lr = Reconstruct(tracks, Flight().intrinsics.fx);
  EXPECT_EQ(lr.unregistered.size(), 5u);
  for (const FrameRegistration& f : lr.unregistered) EXPECT_NE(f.failure.find("too few"), std::string::npos) << f.failure;
}

TEST(LocalReconstruction, BadInputThrows) {
  const Intrinsics K = InitialIntrinsics(640, 480);
  TrackSet one;
  one.width = 640, one.height = 480;
  one.frame_names = {"a"};
  EXPECT_THROW(ReconstructLocally(one, K, {}), InvalidArgument);
  TrackSet bad = Cut(Flight().tracks, 0, 3);
  EXPECT_THROW(ReconstructLocally(bad, InitialIntrinsics(800, 600), {}), InvalidArgument);
  bad.tracks[0].observations = {{0, Vec2d(1, 1)}, {7, Vec2d(2, 2)}};
  EXPECT_THROW(ReconstructLocally(bad, K, {}), InvalidArgument);
  LocalReconstructionOptions o;
  o.run_overlap = o.frames_per_run;
  EXPECT_THROW(ReconstructLocally(Cut(Flight().tracks, 0, 3), K, o), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
