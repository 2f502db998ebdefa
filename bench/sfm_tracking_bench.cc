// KLT tracks on the synthetic urban flight with sensor effects on (noise
// σ = 2, motion blur 1.5 px, vignetting 0.2, exposure jitter 0.05): time per
// keyframe of SequenceTracker::AddFrame (rendering excluded), tracks per
// frame, mean track length, and the pixel error of every observation against
// the ground truth (the first observation lifted with the exact depth and
// projected with the exact poses; tracks starting on a depth discontinuity
// are not scored).
//
//   v2m_bench_sfm_tracking [--size 640x480] [--frames 30] [--threads N] [--window PX] [--json]
//
// The default orbit has 60 keyframes per circle (6° apart, ~10 % of the
// image width of motion between keyframes); more than 60 frames fly the
// circle again (the 60 renderings are cached), which shows the tracker's
// memory: the peak resident size grows with the observations only.
// --json prints one object.
#include "v2m/core/parallel.h"
#include "v2m/sfm/klt_tracker.h"
#include "v2m/synth/flight_path.h"
#include "v2m/synth/renderer.h"
#include "v2m/synth/scene.h"
#include "v2m/synth/sensor_effects.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

using namespace v2m;

namespace {

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)];
}

struct Frame {
  Camera camera;
  DepthMap depth;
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

struct Score {
  std::vector<double> errors;
  int scored_tracks = 0, wrong_tracks = 0;
};

Score ScoreTracks(const sfm::TrackSet& set, const std::vector<Frame>& frames) {
  Score s;
  for (const sfm::Track& t : set.tracks) {
    const sfm::Observation& o0 = t.observations.front();
    const Frame& f0 = frames[o0.frame % frames.size()];
    const double z = SmoothDepth(f0.depth, static_cast<int>(std::lround(o0.pixel.x())),
                                 static_cast<int>(std::lround(o0.pixel.y())));
    if (z <= 0) continue;
    const Vec3d X = f0.camera.pose.Inverse().Transform(f0.camera.intrinsics.Unproject(o0.pixel) * z);
    ++s.scored_tracks;
    bool wrong = false;
    for (std::size_t k = 1; k < t.observations.size(); ++k) {
      const Camera& camera = frames[t.observations[k].frame % frames.size()].camera;
      const double e = (camera.Project(X) - t.observations[k].pixel).norm();
      s.errors.push_back(e);
      wrong |= e > 2.0;
    }
    s.wrong_tracks += wrong;
  }
  return s;
}

// Peak resident set size of this process (VmHWM), MiB; 0 when unknown.
double PeakRssMiB() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0;
  char line[256];
  double kib = 0;
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, "VmHWM: %lf kB", &kib) == 1) break;
  std::fclose(f);
  return kib / 1024;
}

}  // namespace

