// Feature tracks of an image set that is not a video (a ring of photos, a
// turntable, a walk with wide steps): where consecutive images are too far
// apart for KLT, tracks come from descriptor matches instead, so that the
// local reconstruction, the hierarchical merge and the bundle adjustment run
// unchanged on them (their input is a TrackSet either way).
//
//   features      SIFT (cv::SIFT, OpenCV ≥ 4.4) on every image, at most
//                 max_features, strongest first, as RootSIFT (L1-normalised,
//                 square-rooted: Arandjelović & Zisserman 2012, as COLMAP);
//   pairs         every pair when there are at most exhaustive_up_to images
//                 (a photo set need not be in capture order: the temple's
//                 file numbers jump around its ring); else each image with
//                 its next `neighbours` images in file order, and with
//                 `loop` the order is a ring (the last images also
//                 neighbour the first ones) — a pair that does not overlap
//                 just fails the verification;
//   matches       nearest neighbours in both directions (brute force, L2),
//                 Lowe's ratio test in both, kept when mutual;
//   verification  the matches as bearing vectors through the initial camera,
//                 the relative pose by the 5-point solver in a seeded MSAC
//                 (relative_pose.h); its inliers are the verified matches. A
//                 pair that is a pure rotation or a short baseline keeps its
//                 inliers (the local reconstruction decides about those);
//                 fewer than verification.min_inliers drops the pair;
//   order         after exhaustive matching, the images are put in the
//                 order of the strongest chain of verified matches (greedy:
//                 the pairs by inliers, descending, each taken unless it
//                 gives an image a third neighbour or closes a cycle), so that
//                 consecutive images overlap as the triplet reconstruction
//                 needs; on a ring that is the ring cut at its weakest link;
//   tracks        union-find over the verified matches of all pairs; a
//                 component with two features in one image is inconsistent
//                 (a wrong match somewhere) and dropped whole.
// Deterministic: SIFT and brute-force matching have no randomness, the
// verification is seeded per pair, and the pairs are verified in parallel
// into separate outputs.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/sfm/feature_tracks.h"
#include "v2m/sfm/klt_tracker.h"
#include "v2m/sfm/relative_pose.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace v2m::sfm {

struct DescriptorTrackOptions {
  int max_features = 4000;  // per image
  // SIFT's contrast threshold (OpenCV's, divided by its 3 layers per
  // octave): 0.02 is COLMAP's peak threshold 0.0067; OpenCV's 0.04 finds
  // half as many features on the temple's plaster.
  double contrast_threshold = 0.02;
  int neighbours = 3;       // later images each image is matched with
  bool loop = true;         // the sequence is a ring: the last images neighbour the first
  int exhaustive_up_to = 60;  // images; more: the next `neighbours` in file order
  double ratio = 0.8;       // Lowe's ratio test (COLMAP's default)
  // Verification threshold: inlier_sigmas × the angle of noise_px at the
  // initial focal length; generous, since that focal length is a guess (the
  // temple's true one is twice COLMAP's prior).
  double noise_px = 1.0;
  // min_inliers (15 by default, COLMAP's), RANSAC iterations; the noise
  // angle is set from noise_px.
  RelativePoseOptions verification = [] {
    RelativePoseOptions o;
    o.min_inliers = 15;
    return o;
  }();
  std::uint64_t seed = 1;
  // InvalidArgument naming the option when out of range.
  void Check() const;
};

// The image pairs to match, (i, j) with i < j, ascending: each image with
// its next `neighbours` (modulo `frames` when `loop`), each pair once.
std::vector<std::pair<int, int>> MatchingPairs(int frames, int neighbours, bool loop);

// Features of one image: keypoint positions (pixels, this project's
// convention), their colours and their descriptors (one row each).
struct ImageFeatures {
  std::vector<Vec2d> pixels;
  std::vector<Rgb8> colors;
  cv::Mat descriptors;
};

// Verified matches of one pair: (feature in image1, feature in image2).
struct PairMatches {
  int image1 = 0, image2 = 0;
  int putative = 0;  // mutual ratio-test matches
  std::vector<std::pair<int, int>> inliers;
  std::string status;  // "ok", or why the pair was dropped
};

// The images in the order of the strongest chain of verified matches (see
// above): order[k] = the image at position k. Images without verified
// matches, and separate chains, follow in ascending order of their first image.
std::vector<int> ChainOrder(int images, const std::vector<PairMatches>& pairs);

// Tracks from the verified matches by union-find over (image, feature):
// observations sorted by image, the colour of the first one; a component
// with two features in one image is dropped and counted in *inconsistent.
TrackSet TracksFromMatches(const std::vector<ImageFeatures>& features, const std::vector<PairMatches>& matches,
                           int* inconsistent = nullptr);

// Per-image statistics of a TrackSet in the tracker's terms: alive = tracks
// observed here, tracked = also observed in the previous image, reacquired
// = observed earlier but not in the previous image, created = first seen
// here, lost = observed in the previous image but not here.
std::vector<FrameTrackStats> TrackStatsOf(const TrackSet& tracks);

struct DescriptorTrackResult {
  // In the order of `order` (frame k of the tracks is input image order[k]).
  TrackSet tracks;
  std::vector<int> order;
  std::vector<FrameTrackStats> stats;
  std::vector<PairMatches> pairs;  // every pair matched, with the input's image indices
  int features = 0;                // over all images
  int inconsistent_tracks = 0;
};

// SIFT features of one image (CV_8UC1 grey or CV_8UC3 BGR), strongest
// first, at most options.max_features. InvalidArgument for an empty image or
// another type, naming `name`.
ImageFeatures ExtractFeatures(const cv::Mat& image, const std::string& name, const DescriptorTrackOptions& options);

// `features[i]`: ExtractFeatures of frame i (sequence order), `names` the
// frames' file names, `initial` the camera (its size is the images') the
// verification's bearings go through. InvalidArgument for fewer than two
// frames, sizes that differ or an option out of range.
DescriptorTrackResult BuildDescriptorTracks(const std::vector<ImageFeatures>& features,
                                            const std::vector<std::string>& names, const Intrinsics& initial,
                                            const DescriptorTrackOptions& options);

}  // namespace v2m::sfm
