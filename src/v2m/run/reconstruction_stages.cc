#include "v2m/run/reconstruction_stages.h"

#include "v2m/dense/depth_job.h"
#include "v2m/run/run_config.h"
#include "v2m/tessellate/tessellate_job.h"
#include "v2m/texture/texture_job.h"

namespace v2m::run {

namespace {

std::string SparsePoses(const pipeline::StageContext& ctx) { return "colmap:" + ctx.workspace.folder("sparse").string(); }

}  // namespace

pipeline::Stage MakeDepthStage(const nlohmann::json& section) {
  DepthOptionsFromJson(section);  // refuse bad options before any stage runs
  pipeline::Stage stage;
  stage.name = "depth";
  stage.reads = {"frames", "sparse"};
  stage.options = section;
  stage.run = [section](const pipeline::StageContext& ctx) {
    dense::DepthJobOptions o = DepthOptionsFromJson(section);
    o.every = ReferenceEvery(section);
    o.images = ctx.workspace.folder("frames");
    o.poses = SparsePoses(ctx);
    dense::RunDepthJob(o, dense::DepthJobLayout::Flat(ctx.output_dir));
  };
  return stage;
}

pipeline::Stage MakeTessellateStage(const nlohmann::json& section, const nlohmann::json& depth_section) {
  TessellateOptionsFromJson(section);
  const int every = ReferenceEvery(depth_section);
  pipeline::Stage stage;
  stage.name = "tessellate";
  stage.reads = {"frames", "sparse", "depth"};
  stage.options = section;
  stage.options["every"] = every;  // recorded: a change of the reference frames reruns it
  stage.run = [section, every](const pipeline::StageContext& ctx) {
    tessellate::TessellateJobOptions o;
    o.sequence = TessellateOptionsFromJson(section);
    o.every = every;
    o.skip_missing_depth = true;  // frames the depth stage skipped (depth.json says why)
    o.depth = ctx.workspace.folder("depth");
    o.images = ctx.workspace.folder("frames");
    o.poses = SparsePoses(ctx);
    tessellate::RunTessellateJob(o, ctx.output_dir);
  };
  return stage;
}

pipeline::Stage MakeModelStage(const nlohmann::json& section) {
  TextureOptionsFromJson(section);
  pipeline::Stage stage;
  stage.name = "model";
  stage.reads = {"frames", "sparse", "depth", "tessellate"};
  stage.options = section;
  stage.run = [section](const pipeline::StageContext& ctx) {
    texture::TextureJobOptions o;
    o.texture = TextureOptionsFromJson(section);
    o.mesh = ctx.workspace.folder("tessellate") / "fused.ply";
    o.images = ctx.workspace.folder("frames");
    o.poses = SparsePoses(ctx);
    o.depth = ctx.workspace.folder("depth");
    texture::RunTextureJob(o, ctx.output_dir);
  };
  return stage;
}

}  // namespace v2m::run
