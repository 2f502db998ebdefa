// Feature tracks along a sequence of keyframes: the input of structure from
// motion. A track is one scene point followed through consecutive frames
// (KLT) and possibly re-acquired after a gap (descriptor matching on the
// keyframes). Observations are pixels in this project's convention (pixel
// centres at integer coordinates); the SfM geometry turns them into bearing
// vectors through the camera model, so that any central camera plugs in.
#pragma once

#include "v2m/core/types.h"

#include <string>
#include <vector>

namespace v2m::sfm {

struct Observation {
  int frame = 0;  // index into TrackSet::frame_names (the keyframes, in order)
  Vec2d pixel = Vec2d::Zero();
};

struct Track {
  // Sorted by frame, at most one observation per frame; frames may be
  // skipped where the track was lost and re-acquired.
  std::vector<Observation> observations;
  Rgb8 color = Rgb8::Zero();  // colour of the first observation (for the sparse model)
};

struct TrackSet {
  int width = 0, height = 0;             // image size shared by all frames
  std::vector<std::string> frame_names;  // keyframe file names, in sequence order
  std::vector<Track> tracks;             // the track id is the index
};

}  // namespace v2m::sfm
