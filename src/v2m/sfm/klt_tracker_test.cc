// Tracks on frames of the synthetic urban flight, checked against the
// exact depth maps and poses: the first observation of a track is lifted to
// 3D with the true depth and projected into the later keyframes with the
// true cameras; a tracked pixel must agree with that projection.
#include "v2m/sfm/klt_tracker.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/sfm/test_images.h"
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
#include <functional>
#include <map>

namespace v2m::sfm {
namespace {

using testing::NoiseTexture;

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
    // The orbit moves the image mostly sideways: blur along x.
    if (effects.Any()) synth::ApplySensorEffects(out.rgb, effects, Vec2d(1, 0), 1, f);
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
      ++s.observations;
      if (e > wrong_px || occluded) wrong = true;
    }
    if (wrong) ++s.wrong_tracks;
  }
  return s;
}

TrackSet RunTracker(const std::vector<RenderedFrame>& frames, const TrackerOptions& options,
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

std::string FrameName(std::size_t f) {
  std::string name = "f";  // (not "f" + to_string: GCC 12 warns falsely)
  name += std::to_string(f);
  return name;
}

// The window of `canvas` at integer offset (x, y): an exact translation.
cv::Mat Window(const cv::Mat& canvas, int x, int y, int width, int height) {
  return canvas(cv::Rect(x, y, width, height)).clone();
}

TEST(SequenceTracker, TracksAgreeWithGroundTruthOnTheUrbanFlight) {
  // 10 keyframes, 320 × 240, sensor noise, blur, vignetting, exposure jitter.
  const std::vector<RenderedFrame> frames = RenderFlight(10, 320, 240, RealisticEffects());
  std::vector<FrameTrackStats> stats;
  const TrackSet set = RunTracker(frames, TrackerOptions{}, &stats);
  const TrackErrors e = ScoreTracks(set, frames);
  Print("urban 320x240", e);
  // Measured: median 0.115 px, p95 0.88 px, 4.1 % of the scored tracks
  // have an observation more than 2 px off.
  EXPECT_LT(e.Quantile(0.5), 0.2);
  EXPECT_LT(e.Quantile(0.95), 1.0);
  EXPECT_LT(e.wrong_tracks, 0.06 * (e.tracks - e.edge_tracks));
  EXPECT_GT(e.observations, 1500);
  ASSERT_EQ(stats.size(), frames.size());
  for (std::size_t f = 1; f < stats.size(); ++f) {
    EXPECT_GT(stats[f].tracked, stats[f].lost) << stats[f].name;
    EXPECT_EQ(stats[f].alive, stats[f].tracked + stats[f].reacquired + stats[f].created) << stats[f].name;
    EXPECT_EQ(stats[f - 1].alive, stats[f].tracked + stats[f].lost) << stats[f].name;
  }
  // Observations sorted by frame, one per frame; colours from the first frame.
  for (const Track& t : set.tracks) {
    ASSERT_GE(t.observations.size(), 2u);
    for (std::size_t k = 1; k < t.observations.size(); ++k)
      ASSERT_GT(t.observations[k].frame, t.observations[k - 1].frame);
  }
  const Track& t = set.tracks.front();
  const cv::Vec3b bgr = frames[t.observations[0].frame].bgr.at<cv::Vec3b>(
      static_cast<int>(t.observations[0].pixel.y()), static_cast<int>(t.observations[0].pixel.x()));
  EXPECT_EQ(t.color, Rgb8(bgr[2], bgr[1], bgr[0]));
}

TEST(SequenceTracker, EveryCellOfATexturedImageKeepsTracks) {
  const cv::Mat canvas = NoiseTexture(480, 300, 7);
  TrackerOptions o;
  o.min_track_length = 1;  // the corners new in the last frame count too
  SequenceTracker tracker(o);
  for (int f = 0; f < 6; ++f) tracker.AddFrame(Window(canvas, 12 * f, 5 * f, 320, 240), FrameName(f));
  const TrackSet set = tracker.Finish();
  for (int f : {0, 5}) {
    std::vector<int> per_cell(o.detection.grid_columns * o.detection.grid_rows, 0);
    for (const Track& t : set.tracks)
      for (const Observation& ob : t.observations)
        if (ob.frame == f)
          ++per_cell[GridCellOf(cv::Point2f(ob.pixel.x(), ob.pixel.y()), 320, 240, o.detection)];
    for (std::size_t c = 0; c < per_cell.size(); ++c) EXPECT_GT(per_cell[c], 0) << "frame " << f << " cell " << c;
  }
  // A pure translation: every observation moves with the canvas.
  for (const Track& t : set.tracks)
    for (const Observation& ob : t.observations) {
      const Vec2d expected = t.observations[0].pixel - Vec2d(12, 5) * (ob.frame - t.observations[0].frame);
      EXPECT_LT((ob.pixel - expected).norm(), 0.1);
    }
}

// A background translating by (3, 1) px per frame, and an occluding square
// of another texture sliding over it the other way.
std::vector<cv::Mat> OcclusionSequence(int frames, cv::Rect* occluder_at_0) {
  const cv::Mat background = NoiseTexture(400, 300, 11), square = NoiseTexture(90, 90, 12);
  *occluder_at_0 = cv::Rect(200, 70, 90, 90);
  std::vector<cv::Mat> out;
  for (int f = 0; f < frames; ++f) {
    cv::Mat img = Window(background, 3 * f, f, 320, 240);
    square.copyTo(img(cv::Rect(200 - 12 * f, 70, 90, 90)));
    out.push_back(img);
  }
  return out;
}

cv::Rect OccluderAt(int frame) { return cv::Rect(200 - 12 * frame, 70, 90, 90); }

// Background tracks with an observation where the occluder hides their
// scene point, or off the background's motion (they followed the
// occluder's edge or jumped onto it). Tracks starting within a window of
// the occluder's outline are not judged: a corner there belongs to both.
int TracksThroughOcclusion(const TrackSet& set) {
  int bad = 0;
  for (const Track& t : set.tracks) {
    const Vec2d p0 = t.observations[0].pixel;
    const cv::Point start(static_cast<int>(p0.x()), static_cast<int>(p0.y()));
    cv::Rect near = OccluderAt(t.observations[0].frame);
    near -= cv::Point(10, 10);
    near += cv::Size(20, 20);
    if (near.contains(start)) continue;
    for (const Observation& ob : t.observations) {
      const Vec2d expected = p0 - Vec2d(3, 1) * (ob.frame - t.observations[0].frame);
      const bool hidden = OccluderAt(ob.frame).contains(cv::Point(static_cast<int>(expected.x()), static_cast<int>(expected.y())));
      if (hidden || (ob.pixel - expected).norm() > 1.0) {
        ++bad;
        break;
      }
    }
  }
  return bad;
}

// A room in miniature: a low-contrast texture (±15 grey levels, a tiled
// floor or a rug in dim light) over the left 60 %, a plain wall with
// rendering noise (σ 1, new every frame) on the right, and one
// high-contrast object (a bookshelf) in the top-left corner, all
// translating by (4, 2) px per frame.
std::vector<cv::Mat> LowTextureSequence(int frames) {
  cv::Mat texture;
  NoiseTexture(520, 320, 21).convertTo(texture, CV_8U, 30.0 / 255.0, 110);
  NoiseTexture(70, 70, 22).copyTo(texture(cv::Rect(10, 10, 70, 70)));
  std::vector<cv::Mat> out;
  cv::RNG rng(23);
  for (int f = 0; f < frames; ++f) {
    cv::Mat img = Window(texture, 4 * f, 2 * f, 320, 240).clone();
    img(cv::Rect(192, 0, 128, 240)).setTo(126);
    cv::Mat noise(240, 320, CV_16S);
    rng.fill(noise, cv::RNG::NORMAL, 0, 1);
    cv::Mat noisy;
    img.convertTo(noisy, CV_16S);
    noisy += noise;
    noisy.convertTo(img, CV_8U);
    out.push_back(img);
  }
  return out;
}

// Tracks of the last frame that lie in the low-contrast texture (away from
// the high-contrast corner) and have followed the motion for 4 frames.
int LowTextureTracks(const TrackerOptions& o) {
  SequenceTracker tracker(o);
  const std::vector<cv::Mat> frames = LowTextureSequence(5);
  for (int f = 0; f < 5; ++f) tracker.AddFrame(frames[f], FrameName(f));
  const TrackSet set = tracker.Finish();
  int n = 0;
  for (const Track& t : set.tracks) {
    const Observation& last = t.observations.back();
    if (last.frame != 4 || t.observations.size() < 5) continue;
    const Vec2d p = last.pixel;
    if (p.x() > 185 || (p.x() < 95 && p.y() < 95)) continue;
    const Vec2d expected = t.observations[0].pixel - Vec2d(4, 2) * 4;
    if ((p - expected).norm() < 0.3) ++n;
  }
  return n;
}

TEST(SequenceTracker, KeepsTracksOnALowContrastTextureBesideAHighContrastObject) {
  TrackerOptions o;
  const int tracks = LowTextureTracks(o);
  // The single threshold relative to the strongest corner (OpenCV's 0.01,
  // the earlier default) leaves the weak texture almost without corners.
  TrackerOptions strongest_only;
  strongest_only.detection.quality_level = 0.01;
  strongest_only.detection.noise_multiple = 0;
  const int before = LowTextureTracks(strongest_only);
  std::printf("tracks on the low-contrast texture over 5 frames: %d (quality 0.01 alone: %d)\n", tracks, before);
  EXPECT_GE(tracks, 150);
  EXPECT_GE(tracks, 3 * before);
}

TEST(SequenceTracker, StartsNoTracksOnTheNoiseOfAPlainWall) {
  TrackerOptions o;
  o.min_track_length = 1;
  SequenceTracker tracker(o);
  const std::vector<cv::Mat> frames = LowTextureSequence(3);
  for (int f = 0; f < 3; ++f) tracker.AddFrame(frames[f], FrameName(f));
  const TrackSet set = tracker.Finish();
  int on_wall = 0;
  for (const Track& t : set.tracks) on_wall += t.observations.front().pixel.x() > 200;
  EXPECT_EQ(on_wall, 0);
}

TEST(SequenceTracker, ForwardBackwardCheckEndsTracksAtAnOcclusion) {
  cv::Rect occ;
  const std::vector<cv::Mat> frames = OcclusionSequence(8, &occ);
  auto run = [&](const TrackerOptions& o) {
    SequenceTracker tracker(o);
    for (std::size_t f = 0; f < frames.size(); ++f) tracker.AddFrame(frames[f], FrameName(f));
    return tracker.Finish();
  };
  // Only the forward–backward check judges: no affine refinement (nor its
  // correlation test), no epipolar test, no re-acquisition.
  TrackerOptions fb_only;
  fb_only.refine_affine = false;
  fb_only.epipolar_threshold_px = 0;
  fb_only.reacquisition.enabled = false;
  TrackerOptions unchecked = fb_only;
  unchecked.max_forward_backward_px = 1e6;
  const int without = TracksThroughOcclusion(run(unchecked));
  const int with_fb = TracksThroughOcclusion(run(fb_only));
  const int defaults = TracksThroughOcclusion(run(TrackerOptions{}));
  std::printf("tracks through the occlusion: %d unchecked, %d with the forward-backward check, %d with all checks\n",
              without, with_fb, defaults);
  // Measured: 53 unchecked, 13 with the check (tracks whose window the
  // square's edge enters drift by a pixel or two, which the round trip
  // does not see), 1 with all checks (the affine fit's correlation and the
  // epipolar test catch those).
  EXPECT_GE(without, 20);
  EXPECT_LT(3 * with_fb, without);
  EXPECT_LE(defaults, 1);
}

// Tracks with a gap in frames, scored against the ground truth.
TrackSet TracksWithGap(const TrackSet& set, int before, int after) {
  TrackSet out = set;
  out.tracks.clear();
  for (const Track& t : set.tracks) {
    bool b = false, a = false;
    for (const Observation& ob : t.observations) {
      b |= ob.frame == before;
      a |= ob.frame == after;
    }
    if (b && a) out.tracks.push_back(t);
  }
  return out;
}

void ExpectReacquisitionAcross(const cv::Mat& replacement, const char* what) {
  std::vector<RenderedFrame> frames = RenderFlight(6, 320, 240, RealisticEffects());
  frames[3].bgr = replacement;
  std::vector<FrameTrackStats> stats;
  const TrackSet set = RunTracker(frames, TrackerOptions{}, &stats);
  const TrackSet joined = TracksWithGap(set, 2, 4);
  int in_3 = 0;
  for (const Track& t : joined.tracks)
    for (const Observation& ob : t.observations) in_3 += ob.frame == 3;
  const TrackErrors e = ScoreTracks(joined, frames);
  std::printf("%s: %d of %d tracks alive in frame 2 continue in frame 4 (%d re-acquired there)\n", what,
              static_cast<int>(joined.tracks.size()), stats[2].alive, stats[4].reacquired);
  Print(what, e);
  // Measured: 42 % of the tracks of frame 2 (180 of 433) reconnect across
  // the 12° gap (40 by descriptors, the rest guided by those); they must be
  // right (1.4 % with an observation > 2 px off).
  EXPECT_GT(static_cast<int>(joined.tracks.size()), 0.3 * stats[2].alive);
  EXPECT_GT(stats[4].reacquired, 0);
  EXPECT_LT(e.Quantile(0.5), 0.3);
  EXPECT_LT(e.Quantile(0.95), 1.5);
  EXPECT_LT(e.wrong_tracks, 0.05 * (e.tracks - e.edge_tracks) + 1);
  EXPECT_EQ(in_3, 0);  // nothing is observed in the replaced frame
}

TEST(SequenceTracker, ReacquiresTracksAcrossABlankFrame) {
  // A dropped frame: uniform grey. No track can be observed in it, so the
  // tracks of frame 2 that reach frame 4 were re-acquired with their id.
  ExpectReacquisitionAcross(cv::Mat(240, 320, CV_8UC3, cv::Scalar(128, 128, 128)), "blank frame 3");
}

TEST(SequenceTracker, ReacquiresTracksAcrossAHeavilyBlurredFrame) {
  std::vector<RenderedFrame> frames = RenderFlight(4, 320, 240, RealisticEffects());
  cv::Mat blurred;
  cv::GaussianBlur(frames[3].bgr, blurred, cv::Size(0, 0), 6);
  ExpectReacquisitionAcross(blurred, "blurred frame 3");
}

bool SameTracks(const TrackSet& a, const TrackSet& b) {
  if (a.tracks.size() != b.tracks.size()) return false;
  for (std::size_t i = 0; i < a.tracks.size(); ++i) {
    const Track &s = a.tracks[i], &t = b.tracks[i];
    if (s.observations.size() != t.observations.size() || s.color != t.color) return false;
    for (std::size_t k = 0; k < s.observations.size(); ++k)
      if (s.observations[k].frame != t.observations[k].frame || s.observations[k].pixel != t.observations[k].pixel)
        return false;
  }
  return true;
}

TEST(SequenceTracker, IsDeterministicForAnyThreadCount) {
  std::vector<RenderedFrame> frames = RenderFlight(5, 320, 240, RealisticEffects());
  frames[2].bgr = cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));  // exercise re-acquisition too
  const int threads = ThreadCount();
  SetThreadCount(1);
  const TrackSet one = RunTracker(frames, TrackerOptions{});
  SetThreadCount(2);
  const TrackSet two = RunTracker(frames, TrackerOptions{});
  const TrackSet again = RunTracker(frames, TrackerOptions{});
  SetThreadCount(threads);
  EXPECT_GT(one.tracks.size(), 100u);
  EXPECT_TRUE(SameTracks(one, two));
  EXPECT_TRUE(SameTracks(two, again));
}

