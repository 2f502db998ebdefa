// Feature tracks along a keyframe sequence (spec §A.3 step 1): Shi–Tomasi
// corners re-detected per grid cell (corner_grid.h), followed frame to frame
// by pyramidal Lucas–Kanade (cv::calcOpticalFlowPyrLK) with a
// forward–backward check, a border check and an epipolar check, and
// re-acquired after a gap by ORB descriptors (track_reacquisition.h).
//
// Streaming: AddFrame() takes the keyframes in order and keeps only the
// live tracks, the recently lost ones and the image pyramids of the last
// max_gap_frames + 1 keyframes, so a sequence of any length fits; the
// observations themselves (the output) grow with the sequence.
//
// Pixels only, in the project's convention (pixel centres at integer
// coordinates): no camera model. Deterministic: no randomness but seeded
// RANSAC; OpenCV's KLT and ORB (OpenCV's own thread pool) and the affine
// fits (ParallelFor) are computed per point.
//
// Per keyframe f > 0, in this order:
//   1. KLT from f−1 to f of every live track, starting from the track's own
//      last displacement (or the median one) — consecutive keyframes may
//      move by a quarter of the image width; a track survives when the
//      backward flow returns within max_forward_backward_px, the affine fit
//      of its first observation's patch (below) converges near the KLT
//      position with a correlation of at least min_correlation, it stays
//      border_px inside the image, and it fits the fundamental matrix of
//      f−1 ↔ f (RANSAC over all surviving tracks) within
//      epipolar_threshold_px;
//   2. lost tracks get an ORB descriptor at their last position (in f−1);
//   3. cells with fewer live tracks than their share get new corners;
//   4. new corners are matched to the tracks lost in f−G .. f−1; a match
//      that passes the ratio and epipolar tests is refined by KLT from the
//      lost track's keyframe and continues that track (same id, a gap in
//      frames); the other lost tracks of that keyframe are then looked for
//      where their verified neighbours moved (guided), tracked from their
//      keyframe and kept if they fit the epipolar geometry — except, from
//      the keyframe just before, the tracks whose KLT had converged into
//      this one (the same attempt again; only a check after KLT lost them);
//      the other new corners start new tracks.
// Every observation after the first is the position of that affine fit
// (see affine_window_size), not KLT's, so a track does not drift along the
// sequence: 0.4 px median error of frame-to-frame KLT at 6° per keyframe
// becomes 0.1 px on the synthetic flight.
#pragma once

#include "v2m/sfm/corner_grid.h"
#include "v2m/sfm/feature_tracks.h"
#include "v2m/sfm/track_reacquisition.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace v2m::sfm {

struct TrackerOptions {
  CornerGridOptions detection;
  // KLT window side (px, odd). 21 is OpenCV's default and fits the
  // synthetic flight's textures at 640 × 480.
  int window_size = 21;
  // Pyramid levels above the full image; 0 = automatic: the most levels
  // whose coarsest image is still at least 2 windows high (3 at 640 × 480,
  // 4 at 1280 × 720). With the motion prediction this follows shifts of a
  // quarter of the image width.
  int pyramid_levels = 0;
  // KLT's iterations per level and the update size that stops it. Looser
  // than OpenCV's defaults (30, 0.01 px): every kept position is the affine
  // fit's (below), which needs KLT only within its reach, and the
  // forward–backward check's 1 px does not need 0.01 px steps; KLT was
  // three quarters of the tracker's CPU time.
  int max_iterations = 10;
  double epsilon_px = 0.03;
  // Forward–backward check: the track tracked back from f to f−1 must land
  // within this distance (px) of where it started.
  double max_forward_backward_px = 1.0;
  // Affine refinement (klt_tracker.cc): the patch of this side (px, odd)
  // around a track's first observation is fitted to each later keyframe by
  // an affine warp with gain and offset; the track ends when the fit does
  // not converge, its normalised cross-correlation is below
  // min_correlation, or it moves the KLT position by more than
  // max_affine_correction_px.
  bool refine_affine = true;  // false: KLT positions as they are (for comparison)
  int affine_window_size = 15;
  double min_correlation = 0.85;
  double max_affine_correction_px = 2.0;
  // A tracked position closer than this to the image border ends the track.
  double border_px = 2.0;
  // Sampson distance (px) to the fundamental matrix between consecutive
  // keyframes; 0 = no epipolar check. Skipped when fewer than
  // reacquisition.min_correspondences tracks survive the other checks.
  double epipolar_threshold_px = 1.0;
  ReacquisitionOptions reacquisition;
  // Tracks with fewer observations are dropped by Finish().
  int min_track_length = 2;

  // Levels used for an image of this size.
  int PyramidLevelsFor(int width, int height) const;
  // Throws InvalidArgument naming the field ("TrackerOptions.window_size").
  void Check() const;
};

