// The stages of `video2mesh run` after frames and sparse: depth maps of the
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

pipeline::Stage MakeDepthStage(const nlohmann::json& depth_section);
// `depth_section` for the reference frames (its "every"): the tessellation
// meshes exactly the frames that have depth maps.
pipeline::Stage MakeTessellateStage(const nlohmann::json& tessellate_section, const nlohmann::json& depth_section);
pipeline::Stage MakeModelStage(const nlohmann::json& texture_section);

}  // namespace v2m::run
