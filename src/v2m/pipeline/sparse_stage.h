// The sparse stage when poses are given: loads them (io/pose_source: colmap:,
// par:, projmatrix:) against the user's image folder, keeps the posed images
// the frames stage kept as keyframes — renamed to their PNG names in
// WORK/frames — and writes WORK/sparse as a COLMAP text model. 3D points keep
// only the track elements of kept images, and go when fewer than two remain.
// Keyframes the frames stage held out (frames_stage.h) are left out of
// WORK/sparse; their poses go to WORK/sparse/holdout/ (COLMAP text, naming
// the images of WORK/frames/holdout/).
#pragma once

#include "v2m/io/pose_source.h"
#include "v2m/pipeline/stage_runner.h"

#include <filesystem>

namespace v2m::pipeline {

// Reads the frames stage's keyframes.json. Error when a keyframe has no pose.
// An empty `images_dir` means the frames came from a video: the posed images
// then pair with its keyframes by the frame number in their names (a COLMAP
// source only: the others need the image files).
Stage MakeSparseStage(const io::PoseSource& poses, const std::filesystem::path& images_dir);

// The part of `model` seen by the images named in `renames` (old name → new
// name), renamed; exposed for tests. Error naming `source` when a name in
// `renames` has no image in `model`.
SparseModel KeepImages(const SparseModel& model, const std::map<std::string, std::string>& renames,
                       const std::string& source);

}  // namespace v2m::pipeline