int main(int argc, char** argv) {
  int width = 640, height = 480, frames = 30, threads = 0, window = 0;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--size") && i + 1 < argc) {
      if (std::sscanf(argv[++i], "%dx%d", &width, &height) != 2) return std::fprintf(stderr, "bad --size\n"), 2;
    } else if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--window") && i + 1 < argc) {
      window = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--json")) {
      json = true;
    } else {
      std::fprintf(stderr, "usage: %s [--size WxH] [--frames N] [--threads N] [--window PX] [--json]\n", argv[0]);
      return 2;
    }
  }
  if (frames < 2 || width < 64 || height < 64) {
    std::fprintf(stderr, "--frames must be at least 2, the size at least 64x64\n");
    return 2;
  }
  SetThreadCount(threads);
  const synth::Scene scene = synth::BuildUrbanScene(1);
  const synth::Renderer renderer(scene);
  synth::FlightOptions flight;
  flight.frames = 60;
  const Intrinsics K = synth::MakeIntrinsics(width, height, 60);
  const std::vector<Pose> poses = synth::MakeFlightPath(flight, scene.hints, K);
  synth::SensorEffects effects;
  effects.noise_sigma = 2.0;
  effects.motion_blur_px = 1.5;
  effects.vignetting = 0.2;
  effects.exposure_jitter = 0.05;

  sfm::TrackerOptions tracker_options;
  if (window > 0) tracker_options.window_size = window;  // KLT's window (the affine fit's is separate)
  sfm::SequenceTracker tracker{tracker_options};
  std::vector<Frame> truth;  // per frame of the orbit
  std::vector<cv::Mat> images;
  std::vector<double> ms, cpu_ms;
  for (int f = 0; f < frames; ++f) {
    const int o = f % 60;
    if (o == static_cast<int>(images.size())) {
      synth::RenderOutput out = renderer.Render({K, poses[o]}, synth::RenderOptions{});
      synth::ApplySensorEffects(out.rgb, effects, Vec2d(1, 0), 1, o);
      images.push_back(synth::ToBgr8(out.rgb));
      truth.push_back({{K, poses[o]}, std::move(out.depth)});
    }
    const cv::Mat& bgr = images[o];
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    tracker.AddFrame(bgr, "frame_" + std::to_string(f));
    cpu_ms.push_back(1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  const std::vector<sfm::FrameTrackStats> stats = tracker.frame_stats();
  const auto t0 = std::chrono::steady_clock::now();
  const sfm::TrackSet set = tracker.Finish();
  const double finish_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  std::size_t observations = 0;
  for (const sfm::Track& t : set.tracks) observations += t.observations.size();
  std::vector<double> alive, lost, reacquired, created;
  for (const sfm::FrameTrackStats& s : stats) {
    alive.push_back(s.alive);
    lost.push_back(s.lost);
    reacquired.push_back(s.reacquired);
    created.push_back(s.created);
  }
  const Score score = ScoreTracks(set, truth);
  const double per_frame = static_cast<double>(observations) / frames;
  const double mean_length = set.tracks.empty() ? 0 : static_cast<double>(observations) / set.tracks.size();
  const double wrong = score.scored_tracks ? 100.0 * score.wrong_tracks / score.scored_tracks : 0;
  if (json) {
    std::printf("{\"width\":%d,\"height\":%d,\"frames\":%d,\"threads\":%d,\"tracks\":%zu,\"observations_per_frame\":%.1f,"
                "\"mean_track_length\":%.2f,\"median_alive\":%.0f,\"median_lost\":%.0f,\"median_reacquired\":%.0f,"
                "\"median_created\":%.0f,\"error_median_px\":%.3f,\"error_p95_px\":%.3f,\"error_p99_px\":%.3f,"
                "\"wrong_track_percent\":%.2f,\"ms_per_frame_median\":%.1f,\"ms_per_frame_p90\":%.1f,"
                "\"cpu_ms_per_frame_median\":%.1f,\"finish_ms\":%.1f,\"peak_rss_mib\":%.0f}\n",
                width, height, frames, ThreadCount(), set.tracks.size(), per_frame, mean_length, Quantile(alive, 0.5),
                Quantile(lost, 0.5), Quantile(reacquired, 0.5), Quantile(created, 0.5), Quantile(score.errors, 0.5),
                Quantile(score.errors, 0.95), Quantile(score.errors, 0.99), wrong, Quantile(ms, 0.5), Quantile(ms, 0.9),
                Quantile(cpu_ms, 0.5), finish_ms, PeakRssMiB());
    return 0;
  }
  std::printf("urban orbit %dx%d, %d keyframes, %d threads, sensor effects on\n", width, height, frames, ThreadCount());
  std::printf("  tracks (>= 2 obs)      %zu, mean length %.2f, observations per frame %.1f\n", set.tracks.size(),
              mean_length, per_frame);
  std::printf("  per frame (median)     alive %.0f, lost %.0f, re-acquired %.0f, new %.0f\n", Quantile(alive, 0.5),
              Quantile(lost, 0.5), Quantile(reacquired, 0.5), Quantile(created, 0.5));
  std::printf("  error vs truth         median %.3f px, p95 %.3f px, p99 %.3f px over %zu observations\n",
              Quantile(score.errors, 0.5), Quantile(score.errors, 0.95), Quantile(score.errors, 0.99),
              score.errors.size());
  std::printf("  wrong tracks (> 2 px)  %.2f %% of %d scored tracks\n", wrong, score.scored_tracks);
  std::printf("  time per keyframe      median %.1f ms, p90 %.1f ms wall; median %.1f ms CPU (all threads); "
              "Finish %.1f ms\n",
              Quantile(ms, 0.5), Quantile(ms, 0.9), Quantile(cpu_ms, 0.5), finish_ms);
  std::printf("  peak resident size     %.0f MiB (process, with the cached renderings)\n", PeakRssMiB());
  return 0;
}
