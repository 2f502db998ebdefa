// Which consecutive sub-reconstructions may be merged (sfm_job.cc): the
// segments of the sequence, never one wrong model.
//
// Two checks between consecutive sub-reconstructions A and B:
//   - geometry: when they share two or more frames, both estimate the
//     relative pose of the first shared frame to each other shared frame;
//     the relative rotations must agree within max_rotation_deg and the
//     baseline directions (in the first shared camera) within
//     max_direction_deg. On the lab's interior (triplets), windows with
//     a wrong pose (plain floor, 2–6° off the truth) disagreed with their
//     neighbours by 1.8–6° and 35–120°, correct neighbours by at most 1.3°
//     and 28°; with 4-frame windows (shared frames up to 3 keyframes, 36°
//     of turn, apart) correct neighbours disagree by up to ~1.9° in
//     rotation, so the direction is the sharper test.
//   - link: they share at least min_link_points points seen in a shared
//     frame (what fixes the scale of the merge; frames 16–19 of the
//     interior share none; the temple's weakest link that merges well has 9).
// A sub-reconstruction that disagrees in geometry with a neighbour and
// agrees with none is left out (its frames are still in its neighbours'
// windows); between two kept ones that disagree, or that fail the link
// test, the sequence breaks into a new segment.
#pragma once

#include "v2m/sfm/local_reconstruction.h"

#include <string>
#include <vector>

namespace v2m::sfm {

struct SegmentOptions {
  double max_rotation_deg = 3;
  double max_direction_deg = 30;
  int min_link_points = 5;
  void Check() const;  // InvalidArgument naming the field
};

// The geometric agreement of two reconstructions on their shared frames
// (the largest disagreement over the pairs first shared – other shared).
struct GeometryAgreement {
  bool checked = false;  // false: fewer than two shared frames (or a zero baseline)
  double rotation_deg = 0, direction_deg = 0;
  bool agrees(const SegmentOptions& o) const {
    return !checked || (rotation_deg <= o.max_rotation_deg && direction_deg <= o.max_direction_deg);
  }
};
GeometryAgreement CompareSharedFrames(const Reconstruction& a, const Reconstruction& b);

// Points of both (same track) observed in a frame both have.
int CommonPointsInCommonFrames(const Reconstruction& a, const Reconstruction& b);

struct Segmentation {
  std::vector<std::vector<const SubReconstruction*>> segments;  // each a list of consecutive runs
  std::vector<const SubReconstruction*> left_out;                // disagreeing runs
  std::vector<std::string> breaks;                               // why each break, for the log
};

// The usable (ok()) runs of `local` in order, grouped into segments.
Segmentation SplitIntoSegments(const LocalReconstruction& local, const SegmentOptions& options);

}  // namespace v2m::sfm
