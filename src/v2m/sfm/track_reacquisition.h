// Re-acquisition of lost tracks by descriptor matching (spec §A.3 step 1:
// tracks must survive blur, occlusion or a lost keyframe, or every gap
// splits a scene point into two unrelated tracks).
//
// When KLT loses a track, the tracker keeps the track's last position and an
// ORB descriptor computed there on that keyframe. New corners of the next
// few keyframes are described too and matched against the lost tracks:
//   1. nearest neighbour in Hamming distance with Lowe's ratio test, and
//      each corner given to one lost track only (the closest);
//   2. a geometric check: a fundamental matrix fitted by RANSAC between the
//      lost tracks' keyframe and the current one, on the candidate matches
//      together with the tracks that are alive in both keyframes (exact
//      correspondences when the gap is bridged; without them, e.g. after a
//      blank frame, the candidates alone); a candidate must be an inlier.
// The tracker then refines each surviving match by KLT from the old
// keyframe (klt_tracker.cc), so that the continued track follows the same
// scene point to sub-pixel precision, not merely a nearby corner, and looks
// for the remaining lost tracks where these verified matches say they went
// (guided re-acquisition, checked by the same epipolar test).
//
// Pixels only: no camera model (the fundamental matrix needs none).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace v2m::sfm {

struct ReacquisitionOptions {
  bool enabled = true;
  // A track last seen in keyframe k may be continued in keyframes
  // k+1 .. k+max_gap_frames (so max_gap_frames − 1 keyframes may be missing).
  int max_gap_frames = 3;
  // Lowe's ratio: best Hamming distance < ratio × second best.
  double ratio = 0.85;
  // Absolute bound on the best distance (ORB descriptors have 256 bits).
  int max_hamming_distance = 80;
  // Sampson distance (px) of an inlier to the fundamental matrix.
  double epipolar_threshold_px = 1.5;
  // Fewer correspondences than this (candidates + bridging tracks) between
  // the two keyframes: no fundamental matrix, no re-acquisition there.
  int min_correspondences = 16;
  // The KLT refinement may move a matched corner at most this far.
  double max_refinement_shift_px = 3.0;

  // Throws InvalidArgument naming the field ("ReacquisitionOptions.ratio").
  void Check() const;
};

// ORB descriptors (upright, one scale: keyframes of a video barely rotate
// or zoom over a few frames, and the upright descriptor is more distinctive)
// at `points` of `grey` (CV_8UC1). Points too near the border for the
// descriptor's patch get none: `described` receives, for each row of the
// result, the index of its point.
cv::Mat DescribePoints(const cv::Mat& grey, const std::vector<cv::Point2f>& points, std::vector<int>* described);

struct DescriptorMatch {
  int query = 0;  // row of the query descriptors (a lost track)
  int train = 0;  // row of the train descriptors (a new corner)
  int distance = 0;
};

// Ratio-test matches from `query` to `train` (CV_8U binary descriptors),
// with each train row used at most once (the smallest distance keeps it;
// ties go to the lower query row). Sorted by query.
std::vector<DescriptorMatch> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                              const ReacquisitionOptions& options);

// Inlier mask of the correspondences a[i] ↔ b[i] under a fundamental matrix
// estimated by RANSAC (normalised 8-point samples, Sampson distance below
// threshold_px, refitted on the inliers). All false when there are fewer
// than 8 correspondences or no model has 8 inliers. Deterministic for a
// given seed.
std::vector<bool> EpipolarInliers(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b,
                                  double threshold_px, std::uint64_t seed);

}  // namespace v2m::sfm
