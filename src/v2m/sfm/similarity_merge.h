// Merging two reconstructions that share frames and tracks (spec §A.3 step
// 2): each is in its own frame and scale, so B is mapped into A by a 7-DoF
// similarity, the poses and points are united, and a bundle adjustment (with
// the feature budget) makes them agree.
//
// The similarity B → A, X_A = s·R·X_B + t, comes from the common frames and
// the common points rather than from a RANSAC fit of the common points alone:
//   R = the chordal mean of R_A,iᵀ·R_B,i over the common frames i (a shared
//       camera fixes the relative orientation by itself),
//   s = the median over (common frame i, common point p seen in i) of
//       |X_A,p − c_A,i| / |X_B,p − c_B,i| (the ratio of the point's distances
//       from the same camera: many samples, robust to badly triangulated
//       points by the median, no inlier threshold, whose scale would be
//       unknown and whose right value grows with depth),
//   t = the mean of c_A,i − s·R·c_B,i.
// Consecutive sub-reconstructions overlap by one or two frames, where a
// point-only fit would rest on short-baseline points; one common frame is
// enough here. Without common points the scale comes from the distance of two
// common centres.
#pragma once

#include "v2m/eval/pose_alignment.h"
#include "v2m/sfm/bundle_adjustment.h"
#include "v2m/sfm/reconstruction.h"

namespace v2m::sfm {

// X' = s·R·X + t, the type the pose evaluation aligns with.
using Similarity = eval::Similarity;

// Maps the world of `rec` by X' = s·R·X + t: points move, poses follow
// (R_i' = R_i·Rᵀ, c_i' = s·R·c_i + t), so every projection is unchanged.
void TransformReconstruction(const Similarity& similarity, Reconstruction& rec);

struct SimilarityEstimate {
  Similarity b_to_a;
  int common_frames = 0;
  int scale_samples = 0;  // (frame, point) pairs behind the median scale
};

// Throws GeometryError when A and B share no frame, or the scale is
// undetermined (no common point and fewer than two distinct common centres).
SimilarityEstimate EstimateSimilarity(const Reconstruction& a, const Reconstruction& b);

struct MergeOptions {
  BundleAdjustmentOptions ba;  // the merge BA (set feature_budget for §A.3's n0)
  bool bundle_adjust = true;
  // Frames adjusted on each side of the common frames (in frame order); the
  // others are held constant with the points only they see, since both inputs
  // were adjusted already. 0 = adjust everything. Bounds the cost of a merge
  // by the window, so the merges of a sequence cost O(frames), not
  // O(frames · log(parts)).
  int window = 0;
};

struct MergeSummary {
  SimilarityEstimate similarity;
  int common_points = 0;
  BundleAdjustmentSummary ba;
};

// The union of A and B in A's frame, then a BA. A's intrinsics and A's poses
// of the common frames are kept; a track in both gets the union of its
// observations (A's pixel where both have the frame) and whichever of the two
// positions reprojects better into the merged cameras.
Reconstruction MergeReconstructions(const Reconstruction& a, const Reconstruction& b, const MergeOptions& options,
                                    MergeSummary* summary = nullptr);

}  // namespace v2m::sfm
