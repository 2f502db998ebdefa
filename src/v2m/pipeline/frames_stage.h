// The frames stage: decodes the user's images or video into WORK/frames,
// keeping only the keyframes (keyframes.h), as <stem>.png (images) or
// frame_<index>.png (video), plus keyframes.json with every frame's decision
// (index, source, output, held_out, sharpness, parallax, kept, reason).
//
// Hold-out (`run --holdout K`, novel views for the evaluation): the j-th
// keyframe (0-based, in order) with j % K == K − 1 is written to
// WORK/frames/holdout/ instead (its "output" is holdout/<name>.png), so that
// the later stages, which read the images named by WORK/sparse, never see
// it; the sparse stage puts its pose in WORK/sparse/holdout/.
#pragma once

#include "v2m/io/image_io.h"
#include "v2m/pipeline/keyframes.h"
#include "v2m/pipeline/stage_runner.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace v2m::pipeline {

struct FramesInput {
  std::filesystem::path images_dir;  // exactly one of the two
  std::filesystem::path video;
  io::VideoFrameSelection selection;  // video only
};

nlohmann::json ToJson(const KeyframeOptions& options);
// Missing fields keep their defaults; InvalidArgument for an unknown field or
// a wrong type, naming the field.
KeyframeOptions KeyframeOptionsFromJson(const nlohmann::json& json);

// The subfolder of the frames and sparse stages' folders for held-out keyframes.
inline constexpr const char* kHoldoutFolder = "holdout";

// Keyframes from a video are named frame_NNNNNN.png by the index of the
// decoded frame, counting from 0; keyframes.json calls them "frame N".
// FrameNumberInName gives that number back from any name that carries one:
// the last run of digits in its stem (frame_000012.png, frame 12, 12.jpg →
// 12); -1 when there is none (or it has more than 18 digits).
long long FrameNumberInName(const std::string& name);

// The file name of the frame among `frames` that `name` stands for: its file
// name, its stem, or (all digits) its frame number. InvalidArgument starting
// with `what` and naming the first and last of the `noun`s (e.g. "keyframes")
// when none matches.
std::string FindFrameByName(const std::string& name, const std::vector<std::filesystem::path>& frames,
                            const std::string& what, const std::string& noun = "frames");

// InvalidArgument when neither or both inputs are given, or holdout_every is
// negative or 1 (which would hold out every keyframe).
Stage MakeFramesStage(const FramesInput& input, const KeyframeOptions& options, int holdout_every = 0);

}  // namespace v2m::pipeline
