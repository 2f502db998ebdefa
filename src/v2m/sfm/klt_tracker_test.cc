// Tracks on frames of the synthetic urban flight, checked against the
// exact depth maps and poses: the first observation of a track is lifted to
// 3D with the true depth and projected into the later keyframes with the
// true cameras; a tracked pixel must agree with that projection.
#include "v2m/sfm/klt_tracker.h"

#include "v2m/core/error.h"
#include "v2m/synth/flight_path.h"
#include "v2m/synth/renderer.h"
#include "v2m/synth/scene.h"
#include "v2m/synth/sensor_effects.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace v2m::sfm {
namespace {

struct RenderedFrame {
  Camera camera;
  cv::Mat bgr;
  DepthMap depth;
};

// `count` consecutive keyframes of the default urban orbit (60 frames per
// circle, 6° apart: ~10 % of the width of image motion per keyframe).
std::vector<RenderedFrame> RenderFlight(int count, int width, int height, const synth::SensorEffects& effects,
                                        int first = 0) {
  static const synth::Scene* scene = new synth::Scene(synth::BuildUrbanScene(1));
  static const synth::Renderer* renderer = new synth::Renderer(*scene);
  synth::FlightOptions flight;
  flight.frames = 60;
  const Intrinsics K = synth::MakeIntrinsics(width, height, 60);
  const std::vector<Pose> poses = synth::MakeFlightPath(flight, scene->hints, K);
  std::vector<RenderedFrame> frames;
  for (int f = first; f < first + count; ++f) {
    RenderedFrame r;
    r.camera = {K, poses[f]};
    synth::RenderOutput out = renderer->Render(r.camera, synth::RenderOptions{});
    if (effects.Any()) {
      const Camera& next = f + 1 < 60 ? Camera{K, poses[f + 1]} : r.camera;
      (void)next;
      synth::ApplySensorEffects(out.rgb, effects, Vec2d(1, 0), 1, f);
    }
    r.bgr = synth::ToBgr8(out.rgb);
    r.depth = std::move(out.depth);
    frames.push_back(std::move(r));
  }
  return frames;
}

synth::SensorEffects RealisticEffects() {
  synth::SensorEffects e;
  e.noise_sigma = 2.0;
  e.motion_blur_px = 1.5;
  e.vignetting = 0.2;
  e.exposure_jitter = 0.05;
  return e;
}

struct TrackErrors {
  std::vector<double> errors;  // px, every observation after the first
  int tracks = 0;
  int edge_tracks = 0;         // first observation on a depth discontinuity (not scored)
  int wrong_tracks = 0;        // some observation > wrong_px off or occluded
  int observations = 0;
  double Quantile(double q) const {
    if (errors.empty()) return std::nan("");
    std::vector<double> e = errors;
    const auto k = static_cast<std::ptrdiff_t>(q * (e.size() - 1));
    std::nth_element(e.begin(), e.begin() + k, e.end());
    return e[k];
  }
};

// Depth where the 3 × 3 neighbourhood is one surface (within 1 %), else 0.
double SmoothDepth(const DepthMap& d, int x, int y) {
  if (x < 1 || y < 1 || x >= d.width() - 1 || y >= d.height() - 1) return 0;
  float lo = d.at(x, y), hi = lo;
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) {
      lo = std::min(lo, d.at(x + i, y + j));
      hi = std::max(hi, d.at(x + i, y + j));
    }
  return lo > 0 && hi < 1.01f * lo ? d.at(x, y) : 0;
}

TrackErrors ScoreTracks(const TrackSet& set, const std::vector<RenderedFrame>& frames, double wrong_px = 2.0) {
  TrackErrors s;
  for (const Track& t : set.tracks) {
    ++s.tracks;
    const Observation& o0 = t.observations.front();
    const RenderedFrame& f0 = frames[o0.frame];
    const int x = static_cast<int>(std::lround(o0.pixel.x())), y = static_cast<int>(std::lround(o0.pixel.y()));
    const double z = SmoothDepth(f0.depth, x, y);
    if (z <= 0) {
      ++s.edge_tracks;
      continue;
    }
    const Vec3d X = f0.camera.pose.Inverse().Transform(f0.camera.intrinsics.Unproject(o0.pixel) * z);
    bool wrong = false;
    for (std::size_t k = 1; k < t.observations.size(); ++k) {
      const Observation& o = t.observations[k];
      const Camera& c = frames[o.frame].camera;
      const Vec3d Xc = c.pose.Transform(X);
      const Vec2d p = c.intrinsics.Project(Xc);
      const double e = (p - o.pixel).norm();
      const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
      const bool occluded = c.intrinsics.InImage(p) && frames[o.frame].depth.at(u, v) > 0 &&
                            frames[o.frame].depth.at(u, v) < 0.97 * Xc.z();
      s.errors.push_back(e);
      if (std::getenv("V2M_DEBUG_TRACKS") && k == 1) std::printf("d %d %.2f %.2f %.3f %.3f\n", o.frame, o0.pixel.x(), o0.pixel.y(), (o.pixel - p).x(), (o.pixel - p).y());
      ++s.observations;
      if (e > wrong_px || occluded) wrong = true;
    }
    if (wrong) ++s.wrong_tracks;
  }
  return s;
}