TEST(SequenceTracker, DropsTracksShorterThanTheMinimumLength) {
  const cv::Mat canvas = NoiseTexture(480, 300, 3);
  for (int min_length : {1, 2, 4}) {
    TrackerOptions o;
    o.min_track_length = min_length;
    SequenceTracker tracker(o);
    for (int f = 0; f < 4; ++f) tracker.AddFrame(Window(canvas, 30 * f, 0, 320, 240), FrameName(f));
    const TrackSet set = tracker.Finish();
    ASSERT_FALSE(set.tracks.empty());
    bool has_exact = false;
    for (const Track& t : set.tracks) {
      EXPECT_GE(static_cast<int>(t.observations.size()), min_length);
      has_exact |= static_cast<int>(t.observations.size()) == min_length;
    }
    EXPECT_TRUE(has_exact) << min_length;
  }
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(SequenceTracker, RejectsBadFrames) {
  const cv::Mat good = NoiseTexture(64, 48, 1);
  SequenceTracker tracker{TrackerOptions{}};
  EXPECT_NE(ErrorOf([&] { tracker.AddFrame(cv::Mat(), "a.png"); }).find("a.png: empty image"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { tracker.AddFrame(cv::Mat(48, 64, CV_16UC1, cv::Scalar(1)), "b.png"); }).find("b.png"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { tracker.AddFrame(cv::Mat(48, 64, CV_32FC3), "c.png"); }).find("8-bit"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { tracker.AddFrame(cv::Mat(48, 64, CV_8UC2, cv::Scalar(1, 1)), "d.png"); }).find("8-bit"),
            std::string::npos);
  tracker.AddFrame(good, "first.png");
  const std::string size_error = ErrorOf([&] { tracker.AddFrame(NoiseTexture(80, 48, 1), "second.png"); });
  EXPECT_NE(size_error.find("second.png"), std::string::npos) << size_error;
  EXPECT_NE(size_error.find("80x48"), std::string::npos) << size_error;
  EXPECT_NE(size_error.find("64x48"), std::string::npos) << size_error;
  tracker.Finish();
  EXPECT_FALSE(ErrorOf([&] { tracker.AddFrame(good, "late.png"); }).empty());
}

TEST(TrackerOptions, CheckNamesTheField) {
  auto error = [](const std::function<void(TrackerOptions&)>& set) {
    TrackerOptions o;
    set(o);
    return ErrorOf([&] { o.Check(); });
  };
  EXPECT_TRUE(error([](TrackerOptions&) {}).empty());
  EXPECT_NE(error([](TrackerOptions& o) { o.window_size = 20; }).find("TrackerOptions.window_size"), std::string::npos);
  EXPECT_NE(error([](TrackerOptions& o) { o.max_forward_backward_px = 0; }).find("max_forward_backward_px"),
            std::string::npos);
  EXPECT_NE(error([](TrackerOptions& o) { o.min_track_length = 0; }).find("min_track_length"), std::string::npos);
  EXPECT_NE(error([](TrackerOptions& o) { o.detection.grid_rows = 0; }).find("CornerGridOptions.grid_rows"),
            std::string::npos);
  EXPECT_NE(error([](TrackerOptions& o) { o.reacquisition.ratio = 1.5; }).find("ReacquisitionOptions.ratio"),
            std::string::npos);
  EXPECT_THROW(SequenceTracker{[] {
                 TrackerOptions o;
                 o.affine_window_size = 4;
                 return o;
               }()},
               InvalidArgument);
}

TEST(TrackerOptions, AutomaticPyramidFollowsTheImageSize) {
  const TrackerOptions o;
  EXPECT_EQ(o.PyramidLevelsFor(640, 480), 3);
  EXPECT_EQ(o.PyramidLevelsFor(1280, 720), 4);
  EXPECT_EQ(o.PyramidLevelsFor(320, 240), 2);
}

}  // namespace
}  // namespace v2m::sfm
