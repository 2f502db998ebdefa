#include "v2m/sfm/track_bridging.h"

#include "v2m/core/error.h"
#include "v2m/sfm/test_images.h"

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

#include <map>

namespace v2m::sfm {
namespace {

// A fronto-parallel textured plane at depth 10 seen by frame 0 (identity)
// and frame 2, moved by `tx` along x: frame 2's image is frame 0's shifted by
// f·tx/10 px. The model has frames 0 and 1 (1 = 0, enough for a model) and a
// point per corner of frame 0; frame 2's tracks are new ids (the old
// ones were lost), at the shifted pixels.
struct PlaneScene {
  TrackSet tracks;
  Reconstruction model;
  std::map<int, int> truth;  // point track → frame-2 track
  cv::Mat images[3];
  Pose pose2;
};

Track MakeTrack(std::vector<Observation> observations) {
  Track t;
  t.observations = std::move(observations);
  return t;
}

PlaneScene MakePlaneScene(double shift_px) {
  PlaneScene s;
  const int w = 320, h = 240;
  Intrinsics& k = s.model.intrinsics;
  k.width = w, k.height = h, k.fx = k.fy = 300, k.cx = (w - 1) / 2.0, k.cy = (h - 1) / 2.0;
  s.tracks.width = w, s.tracks.height = h;
  s.tracks.frame_names = {"a", "b", "c"};
  s.images[0] = s.images[1] = testing::NoiseTexture(w + 100, h, 7)(cv::Rect(50, 0, w, h)).clone();
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -shift_px, 0, 1, 0);
  cv::warpAffine(testing::NoiseTexture(w + 100, h, 7), s.images[2], m, cv::Size(w + 100, h));
  s.images[2] = s.images[2](cv::Rect(50, 0, w, h)).clone();
  const double depth = 10;
  s.model.poses[0] = Pose{};
  s.model.poses[1] = Pose{};
  s.pose2 = Pose{Mat3d::Identity(), Vec3d(-shift_px * depth / k.fx, 0, 0)};  // moves the camera by +x
  // The points at corners of frame 0 (as a tracker would start them).
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(s.images[0], corners, 300, 0.01, 8);
  for (const cv::Point2f& c : corners) {
    const Vec2d p0(c.x, c.y), p2(c.x - shift_px, c.y);
    if (p2.x() < 20 || p0.x() > w - 20 || p0.y() < 20 || p0.y() > h - 20) continue;
    const int a = static_cast<int>(s.tracks.tracks.size());
    s.tracks.tracks.push_back(MakeTrack({{0, p0}, {1, p0}}));
    s.tracks.tracks.push_back(MakeTrack({{2, p2}}));
    s.model.points[a] = {Vec3d((p0.x() - k.cx) / k.fx * depth, (p0.y() - k.cy) / k.fy * depth, depth),
                         {{0, p0}, {1, p0}}};
    s.truth[a] = a + 1;
  }
  return s;
}

TEST(TrackBridging, LinksTheModelsPointsToTheTracksThatLostThem) {
  PlaneScene s = MakePlaneScene(40);
  const GreyFrame grey = [&](int f) { return s.images[f]; };
  // The predicted pose is off by 20 px of shift: the search radius covers it.
  const Pose predicted{Mat3d::Identity(), s.pose2.t * 0.5};
  TrackBridgingOptions o;
  o.fresh_corners = 0;  // the frame's tracks only
  const std::vector<TrackLink> links = FindTrackLinks(s.tracks, s.model, 2, predicted, grey, o);
  int right = 0;
  for (const TrackLink& l : links) right += s.truth.at(l.point_track) == l.frame_track;
  std::printf("%zu links of %zu points, %d right\n", links.size(), s.truth.size(), right);
  EXPECT_GT(links.size(), 0.8 * s.truth.size());
  EXPECT_GE(right, static_cast<int>(links.size()) - 1);  // at most one wrong: RANSAC takes care of few
}

TEST(TrackBridging, FindsThePointsAmongFreshCornersWhenTheFrameHasNoTracks) {
  PlaneScene s = MakePlaneScene(40);
  for (Track& t : s.tracks.tracks)
    if (t.observations.front().frame == 2) t.observations.clear();
  const GreyFrame grey = [&](int f) { return s.images[f]; };
  const std::vector<TrackLink> links = FindTrackLinks(s.tracks, s.model, 2, s.pose2, grey, TrackBridgingOptions{});
  // Each link must sit where its point is in frame 2.
  int right = 0;
  for (const TrackLink& l : links) {
    EXPECT_EQ(l.frame_track, -1);
    const Vec2d truth = s.model.intrinsics.Project(s.pose2.Transform(s.model.points.at(l.point_track).xyz));
    right += (l.pixel - truth).norm() < 2;
  }
  std::printf("%zu links of %zu points, %d within 2 px\n", links.size(), s.truth.size(), right);
  EXPECT_GT(links.size(), 0.5 * s.truth.size());
  EXPECT_GE(right, 0.9 * links.size());
}

TEST(TrackBridging, FindsNothingOutsideTheSearchRadius) {
  PlaneScene s = MakePlaneScene(40);
  const GreyFrame grey = [&](int f) { return s.images[f]; };
  TrackBridgingOptions o;
  o.search_radius_px = 10;  // the prediction (identity) is 40 px off
  o.fresh_corners = 0;      // (fresh corners are everywhere: wrong links among them are the RANSAC's to reject)
  EXPECT_TRUE(FindTrackLinks(s.tracks, s.model, 2, Pose{}, grey, o).empty());
}

TEST(TrackBridging, JoinTracksMergesObservationsInFrameOrder) {
  TrackSet t;
  t.frame_names = {"a", "b", "c", "d"};
  t.tracks.push_back(MakeTrack({{0, Vec2d(1, 1)}, {3, Vec2d(4, 4)}}));
  t.tracks.push_back(MakeTrack({{1, Vec2d(2, 2)}, {2, Vec2d(3, 3)}}));
  t.tracks.push_back(MakeTrack({{2, Vec2d(9, 9)}}));
  JoinTracks(t, {0, 1, Vec2d(2, 2), 0}, 1);
  ASSERT_EQ(t.tracks[0].observations.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(t.tracks[0].observations[i].frame, i);
    EXPECT_EQ(t.tracks[0].observations[i].pixel.x(), i + 1);
  }
  EXPECT_TRUE(t.tracks[1].observations.empty());
  EXPECT_THROW(JoinTracks(t, {0, 2, Vec2d(9, 9), 0}, 2), InvalidArgument);  // both in frame 2
  EXPECT_THROW(JoinTracks(t, {0, -1, Vec2d(9, 9), 0}, 2), InvalidArgument);  // a fresh corner where it has one
  JoinTracks(t, {2, -1, Vec2d(7, 7), 0}, 3);
  ASSERT_EQ(t.tracks[2].observations.size(), 2u);
  EXPECT_EQ(t.tracks[2].observations[1].frame, 3);
  EXPECT_EQ(t.tracks[2].observations[1].pixel, Vec2d(7, 7));
}

TEST(TrackBridging, RejectsBadOptions) {
  TrackBridgingOptions o;
  o.ratio = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = {};
  o.reference_frames = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
