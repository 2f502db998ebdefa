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

#include <nlohmann/json.hpp>

namespace v2m::run {

// The sparse stage when no poses are given: structure from motion of the
// keyframes (sfm/sfm_job.h), WORK/sparse as a COLMAP text model plus
// sfm.json. With `reference` (a pose source, e.g. a synthetic dataset's
// colmap:GT/sparse) the model is aligned to those poses — their frame and
// scale — and sfm.json reports the pose errors; reference images pair with
// the keyframes by file stem, else by the frame number in the name
// (frame_000012.png ↔ frame_0012.png).
pipeline::Stage MakeSfmStage(const nlohmann::json& sfm_section, const std::string& reference = "");
pipeline::Stage MakeDepthStage(const nlohmann::json& depth_section);
// `depth_section` for the reference frames (its "every"): the tessellation
// meshes exactly the frames that have depth maps.
pipeline::Stage MakeTessellateStage(const nlohmann::json& tessellate_section, const nlohmann::json& depth_section);
pipeline::Stage MakeModelStage(const nlohmann::json& texture_section);

}  // namespace v2m::run
