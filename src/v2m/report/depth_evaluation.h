// The report's depth figures: every depth map of the run against the ground
// truth of the same frame (eval::EvaluateDepth), per frame and over all
// frames, plus an error heat map per frame (eval::DepthErrorImage).
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

namespace v2m::report {

struct DepthEvaluationOptions {
  int labels = 128;  // S for N_B, over each frame's ground-truth depth range (eval's default)
  int thumbnail_width = 480;  // error heat maps wider than this are scaled down
};

// `estimates`: the run's <stem>.depth.bin files. Each is compared with
// G/depth/<stem>.depth.bin; a frame without ground truth is listed under
// "frames_without_truth", a ground-truth frame without an estimate (dropped as
// a keyframe) under "truths_without_estimate" — neither counts in the figures.
// Writes <error_dir>/error_<stem>.png per evaluated frame (thumbnail.h). Returns
//   {"frames": [ eval::ToJson + "frame", "estimate", "truth", "error_image",
//                "headline" {within_1pct, n_b_permille, median_relative_error,
//                density, weak {within_1pct, density} | null} ],
//    "summary": eval::ToJson of all frames stacked + "label_metrics" + "headline",
//    "frames_without_truth": [...], "truths_without_estimate": [...]}
// "summary" is null when no frame has ground truth.
nlohmann::json EvaluateDepthFrames(const std::vector<std::filesystem::path>& estimates,
                                   const std::filesystem::path& gt, const std::filesystem::path& error_dir,
                                   const DepthEvaluationOptions& options = {});

}  // namespace v2m::report
