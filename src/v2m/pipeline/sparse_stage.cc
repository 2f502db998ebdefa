#include "v2m/pipeline/sparse_stage.h"

#include "v2m/core/error.h"
#include "v2m/io/colmap.h"
#include "v2m/io/read_file.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/pipeline/undistortion.h"

#include <nlohmann/json.hpp>

#include <set>

namespace v2m::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

SparseModel KeepImages(const SparseModel& model, const std::map<std::string, std::string>& renames,
                       const std::string& source) {
  SparseModel kept;
  std::set<std::string> found;
  for (const auto& [id, image] : model.images) {
    auto it = renames.find(image.name);
    if (it == renames.end()) continue;
    SparseImage copy = image;
    copy.name = it->second;
    kept.images.emplace(id, std::move(copy));
    kept.cameras.emplace(image.camera_id, model.cameras.at(image.camera_id));
    found.insert(image.name);
  }
  for (const auto& [old_name, new_name] : renames) {
    if (!found.count(old_name)) throw Error(source + ": keyframe " + old_name + " has no pose");
  }
  for (const auto& [id, point] : model.points) {
    SparsePoint copy = point;
    std::erase_if(copy.track, [&](const TrackElement& t) { return !kept.images.count(t.image_id); });
    if (copy.track.size() >= 2) kept.points.emplace(id, std::move(copy));
  }
  // Observations of dropped points no longer point anywhere.
  for (auto& [id, image] : kept.images) {
    for (std::uint64_t& point_id : image.point3d_ids) {
      if (point_id != kInvalidPoint3DId && !kept.points.count(point_id)) point_id = kInvalidPoint3DId;
    }
  }
  kept.Validate(source);
  return kept;
}

namespace {

// Source file name → PNG name of every kept keyframe, the reconstruction's
// and the held-out ones apart (their PNG name without the holdout/ folder:
// the held-out model names the images of WORK/frames/holdout).
struct KeptFrames {
  std::map<std::string, std::string> input, held_out;
};

KeptFrames ReadKeptFrames(const fs::path& keyframes_json) {
  const std::string text = io::ReadWholeFile(keyframes_json, "keyframe list");
  KeptFrames kept;
  try {
    const json list = json::parse(text);  // named: a temporary would die before the loop
    for (const json& frame : list.at("frames")) {
      if (!frame.at("kept").get<bool>()) continue;
      const std::string source = frame.at("source").get<std::string>();
      const fs::path output = frame.at("output").get<std::string>();
      if (frame.value("held_out", false)) kept.held_out[source] = output.filename().string();
      else kept.input[source] = output.string();
    }
  } catch (const json::exception& e) {
    throw FormatError(keyframes_json.string() + ": invalid keyframe list: " + e.what());
  }
  return kept;
}

// Keyframes of a video ("frame N" in keyframes.json) pair with the posed
// images whose names carry frame number N (FrameNumberInName): returns the
// map keyed by the pose's image name that KeepImages takes.
std::map<std::string, std::string> PairVideoKeyframes(const SparseModel& model,
                                                      const std::map<std::string, std::string>& kept,
                                                      const std::string& source) {
  std::map<long long, std::string> by_number;
  for (const auto& [id, image] : model.images) {
    const long long n = FrameNumberInName(image.name);
    if (n < 0) continue;
    if (!by_number.emplace(n, image.name).second)
      throw InvalidArgument(source + ": images " + by_number[n] + " and " + image.name + " both carry frame number " +
                            std::to_string(n) + "; with --video, poses pair with the frames by that number");
  }
  std::map<std::string, std::string> renames;
  for (const auto& [frame, output] : kept) {
    const long long n = FrameNumberInName(frame);
    const auto it = by_number.find(n);
    if (it == by_number.end())
      throw InvalidArgument(source + ": keyframe " + frame + " of the video has no pose (with --video, poses pair "
                            "with the decoded frames by the number in their image names, counting from 0: "
                            "frame_000000.png is the first frame)");
    renames[it->second] = output;
  }
  return renames;
}

}  // namespace

Stage MakeSparseStage(const io::PoseSource& poses, const fs::path& images_dir) {
  Stage stage;
  stage.name = "sparse";
  stage.input_paths = {poses.path};
  stage.reads = {"frames"};
  stage.options = {{"poses", poses.ToString()}};
  stage.run = [poses, images_dir](const StageContext& context) {
    fs::path keyframes_json;
    for (const fs::path& p : context.OutputsOf("frames")) {
      if (p.filename() == "keyframes.json") keyframes_json = p;
    }
    if (keyframes_json.empty()) {
      throw Error(context.workspace.manifest_path().string() + ": the frames stage recorded no keyframes.json");
    }
    const SparseModel model = io::LoadPoses(poses, images_dir);
    const KeptFrames kept = ReadKeptFrames(keyframes_json);
    const std::string source = poses.ToString();
    // Frames from a video (no image folder) pair by frame number.
    const auto renames = [&](const std::map<std::string, std::string>& frames) {
      return images_dir.empty() ? PairVideoKeyframes(model, frames, source) : frames;
    };
    io::WriteColmapModel(KeepImages(model, renames(kept.input), source), context.output_dir, io::ColmapFormat::kText);
    if (!kept.held_out.empty())
      io::WriteColmapModel(KeepImages(model, renames(kept.held_out), source), context.output_dir / kHoldoutFolder,
                           io::ColmapFormat::kText);
    UndistortSparseModel(context.output_dir, context.workspace.folder("frames"));  // pinhole keyframes for the rest
  };
  return stage;
}

}  // namespace v2m::pipeline
