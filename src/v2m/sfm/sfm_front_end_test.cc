// The front end's choice: the fraction of tracks KLT continues, and the
// matcher names.
#include "v2m/sfm/sfm_front_end.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

FrameTrackStats Stats(int alive, int tracked) {
  FrameTrackStats s;
  s.alive = alive;
  s.tracked = tracked;
  return s;
}

TEST(MedianContinuedFraction, IsTheMedianOfTrackedOverThePreviousFramesAlive) {
  // 50/100, 10/200, 160/200: median 0.5.
  EXPECT_DOUBLE_EQ(MedianContinuedFraction({Stats(100, 0), Stats(200, 50), Stats(200, 10), Stats(300, 160)}), 0.5);
  EXPECT_DOUBLE_EQ(MedianContinuedFraction({Stats(100, 0), Stats(80, 80)}), 0.8);
  EXPECT_DOUBLE_EQ(MedianContinuedFraction({Stats(0, 0), Stats(10, 0)}), 0.0);  // nothing alive before
  EXPECT_DOUBLE_EQ(MedianContinuedFraction({Stats(10, 0)}), 0.0);
}

TEST(FrontEnd, ParsesTheMatcherNamesAndRejectsOthers) {
  EXPECT_EQ(ParseFrontEnd("auto"), FrontEnd::kAuto);
  EXPECT_EQ(ParseFrontEnd("klt"), FrontEnd::kKlt);
  EXPECT_EQ(ParseFrontEnd("descriptors"), FrontEnd::kDescriptors);
  for (FrontEnd f : {FrontEnd::kAuto, FrontEnd::kKlt, FrontEnd::kDescriptors}) EXPECT_EQ(ParseFrontEnd(ToString(f)), f);
  EXPECT_THROW(ParseFrontEnd("sift"), InvalidArgument);
  FrontEndOptions o;
  o.probe_frames = 1;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = FrontEndOptions{};
  o.min_continued_fraction = 1.5;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
