// Descriptor tracks: the ring's pairs, union-find with its consistency rule
// and the tracker-style statistics on hand-made matches; and, on frames of
// the synthetic urban orbit 24° apart (too far for KLT), tracks checked
// against the exact depth maps and poses.
#include "v2m/sfm/descriptor_tracks.h"

#include "v2m/core/error.h"
#include "v2m/synth/flight_path.h"
#include "v2m/synth/renderer.h"
#include "v2m/synth/scene.h"
#include "v2m/synth/sensor_effects.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace v2m::sfm {
namespace {

using Pairs = std::vector<std::pair<int, int>>;

TEST(MatchingPairs, NextNeighboursAndTheRingsWrapAround) {
  EXPECT_EQ(MatchingPairs(4, 1, false), (Pairs{{0, 1}, {1, 2}, {2, 3}}));
  EXPECT_EQ(MatchingPairs(4, 1, true), (Pairs{{0, 1}, {0, 3}, {1, 2}, {2, 3}}));
  EXPECT_EQ(MatchingPairs(5, 2, true), (Pairs{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {1, 2}, {1, 3}, {1, 4}, {2, 3}, {2, 4}, {3, 4}}));
  // More neighbours than images: every pair once, never an image with itself.
  EXPECT_EQ(MatchingPairs(3, 5, true), (Pairs{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_EQ(MatchingPairs(3, 5, false), (Pairs{{0, 1}, {0, 2}, {1, 2}}));
}

ImageFeatures Features(int count, std::uint8_t grey) {
  ImageFeatures f;
  for (int k = 0; k < count; ++k) {
    f.pixels.emplace_back(10 * k, grey);
    f.colors.emplace_back(grey, grey, grey);
  }
  f.descriptors = cv::Mat::zeros(count, 128, CV_32F);
  return f;
}

PairMatches Match(int i, int j, std::vector<std::pair<int, int>> inliers) {
  PairMatches m;
  m.image1 = i, m.image2 = j;
  m.inliers = std::move(inliers);
  m.status = "ok";
  return m;
}

TEST(TracksFromMatches, JoinsMatchesAcrossPairsAndDropsInconsistentComponents) {
  const std::vector<ImageFeatures> features = {Features(3, 0), Features(3, 1), Features(3, 2)};
  // image/feature: track A is 0/0 – 1/1 – 2/2 through two pairs (the loop
  // pair 0–2 agrees); track B is 0/1 – 1/0; 0/2 – 1/2 – 2/0 and 0/2 – 2/1
  // put two features of image 2 into one component, which is dropped.
  const std::vector<PairMatches> matches = {Match(0, 1, {{0, 1}, {1, 0}, {2, 2}}), Match(1, 2, {{1, 2}, {2, 0}}),
                                            Match(0, 2, {{0, 2}, {2, 1}})};
  int inconsistent = -1;
  const TrackSet t = TracksFromMatches(features, matches, &inconsistent);
  EXPECT_EQ(inconsistent, 1);
  ASSERT_EQ(t.tracks.size(), 2u);
  const auto& a = t.tracks[0].observations;
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].frame, 0);
  EXPECT_EQ(a[0].pixel, Vec2d(0, 0));
  EXPECT_EQ(a[1].frame, 1);
  EXPECT_EQ(a[1].pixel, Vec2d(10, 1));
  EXPECT_EQ(a[2].frame, 2);
  EXPECT_EQ(a[2].pixel, Vec2d(20, 2));
  EXPECT_EQ(t.tracks[0].color, Rgb8(0, 0, 0));
  const auto& b = t.tracks[1].observations;
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].pixel, Vec2d(10, 0));
  EXPECT_EQ(b[1].pixel, Vec2d(0, 1));
}

PairMatches Verified(int i, int j, int inliers) {
  return Match(i, j, std::vector<std::pair<int, int>>(static_cast<std::size_t>(inliers), {0, 0}));
}

TEST(ChainOrder, FollowsAShuffledRingCutAtItsWeakestLink) {
  // A ring 3 – 0 – 4 – 1 – 5 – 2 – (3), its links 100 inliers but 2–3 (20);
  // weaker matches between images two apart along it.
  const std::vector<PairMatches> pairs = {Verified(0, 3, 100), Verified(0, 4, 100), Verified(1, 4, 100),
                                          Verified(1, 5, 100), Verified(2, 5, 100), Verified(2, 3, 20),
                                          Verified(3, 4, 40),  Verified(0, 1, 40),  Verified(4, 5, 40),
                                          Match(0, 2, {})};
  EXPECT_EQ(ChainOrder(6, pairs), (std::vector<int>{2, 5, 1, 4, 0, 3}));
  // An image matched with nothing comes after the chain.
  EXPECT_EQ(ChainOrder(7, pairs), (std::vector<int>{2, 5, 1, 4, 0, 3, 6}));
  EXPECT_EQ(ChainOrder(3, {}), (std::vector<int>{0, 1, 2}));
}

