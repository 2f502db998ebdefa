// The initial focal length of self-calibration, from pilot reconstructions
// of short chunks of the sequence.
//
// Why: every sub-reconstruction (local_reconstruction.h) is built with one
// camera and no bundle adjustment, and the merges refine the focal length
// only from merge_refine_focal_frames frames on. With COLMAP's guess of 1.2 ×
// the larger side, a 70° lens (the lab's interior: f = 457 px at 640 × 360,
// the guess 768 px, 68 % off) gives triplets whose relative rotations are
// 2–12° wrong at 5–12° of rotation per keyframe, and the merges then join
// wrong pieces. (A score of the triplets themselves — their residuals at
// each candidate focal length — does not work: the relative pose absorbs
// the focal error and the residuals barely change.)
//
// How: the sub-reconstructions of the guess are cut into chunks of
// chunk_runs consecutive ones (within a segment, sfm_job.cc); the
// max_chunks chunks with the most points are each reconstructed by the
// hierarchical SfM (hierarchical_sfm.h: merges, then the BAs refining f, with
// the covariance of f). The chunk with the smallest relative standard
// deviation of f gives the initial focal length if that is below
// max_relative_stddev; otherwise the guess stays. The chunks run one after
// the other, each as the full run would (deterministic, thread-count
// independent).
#pragma once

#include "v2m/sfm/hierarchical_sfm.h"
#include "v2m/sfm/reconstruction.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace v2m::sfm {

struct FocalSearchOptions {
  bool enabled = true;
  int chunk_runs = 12;      // sub-reconstructions per pilot chunk (~13 frames of triplets)
  int max_chunks = 3;       // pilots: the chunks with the most points
  // n0 of the pilots' merges and step 3 (their step 4 takes every point):
  // a pilot only needs f to ~1 %, the final BAs refine it.
  int feature_budget = 200;
  double max_relative_stddev = 0.01;  // σ_f / f of the best pilot to be used
  // A pilot focal length within this fraction of the guess keeps the guess
  // (no second pass over the sequence).
  double min_change = 0.01;
  void Check() const;       // InvalidArgument naming the field
};

struct FocalPilot {
  int first_frame = 0, last_frame = 0;
  int points = 0;             // of the chunk's sub-reconstructions
  double focal = 0, focal_stddev = 0;  // 0 when the pilot failed
  std::string failure;
};

struct FocalSearchResult {
  double focal = 0;      // the initial focal length to use
  bool changed = false;  // true: focal differs from the guess (reconstruct again with it)
  std::vector<FocalPilot> pilots;
  std::string note;
  nlohmann::json ToJson() const;
};

// `chunks`: candidate chunks, each a list of consecutive sub-reconstructions
// (all made with `guess_focal`) that share frames.
FocalSearchResult SearchInitialFocal(const std::vector<std::vector<const Reconstruction*>>& chunks, double guess_focal,
                                     const HierarchicalSfmOptions& global, const FocalSearchOptions& options);

}  // namespace v2m::sfm
