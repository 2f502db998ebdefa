// The stages of `video2mesh run` after frames: structure from motion when no
// poses are given (sfm/sfm_job.h), depth maps of the
// keyframes (dense/depth_job.h), their tessellation and fusion
// (tessellate/tessellate_job.h) and the textured model
// (texture/texture_job.h). Each takes its section of the run's config
// (run_config.h) as its options and reads the earlier stages' folders:
//
//   WORK/depth/       <stem>.depth.bin, <stem>.conf.bin, <stem>.png, depth.json
//   WORK/tessellate/  fused.ply, summary.json
//   WORK/model/       model.obj, model.mtl, model_tex*.png, model.glb, model.ply, texture.json
#pragma once

#include "v2m/pipeline/stage_runner.h"
#include "v2m/sfm/sfm_job.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace v2m::run {

// Where the SfM model's frame and scale come from (neither: arbitrary).
struct SfmScaleSource {
  // A pose source for some of the keyframes (a synthetic dataset's
  // colmap:GT/sparse, a survey): the model is aligned to those poses — their
  // frame and scale — and sfm.json reports the pose errors; its images pair
  // with the keyframes by file stem, else by the frame number in the name
  // (frame_000012.png ↔ frame_0012.png).
  std::string reference;
  // The model is scaled to it. Here each frame may be named by file name,
  // stem or frame number (the last run of digits in the name): the stage
  // looks it up among the keyframes.
  std::optional<sfm::SfmJobOptions::KnownDistance> known_distance;
};

// The sparse stage when no poses are given: structure from motion of the
// keyframes (sfm/sfm_job.h), WORK/sparse as a COLMAP text model plus sfm.json.
pipeline::Stage MakeSfmStage(const nlohmann::json& sfm_section, const SfmScaleSource& scale = {});
pipeline::Stage MakeDepthStage(const nlohmann::json& depth_section);
// `depth_section` for the reference frames (its "every"): the tessellation
// meshes exactly the frames that have depth maps.
pipeline::Stage MakeTessellateStage(const nlohmann::json& tessellate_section, const nlohmann::json& depth_section);
pipeline::Stage MakeModelStage(const nlohmann::json& texture_section);

}  // namespace v2m::run
