#include "v2m/run/reconstruction_stages.h"

#include "v2m/core/error.h"
#include "v2m/dense/depth_job.h"
#include "v2m/io/image_io.h"
#include "v2m/io/pose_source.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/pipeline/undistortion.h"
#include "v2m/run/run_config.h"
#include "v2m/sfm/sfm_job.h"
#include "v2m/tessellate/tessellate_job.h"
#include "v2m/texture/texture_job.h"

#include <cctype>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace v2m::run {

namespace {

std::string SparsePoses(const pipeline::StageContext& ctx) { return "colmap:" + ctx.workspace.folder("sparse").string(); }

// The keyframes as the sparse model's cameras see them (undistorted when it undistorted them).
std::filesystem::path KeyframeImages(const pipeline::StageContext& ctx) {
  return pipeline::KeyframeImages(ctx.workspace.folder("sparse"), ctx.workspace.folder("frames"));
}

// Reference poses by keyframe file name (see MakeSfmStage).
std::map<std::string, Pose> ReferencePoses(const std::string& source, const std::vector<std::filesystem::path>& frames) {
  const SparseModel model = io::LoadPoses(io::PoseSource::Parse(source), {});
  std::map<std::string, Pose> by_stem;
  std::map<long long, Pose> by_number;
  for (const auto& [id, image] : model.images) {
    by_stem[std::filesystem::path(image.name).stem().string()] = image.pose();
    by_number[pipeline::FrameNumberInName(image.name)] = image.pose();
  }
  std::map<std::string, Pose> poses;
  for (const auto& f : frames) {
    const std::string name = f.filename().string();
    if (const auto it = by_stem.find(f.stem().string()); it != by_stem.end()) poses[name] = it->second;
    else if (const auto jt = by_number.find(pipeline::FrameNumberInName(name)); jt != by_number.end() && jt->first >= 0)
      poses[name] = jt->second;
  }
  if (poses.size() < 3)
    throw InvalidArgument(source + ": " + std::to_string(poses.size()) + " of the " + std::to_string(frames.size()) +
                          " keyframes have a reference pose (pairing by file stem or frame number); at least 3 needed");
  return poses;
}

// The keyframe `name` names (pipeline::FindFrameByName), for --known-distance.
std::string FindKeyframe(const std::string& name, const std::vector<std::filesystem::path>& frames) {
  return pipeline::FindFrameByName(name, frames, "--known-distance", "keyframes");
}

}  // namespace

pipeline::Stage MakeSfmStage(const nlohmann::json& section, const SfmScaleSource& scale) {
  SfmOptionsFromJson(section);
  pipeline::Stage stage;
  stage.name = "sparse";
  stage.reads = {"frames"};
  stage.options = {{"sfm", section}, {"reference", scale.reference}};
  if (scale.known_distance) {
    const sfm::SfmJobOptions::KnownDistance& k = *scale.known_distance;
    stage.options["known_distance"] = {{"frames", {k.frame_a, k.frame_b}}, {"distance", k.distance}};
  }
  if (!scale.reference.empty()) stage.input_paths.push_back(io::PoseSource::Parse(scale.reference).path);  // hashed
  stage.run = [section, scale](const pipeline::StageContext& ctx) {
    sfm::SfmJobOptions o = SfmOptionsFromJson(section);
    const std::vector<std::filesystem::path> frames = io::ListImages(ctx.workspace.folder("frames"));
    if (!scale.reference.empty()) o.reference_poses = ReferencePoses(scale.reference, frames);
    if (const auto& k = scale.known_distance)
      o.known_distance = {FindKeyframe(k->frame_a, frames), FindKeyframe(k->frame_b, frames), k->distance};
    sfm::RunSfmJob(frames, o, ctx.output_dir);
    pipeline::UndistortSparseModel(ctx.output_dir, ctx.workspace.folder("frames"));  // k1, k2 refined: pinhole keyframes
  };
  return stage;
}

pipeline::Stage MakeDepthStage(const nlohmann::json& section) {
  DepthOptionsFromJson(section);  // refuse bad options before any stage runs
  pipeline::Stage stage;
  stage.name = "depth";
  stage.reads = {"frames", "sparse"};
  stage.options = section;
  stage.run = [section](const pipeline::StageContext& ctx) {
    dense::DepthJobOptions o = DepthOptionsFromJson(section);
    o.every = ReferenceEvery(section);
    o.images = KeyframeImages(ctx);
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
    o.images = KeyframeImages(ctx);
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
    o.images = KeyframeImages(ctx);
    o.poses = SparsePoses(ctx);
    o.depth = ctx.workspace.folder("depth");
    texture::RunTextureJob(o, ctx.output_dir);
  };
  return stage;
}

}  // namespace v2m::run