// What happened to the tracks at one keyframe (counts before Finish()'s
// length filter).
struct FrameTrackStats {
  std::string name;
  int tracked = 0;     // continued from the previous keyframe by KLT
  int lost = 0;        // alive in the previous keyframe, not continued into this one
  int reacquired = 0;  // lost earlier, continued here (descriptor match or guided)
  int created = 0;     // new tracks started here
  int alive = 0;       // tracks observed in this keyframe
};

// The patch of a track's first observation prepared for the affine fit
// (klt_tracker.cc): part of SequenceTracker's state, not of its interface.
struct AffineTemplate {
  std::vector<float> patch;  // affine_window_size², row-major
  std::vector<float> sd;     // 6 per pixel: steepest-descent images, gain and offset projected out
  Eigen::Matrix<double, 6, 6> inverse_hessian = Eigen::Matrix<double, 6, 6>::Zero();
  bool valid = false;        // false for a flat patch
};

class SequenceTracker {
 public:
  explicit SequenceTracker(const TrackerOptions& options);  // options.Check()
  ~SequenceTracker();
  SequenceTracker(const SequenceTracker&) = delete;
  SequenceTracker& operator=(const SequenceTracker&) = delete;

  // The next keyframe: CV_8UC1 (grey), CV_8UC3 (BGR) or CV_8UC4 (BGRA), the
  // size of the first one. InvalidArgument naming `name` for an empty image,
  // another depth or channel count, or another size (both sizes named).
  void AddFrame(const cv::Mat& image, const std::string& name);

  // The tracks with at least min_track_length observations, in order of
  // creation (the track id of TrackSet is the index). Ends the sequence:
  // AddFrame() afterwards is an error.
  TrackSet Finish();

  int frames() const { return static_cast<int>(frame_names_.size()); }
  const std::vector<FrameTrackStats>& frame_stats() const { return stats_; }

 private:
  // The first observation's patch and the affine warp that maps it to the
  // last observation.
  struct Appearance {
    AffineTemplate reference;
    Eigen::Matrix2d warp = Eigen::Matrix2d::Identity();
  };
  struct LiveTrack {
    int id = 0;
    cv::Point2f pos;
    cv::Point2f step;        // displacement over the last keyframe interval
    bool has_step = false;
    Appearance appearance;
  };
  struct LostTrack {
    int id = 0;
    int frame = 0;           // keyframe of the last observation
    cv::Point2f pos;
    cv::Mat descriptor;      // one row, ORB at pos in that keyframe
    Appearance appearance;
    // Frame-to-frame KLT into keyframe frame + 1 failed (no convergence or
    // the forward–backward check), rather than a later check on where it went.
    bool klt_failed = false;
  };
  struct Keyframe {
    int index = 0;
    cv::Mat grey;
    std::vector<cv::Mat> pyramid;  // cv::buildOpticalFlowPyramid, with derivatives
  };
  // Refines `pos` by the affine fit of `appearance` into `cur`; false when
  // the fit fails (see TrackerOptions::min_correlation).
  bool RefineByAppearance(const Keyframe& cur, Appearance& appearance, cv::Point2f& pos) const;

  void CheckFrame(const cv::Mat& image, const std::string& name) const;
  void TrackIntoFrame(const Keyframe& prev, const Keyframe& cur, FrameTrackStats& stats);
  void StartOrReacquire(const Keyframe& cur, const cv::Mat& image, FrameTrackStats& stats);
  std::vector<int> Reacquire(const Keyframe& cur, const std::vector<cv::Point2f>& corners,
                             std::vector<cv::Point2f>& guided);
  void GuidedReacquire(const Keyframe& src, const Keyframe& cur, const std::vector<int>& lost_rows,
                       const std::vector<cv::Point2f>& va, const std::vector<cv::Point2f>& vb,
                       std::vector<bool>& taken, std::vector<cv::Point2f>& guided);
  std::vector<bool> TrackFrom(const Keyframe& src, const Keyframe& cur, const std::vector<cv::Point2f>& from,
                              std::vector<cv::Point2f>& guess, std::vector<Appearance>& appearance,
                              int levels) const;
  void ContinueLostTrack(LostTrack& lost, const cv::Point2f& pos, Appearance appearance, int frame);
  void BridgingTracks(int source, std::vector<cv::Point2f>& a, std::vector<cv::Point2f>& b) const;
  const Keyframe* FindKeyframe(int index) const;

  TrackerOptions options_;
  int width_ = 0, height_ = 0, levels_ = 0;
  bool finished_ = false;
  std::vector<std::string> frame_names_;
  std::vector<Track> tracks_;
  std::vector<LiveTrack> live_;
  std::vector<LostTrack> lost_;
  std::deque<Keyframe> recent_;
  std::vector<FrameTrackStats> stats_;
};

}  // namespace v2m::sfm
