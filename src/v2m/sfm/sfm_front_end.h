// The front end of structure from motion: the feature tracks of the frames,
// by KLT along a video (klt_tracker.h) or by descriptor matches between
// neighbouring images of an image set (descriptor_tracks.h), whose
// consecutive images are too far apart for KLT (the Middlebury temple ring:
// 22.5° between views). Everything after it takes a TrackSet either way.
//
// Auto (the default): KLT runs on the first probe_frames frames; when the
// median fraction of the tracks it continues from one frame into the next is
// below min_continued_fraction the frames are not a video — KLT is dropped
// and every frame is matched by descriptors; otherwise KLT goes on (nothing
// is computed twice). On the temple KLT continues 1–15 % of its tracks per
// frame, on the lab's flights most of them.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/sfm/descriptor_tracks.h"
#include "v2m/sfm/klt_tracker.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace v2m::sfm {

enum class FrontEnd { kAuto, kKlt, kDescriptors };
// "auto", "klt", "descriptors"; InvalidArgument listing them otherwise.
FrontEnd ParseFrontEnd(const std::string& name);
const char* ToString(FrontEnd front_end);

struct FrontEndOptions {
  FrontEnd method = FrontEnd::kAuto;
  DescriptorTrackOptions descriptors;
  int probe_frames = 4;                 // auto: KLT on this many frames first
  double min_continued_fraction = 0.3;  // auto: below it (median), descriptors
  // InvalidArgument naming the option when out of range.
  void Check() const;
};

// Median over the frames f ≥ 1 of tracked(f) / alive(f − 1): the fraction of
// the tracks that KLT continued into the next frame (0 when there is no such
// frame or nothing was alive).
double MedianContinuedFraction(const std::vector<FrameTrackStats>& stats);

struct FrontEndResult {
  TrackSet tracks;
  std::vector<FrameTrackStats> stats;
  FrontEnd used = FrontEnd::kKlt;  // kKlt or kDescriptors
  nlohmann::json summary;          // method, why, and the descriptor pairs (for sfm.json)
};

// `frames` in sequence order, all of one size; `initial` the camera of the
// descriptor matches' verification (its size is checked against the frames).
// InvalidArgument naming the frame for an image of another size.
FrontEndResult TrackFrames(const std::vector<std::filesystem::path>& frames, const TrackerOptions& tracker,
                           const FrontEndOptions& options, const Intrinsics& initial);

}  // namespace v2m::sfm