TEST(TrackStatsOf, CountsLikeTheTracker) {
  TrackSet t;
  t.frame_names = {"a", "b", "c", "d"};
  Track x, y;
  x.observations = {{0, Vec2d(0, 0)}, {1, Vec2d(0, 0)}, {3, Vec2d(0, 0)}};  // lost in 2, back in 3
  y.observations = {{1, Vec2d(0, 0)}, {2, Vec2d(0, 0)}};                    // created in 1, lost in 3
  t.tracks = {x, y};
  const std::vector<FrameTrackStats> s = TrackStatsOf(t);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].alive, 1);
  EXPECT_EQ(s[0].created, 1);
  EXPECT_EQ(s[1].alive, 2);
  EXPECT_EQ(s[1].tracked, 1);
  EXPECT_EQ(s[1].created, 1);
  EXPECT_EQ(s[2].alive, 1);
  EXPECT_EQ(s[2].tracked, 1);
  EXPECT_EQ(s[2].lost, 1);
  EXPECT_EQ(s[3].alive, 1);
  EXPECT_EQ(s[3].reacquired, 1);
  EXPECT_EQ(s[3].lost, 1);
  EXPECT_EQ(s[3].name, "d");
}

TEST(DescriptorTracks, RejectsBadInput) {
  const Intrinsics k = Intrinsics::FromK(Mat3d::Identity() * 100, 64, 48);
  DescriptorTrackOptions o;
  EXPECT_THROW(BuildDescriptorTracks({Features(3, 0)}, {"a"}, k, o), InvalidArgument);
  o.neighbours = 0;
  EXPECT_THROW(BuildDescriptorTracks({Features(3, 0), Features(3, 0)}, {"a", "b"}, k, o), InvalidArgument);
  EXPECT_THROW(ExtractFeatures(cv::Mat(), "empty.png", DescriptorTrackOptions{}), InvalidArgument);
}

struct View {
  Camera camera;
  cv::Mat bgr;
  DepthMap depth;
};

// Every 4th frame of the default urban orbit (60 per circle): 24° apart, as
// the temple's 22.5°.
std::vector<View> WideOrbit(int count, int width, int height) {
  const synth::Scene scene = synth::BuildUrbanScene(1);
  const synth::Renderer renderer(scene);
  synth::FlightOptions flight;
  flight.frames = 60;
  const Intrinsics K = synth::MakeIntrinsics(width, height, 60);
  const std::vector<Pose> poses = synth::MakeFlightPath(flight, scene.hints, K);
  std::vector<View> views;
  for (int i = 0; i < count; ++i) {
    View v;
    v.camera = {K, poses[static_cast<std::size_t>(4 * i)]};
    synth::RenderOutput out = renderer.Render(v.camera, synth::RenderOptions{});
    v.bgr = synth::ToBgr8(out.rgb);
    v.depth = std::move(out.depth);
    views.push_back(std::move(v));
  }
  return views;
}

TEST(DescriptorTracks, AgreeWithTheTruthOnAWideOrbit) {
  const std::vector<View> views = WideOrbit(5, 480, 360);
  DescriptorTrackOptions o;
  std::vector<ImageFeatures> features;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < views.size(); ++i) {
    features.push_back(ExtractFeatures(views[i].bgr, "v" + std::to_string(i), o));
    names.push_back("v" + std::to_string(i));
  }
  // The initial camera is a guess 20 % off, as in self-calibration.
  const Intrinsics& K = views[0].camera.intrinsics;
  Intrinsics guess = K;
  guess.fx *= 1.2, guess.fy *= 1.2;
  const DescriptorTrackResult r = BuildDescriptorTracks(features, names, guess, o);
  ASSERT_EQ(r.tracks.frame_names, names);
  for (const PairMatches& p : r.pairs)
    if (p.image2 - p.image1 == 1) {
      EXPECT_EQ(p.status, "ok") << p.image1 << "-" << p.image2;
    }
  // Each track's first observation lifted with the true depth and projected
  // into its other images: the other observations land there, but for SIFT's
  // sub-pixel noise (larger between views 72° apart), keypoints on depth
  // edges (whose rounded pixel may see the background) and matches that
  // slide along their epipolar line (which the later triangulation rejects).
  std::vector<double> errors;
  int long_tracks = 0;
  for (const Track& t : r.tracks.tracks) {
    const Observation& o0 = t.observations.front();
    const View& v0 = views[static_cast<std::size_t>(o0.frame)];
    const int x = static_cast<int>(std::lround(o0.pixel.x())), y = static_cast<int>(std::lround(o0.pixel.y()));
    const double z = v0.depth.at(x, y);
    if (!(z > 0)) continue;
    const Vec3d X = v0.camera.pose.Inverse().Transform(K.Unproject(o0.pixel) * z);
    long_tracks += t.observations.size() >= 3;
    for (std::size_t k = 1; k < t.observations.size(); ++k) {
      const Observation& o = t.observations[k];
      errors.push_back((K.Project(views[static_cast<std::size_t>(o.frame)].camera.pose.Transform(X)) - o.pixel).norm());
    }
  }
  ASSERT_GT(errors.size(), 500u);
  EXPECT_GT(long_tracks, 100);  // the triplet reconstruction needs tracks through three images
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.6);
  const auto beyond = std::count_if(errors.begin(), errors.end(), [](double e) { return e > 3.0; });
  EXPECT_LT(beyond, 0.12 * errors.size()) << beyond << " of " << errors.size();
  // Consistent tracks: at most one observation per image, sorted.
  for (const Track& t : r.tracks.tracks)
    for (std::size_t k = 1; k < t.observations.size(); ++k)
      ASSERT_LT(t.observations[k - 1].frame, t.observations[k].frame);
}

}  // namespace
}  // namespace v2m::sfm
