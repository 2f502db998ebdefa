#include "v2m/sfm/segments.h"

#include "v2m/core/error.h"
#include "v2m/sfm/ba_test_scene.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

using testing::BaTestScene;
using testing::BaTestSceneOptions;
using testing::MakeBaTestScene;

// Windows of 4 frames sharing 3 (the local reconstruction's default), each
// the truth in its own random similarity.
LocalReconstruction Windows(const BaTestScene& scene, int frames) {
  LocalReconstruction local;
  synth::Rng rng(7);
  for (int first = 0; first + 3 < frames; ++first) {
    SubReconstruction run;
    run.first_frame = first;
    run.last_frame = first + 3;
    run.reconstruction = testing::SubReconstruction(scene.truth, first, first + 3);
    testing::ApplyTestSimilarity(testing::RandomSimilarity(rng), run.reconstruction);
    local.runs.push_back(std::move(run));
  }
  return local;
}

// Turns the camera of `frame` in window `run` by `deg` about its own y axis:
// the relative poses of that window disagree with its neighbours'.
void TurnCamera(LocalReconstruction& local, int run, int frame, double deg) {
  Pose& p = local.runs[run].reconstruction.poses.at(frame);
  const Vec3d c = p.Center();
  p = Pose::FromCenter(Eigen::AngleAxisd(deg * M_PI / 180, Vec3d::UnitY()).toRotationMatrix() * p.R, c);
}

BaTestScene Scene() {
  BaTestSceneOptions so;
  so.frames = 16;
  return MakeBaTestScene(so);
}

TEST(Segments, ConsistentWindowsFormOneSegment) {
  const BaTestScene scene = Scene();
  const LocalReconstruction local = Windows(scene, 16);
  const Segmentation s = SplitIntoSegments(local, SegmentOptions{});
  ASSERT_EQ(s.segments.size(), 1u) << (s.breaks.empty() ? "" : s.breaks.front());
  EXPECT_EQ(s.segments.front().size(), local.runs.size());
  EXPECT_TRUE(s.left_out.empty());
  // The same relative poses in different similarities agree exactly.
  const GeometryAgreement g = CompareSharedFrames(local.runs[3].reconstruction, local.runs[4].reconstruction);
  EXPECT_TRUE(g.checked);
  EXPECT_LT(g.rotation_deg, 1e-4);  // acos near 1: ~1e-6° of rounding
  EXPECT_LT(g.direction_deg, 1e-4);
}

TEST(Segments, AWindowWithAWrongPoseIsLeftOutNotMerged) {
  const BaTestScene scene = Scene();
  LocalReconstruction local = Windows(scene, 16);
  // Window 5 (frames 5–8) has frame 6 turned by 6°: it disagrees with
  // windows 4 (4–7) and 6 (6–9), which have frame 6 right (a wrong model if
  // merged).
  TurnCamera(local, 5, 6, 6.0);
  const Segmentation s = SplitIntoSegments(local, SegmentOptions{});
  ASSERT_EQ(s.left_out.size(), 1u);
  EXPECT_EQ(s.left_out.front(), &local.runs[5]);
  for (const auto& segment : s.segments)
    for (const SubReconstruction* run : segment) EXPECT_NE(run, &local.runs[5]);
  // Windows 4 and 6 share frames 6, 7 and agree: still one segment.
  EXPECT_EQ(s.segments.size(), 1u);
  // Below the thresholds (a 1° turn) the window stays.
  LocalReconstruction slight = Windows(scene, 16);
  TurnCamera(slight, 5, 6, 1.0);
  EXPECT_TRUE(SplitIntoSegments(slight, SegmentOptions{}).left_out.empty());
}

TEST(Segments, TwoDisagreeingHalvesBreakIntoTwoSegments) {
  const BaTestScene scene = Scene();
  LocalReconstruction local = Windows(scene, 16);
  // Frame 9 turned by 5° in windows 7 (frames 7–10) and later, not in
  // window 6 (6–9): each half is consistent in itself (windows 7.. agree on
  // the turned frame 9, windows ..6 on the true one), and windows 6 and 7
  // disagree about it. Neither is left out; the sequence breaks between them.
  for (int run = 7; run < static_cast<int>(local.runs.size()); ++run)
    if (local.runs[run].reconstruction.poses.count(9)) TurnCamera(local, run, 9, 5.0);
  const Segmentation s = SplitIntoSegments(local, SegmentOptions{});
  EXPECT_TRUE(s.left_out.empty());
  ASSERT_EQ(s.segments.size(), 2u);
  EXPECT_EQ(s.segments[0].back(), &local.runs[6]);
  EXPECT_EQ(s.segments[1].front(), &local.runs[7]);
  ASSERT_EQ(s.breaks.size(), 1u);
  EXPECT_NE(s.breaks[0].find("disagree"), std::string::npos) << s.breaks[0];
}

TEST(Segments, TooFewCommonPointsBreak) {
  const BaTestScene scene = Scene();
  LocalReconstruction local = Windows(scene, 16);
  SegmentOptions o;
  o.min_link_points = 1000000;
  const Segmentation s = SplitIntoSegments(local, o);
  EXPECT_EQ(s.segments.size(), local.runs.size());
  EXPECT_EQ(s.breaks.size(), local.runs.size() - 1);
}

TEST(Segments, RejectsBadOptions) {
  SegmentOptions o;
  o.max_rotation_deg = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = SegmentOptions{};
  o.min_link_points = -1;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
