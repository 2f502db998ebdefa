// Whole-sequence geometry from consecutive sub-reconstructions (spec §A.3
// steps 2–4) and the self-calibration report.
//
// Step 2: the ordered sub-reconstructions (each in its own frame and scale,
// consecutive ones sharing at least one frame) are merged pairwise, level by
// level — (0,1), (2,3), … then pairs of pairs — with a bundle adjustment at
// each merge (feature budget n0, only a window of frames around the junction
// adjusted, a few iterations: the final BAs decide the accuracy; the
// intrinsics fixed in small merges and refined from merge_refine_focal_frames
// on). A balanced tree keeps every BA's input already adjusted on both
// sides; with the window, step 2 costs O(frames). The merges of one level
// are independent and run in parallel, each BA on one thread, so the result
// does not depend on the thread count.
// Step 3: a BA of everything refining the shared intrinsics too (budget on).
// Step 4: the same without the budget; the covariance of the intrinsics at
// its solution (bundle_adjustment.h) says how well the camera is determined.
//
// The result is in the frame of the first sub-reconstruction.
#pragma once

#include "v2m/sfm/bundle_adjustment.h"
#include "v2m/sfm/reconstruction.h"
#include "v2m/sfm/similarity_merge.h"

#include <functional>
#include <string>
#include <vector>

namespace v2m::sfm {

struct HierarchicalSfmOptions {
  // Loss, thresholds, iterations, threads, solver of every BA; its
  // feature_budget, refine_intrinsics and covariance flags are set per step.
  BundleAdjustmentOptions ba;
  int feature_budget = 500;  // n0 of steps 2–3 (§A.9); 0 = none
  // Frames adjusted on each side of the junction in a merge BA (0 = all):
  // see MergeOptions::window. Steps 3–4 adjust everything anyway.
  int merge_window = 10;
  // The merge BAs' Levenberg–Marquardt limits (ba.max_iterations and
  // ba.function_tolerance apply to steps 3–4). The merges start close to
  // the solution (the similarity of two adjusted halves): on the synthetic
  // flights 3–11 iterations reach what 100 would, and the last ones change
  // the cost by less than 1e-4.
  int merge_max_iterations = 10;
  double merge_function_tolerance = 1e-4;
  int merge_filter_rounds = 1;
  // Merges whose result has at least this many frames also refine the
  // intrinsics (as steps 3–4 do: refine_intrinsics, constant_intrinsics),
  // so a long sequence is not assembled with the initial focal length (at
  // 1000 frames, from a focal length 3 % off, that left 0.5° of rotation
  // error after steps 3–4). 0 = never.
  int merge_refine_focal_frames = 10;
  std::uint64_t seed = 0;    // of the budget's random order (one stream per BA)
  bool refine_intrinsics = true;            // steps 3–4; false: the camera stays as given
  std::vector<std::string> constant_intrinsics;  // held in steps 3–4 (e.g. {"k2"})
  // The focal length is "well determined" when 3σ_f is within this fraction
  // of f (0.5 %: the accuracy target of the SfM stage).
  double focal_accuracy = 0.005;
  // Called with the fraction of the work done (0..1), weighted by the frames
  // of each BA, after each merge and each final BA.
  std::function<void(double)> progress;
};

struct SelfCalibration {
  std::vector<std::string> names;
  std::vector<double> values, stddev;
  double focal = 0, focal_stddev = 0;
  bool focal_well_determined = false;
  std::string note;  // one sentence for the user
};

struct MergeRecord {
  int level = 0;
  int frames = 0;  // of the merged reconstruction
  MergeSummary merge;
};

struct HierarchicalSfmSummary {
  int parts = 0, levels = 0;
  std::vector<MergeRecord> merges;
  BundleAdjustmentSummary refine_with_budget, refine_all;  // steps 3 and 4
  SelfCalibration calibration;
  double time_s = 0;
  std::string ToString() const;
};

// Throws InvalidArgument for no parts; GeometryError when neighbours share no
// frame (naming them) or a BA has nothing to adjust.
Reconstruction HierarchicalSfm(std::vector<Reconstruction> parts, const HierarchicalSfmOptions& options,
                               HierarchicalSfmSummary* summary = nullptr);

// Steps 3 and 4 alone on `rec` (its intrinsics, poses and points): a BA of
// everything refining the camera with the budget (seeded by `seed`), one
// without, and the self-calibration report, into `summary`'s
// refine_with_budget, refine_all and calibration. `advance` (may be empty)
// is called after each BA. For a model that grew after its hierarchical
// merge (model_growth.h). Throws as BundleAdjust does.
void RefineWholeSequence(Reconstruction& rec, const HierarchicalSfmOptions& options, std::uint64_t seed,
                         HierarchicalSfmSummary& summary, const std::function<void()>& advance = {});

}  // namespace v2m::sfm