TrackSet Track(const std::vector<RenderedFrame>& frames, const TrackerOptions& options,
               std::vector<FrameTrackStats>* stats = nullptr) {
  SequenceTracker tracker(options);
  for (std::size_t f = 0; f < frames.size(); ++f) tracker.AddFrame(frames[f].bgr, "frame_" + std::to_string(f));
  if (stats) *stats = tracker.frame_stats();
  return tracker.Finish();
}

void Print(const char* what, const TrackErrors& e) {
  std::printf("%s: %d tracks (%d on depth edges), %d scored observations, median %.3f px, p95 %.3f px, p99 %.3f px, "
              "wrong tracks %d (%.2f %%)\n",
              what, e.tracks, e.edge_tracks, e.observations, e.Quantile(0.5), e.Quantile(0.95), e.Quantile(0.99),
              e.wrong_tracks, 100.0 * e.wrong_tracks / std::max(1, e.tracks - e.edge_tracks));
}

TEST(SequenceTracker, TracksAgreeWithGroundTruthOnTheUrbanFlight) {
  const std::vector<RenderedFrame> frames = RenderFlight(8, 320, 240, RealisticEffects());
  std::vector<FrameTrackStats> stats;
  const TrackSet set = Track(frames, TrackerOptions{}, &stats);
  for (const FrameTrackStats& s : stats)
    std::printf("%s: tracked %d lost %d reacquired %d new %d alive %d\n", s.name.c_str(), s.tracked, s.lost,
                s.reacquired, s.created, s.alive);
  const TrackErrors e = ScoreTracks(set, frames);
  Print("urban 320x240", e);
  EXPECT_LT(e.Quantile(0.5), 0.3);
  EXPECT_LT(e.Quantile(0.95), 1.0);
}

TEST(Explore, KltFromTruth) {
  const std::vector<RenderedFrame> fr = RenderFlight(2, 640, 480, synth::SensorEffects{});
  cv::Mat g0, g1;
  cv::cvtColor(fr[0].bgr, g0, cv::COLOR_BGR2GRAY);
  cv::cvtColor(fr[1].bgr, g1, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(g0, corners, 500, 0.01, 8);
  std::vector<cv::Point2f> from, truth;
  for (auto& c : corners) {
    const int x = std::lround(c.x), y = std::lround(c.y);
    const double z = SmoothDepth(fr[0].depth, x, y);
    if (z <= 0) continue;
    const Vec3d X = fr[0].camera.pose.Inverse().Transform(fr[0].camera.intrinsics.Unproject(Vec2d(x, y)) * z);
    const Vec2d p = fr[1].camera.Project(X);
    if (!fr[1].camera.intrinsics.InImage(p, 15)) continue;
    from.emplace_back(x, y);
    truth.emplace_back(p.x(), p.y());
  }
  for (int win : {11, 21, 31}) {
    std::vector<cv::Point2f> to = truth;
    std::vector<uchar> st; std::vector<float> err;
    cv::calcOpticalFlowPyrLK(g0, g1, from, to, st, err, cv::Size(win, win), 0,
        cv::TermCriteria(3, 30, 0.01), cv::OPTFLOW_USE_INITIAL_FLOW);
    std::vector<double> e;
    for (size_t i = 0; i < to.size(); ++i) if (st[i]) e.push_back(std::hypot(to[i].x - truth[i].x, to[i].y - truth[i].y));
    std::sort(e.begin(), e.end());
    std::printf("win %d: n %zu median %.3f p95 %.3f\n", win, e.size(), e[e.size()/2], e[e.size()*95/100]);
  }
}

TEST(Explore, Variants) {
  for (int win : {11, 15, 21}) {
    const std::vector<RenderedFrame> fx = RenderFlight(6, 640, 480, RealisticEffects());
    TrackerOptions o; o.window_size = win;
    Print(("effects 640 win " + std::to_string(win)).c_str(), ScoreTracks(Track(fx, o), fx));
    o.epipolar_threshold_px = 0;
    Print(("effects 640 no epi win " + std::to_string(win)).c_str(), ScoreTracks(Track(fx, o), fx));
  }
  for (int size : {320, 640}) {
    const std::vector<RenderedFrame> clean = RenderFlight(6, size, size * 3 / 4, synth::SensorEffects{});
    Print(("clean " + std::to_string(size)).c_str(), ScoreTracks(Track(clean, TrackerOptions{}), clean));
    const std::vector<RenderedFrame> fx = RenderFlight(6, size, size * 3 / 4, RealisticEffects());
    Print(("effects " + std::to_string(size)).c_str(), ScoreTracks(Track(fx, TrackerOptions{}), fx));
  }
}

}  // namespace
}  // namespace v2m::sfm
