#include "v2m/report/report_content.h"

#include "v2m/core/error.h"
#include "v2m/core/interrupt.h"
#include "v2m/core/logging.h"
#include "v2m/io/image_io.h"
#include "v2m/io/read_file.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/pipeline/undistortion.h"
#include "v2m/report/depth_evaluation.h"
#include "v2m/report/mesh_evaluation.h"
#include "v2m/report/rendering_report.h"
#include "v2m/report/thumbnail.h"
#include "v2m/report/viewer_bundle.h"

#include <algorithm>
#include <map>

namespace v2m::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The summary file each reported stage writes, relative to the workspace.
const char* SummaryFileOf(const std::string& stage) {
  if (stage == "depth") return "depth/depth.json";
  if (stage == "tessellate") return "tessellate/summary.json";
  if (stage == "model") return "model/texture.json";
  return nullptr;
}

bool IsComplete(const pipeline::Manifest& manifest, const std::string& stage) {
  const pipeline::StageRecord* record = manifest.Find(stage);
  return record != nullptr && record->status == pipeline::StageStatus::kComplete;
}

// The recorded output of `stage` whose path relative to the workspace is `relative`; empty if none.
fs::path RecordedOutput(const pipeline::StageContext& ctx, const std::string& stage, const std::string& relative) {
  for (const fs::path& path : ctx.OutputsOf(stage))
    if (fs::relative(path, ctx.workspace.root()).generic_string() == relative) return path;
  return {};
}

json ParseJsonFile(const fs::path& path) {
  const std::string text = io::ReadWholeFile(path, "stage summary");
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw FormatError(path.string() + ": not valid JSON");
  return j;
}

json StageEntry(const pipeline::StageContext& ctx, const pipeline::StageRecord& record) {
  json entry = {{"name", record.name},
                {"status", pipeline::ToString(record.status)},
                {"wall_s", record.wall_s},
                {"peak_rss_mb", record.peak_rss_mb},
                {"peak_rss_scope", record.peak_rss_scope},
                {"started", record.started},
                {"finished", record.finished},
                {"options", record.options},
                {"outputs", record.outputs.size()},
                {"error", record.error},
                {"summary_file", nullptr},
                {"summary", nullptr}};
  const char* summary = SummaryFileOf(record.name);
  if (summary != nullptr && record.status == pipeline::StageStatus::kComplete) {
    const fs::path path = RecordedOutput(ctx, record.name, summary);
    if (!path.empty()) {
      entry["summary_file"] = summary;
      entry["summary"] = ParseJsonFile(path);
    }
  }
  return entry;
}

// The depth maps of the depth stage and their previews, by stem.
struct DepthFiles {
  std::vector<fs::path> maps;
  std::map<std::string, fs::path> previews;
};

DepthFiles DepthFilesOf(const pipeline::StageContext& ctx) {
  DepthFiles files;
  for (const fs::path& path : ctx.OutputsOf("depth")) {
    const std::string name = path.filename().string();
    if (path.parent_path().filename() != "depth") continue;  // only the folder's own files
    if (name.ends_with(".depth.bin")) files.maps.push_back(path);
    else if (name.ends_with(".png")) files.previews[name.substr(0, name.size() - 4)] = path;
  }
  std::sort(files.maps.begin(), files.maps.end(),
            [](const fs::path& a, const fs::path& b) { return io::NaturalLess(a.string(), b.string()); });
  return files;
}

json DepthPreviews(const DepthFiles& files, const ReportOptions& options, const fs::path& out_dir) {
  json previews = json::array();
  for (const fs::path& map : files.maps) {
    const std::string stem = map.filename().string().substr(0, map.filename().string().size() - 10);
    const auto it = files.previews.find(stem);
    if (it == files.previews.end()) continue;
    const std::string name = "depth_" + stem + ".png";
    WriteThumbnail(io::ReadImage(it->second, cv::IMREAD_COLOR), options.thumbnail_width, out_dir / name);
    previews.push_back({{"frame", stem}, {"image", name}});
  }
  return previews;
}

json ModelEntry(const pipeline::StageContext& ctx) {
  const fs::path glb = RecordedOutput(ctx, "model", "model/model.glb");
  const fs::path ply = RecordedOutput(ctx, "model", "model/model.ply");
  return {{"glb", glb.empty() ? json(nullptr) : json("model/model.glb")},
          {"glb_bytes", glb.empty() ? json(nullptr) : json(fs::file_size(glb))},
          {"ply", ply.empty() ? json(nullptr) : json("model/model.ply")}};
}

// True when the sparse stage undistorted the keyframes (pipeline/undistortion.h).
bool Undistorted(const pipeline::StageContext& ctx) {
  return pipeline::KeyframeImages(ctx.workspace.folder("sparse"), ctx.workspace.folder("frames")) !=
         ctx.workspace.folder("frames");
}

json GroundTruthSection(const pipeline::StageContext& ctx, const ReportOptions& options, bool depth, bool model) {
  json evaluation = {{"dataset", fs::absolute(options.gt).string()}, {"depth", nullptr}, {"mesh", nullptr}};
  if (depth && Undistorted(ctx)) {
    evaluation["depth_note"] = "not compared: the depth maps are of the undistorted keyframes, the ground truth of "
                               "the frames as given";
  } else if (depth) {
    DepthEvaluationOptions depth_options;
    depth_options.labels = options.depth_labels;
    depth_options.thumbnail_width = options.thumbnail_width;
    evaluation["depth"] = EvaluateDepthFrames(DepthFilesOf(ctx).maps, options.gt, ctx.output_dir, depth_options);
  }
  const fs::path ply = model ? RecordedOutput(ctx, "model", "model/model.ply") : fs::path();
  if (!ply.empty()) {
    ThrowIfInterrupted();  // before the mesh evaluation, the report's longest step
    MeshEvaluationOptions mesh_options;
    mesh_options.tolerances = options.mesh_tolerances;
    mesh_options.headline_tolerance = options.headline_tolerance;
    evaluation["mesh"] = EvaluateModelMesh(ply, options.gt, mesh_options);
    evaluation["mesh"]["reconstruction"] = "model/model.ply";
  }
  return evaluation;
}

// The model rendered from the run's cameras (rendering_report.h), or null
// when the run has no textured OBJ or no posed frames to render it from.
json RenderingOf(const pipeline::StageContext& ctx, const ReportOptions& options) {
  const fs::path obj = RecordedOutput(ctx, "model", "model/model.obj");
  if (obj.empty() || !IsComplete(ctx.manifest, "frames") || !IsComplete(ctx.manifest, "sparse")) return nullptr;
  ThrowIfInterrupted();
  RenderingSources sources;
  sources.model_obj = obj;
  sources.sparse = ctx.workspace.folder("sparse");
  sources.frames = pipeline::KeyframeImages(sources.sparse, ctx.workspace.folder("frames"));
  sources.holdout_frames = sources.frames / pipeline::kHoldoutFolder;
  sources.holdout_sparse = sources.sparse / pipeline::kHoldoutFolder;
  // Ground-truth depth is in the cameras of the frames as given: not those of undistorted keyframes.
  if (!options.gt.empty() && fs::is_directory(options.gt / "depth") && !Undistorted(ctx))
    sources.gt_depth = options.gt / "depth";
  RenderingReportOptions rendering;
  rendering.every = options.rendering_every;
  rendering.panel_width = options.thumbnail_width;
  json section = RenderingSection(sources, rendering, ctx.output_dir);
  section["model"] = "model/model.obj";
  return section;
}

// sfm.json of the sparse stage when it ran structure from motion (no poses given).
json SfmOf(const pipeline::StageContext& ctx) {
  const fs::path path = ctx.workspace.folder("sparse") / "sfm.json";
  if (!fs::exists(path)) return nullptr;
  try {
    return json::parse(io::ReadWholeFile(path, "structure-from-motion summary"));
  } catch (const json::exception& e) {
    throw FormatError(path.string() + ": " + e.what());
  }
}

// The rendering's key figures for the headline (and `run`'s summary lines):
// from the input views, and of the held-out (novel) views when there are.
void AddRenderingHeadline(const json& rendering, json& headline) {
  const json& input = rendering.contains("input_views") ? rendering["input_views"] : rendering["overall"];
  headline["textured_coverage"] = input["textured_coverage"];
  headline["psnr_db"] = input["psnr_db"];
  if (rendering.contains("held_out")) headline["novel_view_psnr_db"] = rendering["held_out"]["psnr_db"];
}

}  // namespace

json BuildReportJson(const pipeline::StageContext& ctx, const ReportOptions& options) {
  const pipeline::Manifest& manifest = ctx.manifest;
  json report = {{"format", kReportFormat}, {"version", kReportVersion},
                 {"workspace", fs::absolute(ctx.workspace.root()).string()},
                 {"inputs", manifest.inputs}, {"options", manifest.options}, {"report_options", ToJson(options)}};
  json stages = json::array(), missing = json::array();
  double total_s = 0;
  for (const pipeline::StageRecord& record : manifest.stages) {
    if (record.name == "report") continue;  // this stage: still running
    stages.push_back(StageEntry(ctx, record));
    total_s += record.wall_s;
  }
  for (const std::string& name : ReportedStages())
    if (!IsComplete(manifest, name)) missing.push_back(name);
  report["stages"] = stages;
  report["stages_missing"] = missing;
  report["total_wall_s"] = total_s;
  report["peak_rss_mb"] = nullptr;
  for (const auto& s : stages)
    if (report["peak_rss_mb"].is_null() || s["peak_rss_mb"].get<double>() > report["peak_rss_mb"].get<double>())
      report["peak_rss_mb"] = s["peak_rss_mb"];

  const bool depth = IsComplete(manifest, "depth"), model = IsComplete(manifest, "model");
  report["depth_previews"] = depth ? DepthPreviews(DepthFilesOf(ctx), options, ctx.output_dir) : json::array();
  report["model"] = model ? ModelEntry(ctx) : json(nullptr);
  const bool viewer = model && !report["model"]["glb"].is_null() && !ViewerBundle().empty();
  report["viewer"] = {{"built", !ViewerBundle().empty()}, {"note", std::string(ViewerBuildNote())},
                      {"script", viewer ? json("viewer.js") : json(nullptr)},
                      {"model_script", viewer ? json("model.js") : json(nullptr)}};
  report["evaluation"] = nullptr;
  report["headline"] = {{"f_score", nullptr}, {"depth_within_1pct", nullptr}, {"total_wall_s", total_s},
                        {"textured_coverage", nullptr}, {"psnr_db", nullptr}, {"novel_view_psnr_db", nullptr}};
  report["rendering"] = model ? RenderingOf(ctx, options) : json(nullptr);
  report["sfm"] = SfmOf(ctx);
  if (!report["rendering"].is_null()) AddRenderingHeadline(report["rendering"], report["headline"]);
  if (!options.gt.empty()) {
    report["evaluation"] = GroundTruthSection(ctx, options, depth, model);
    const json& e = report["evaluation"];
    if (!e["mesh"].is_null()) {
      report["headline"]["f_score"] = e["mesh"]["headline"]["f_score"];
      report["headline"]["f_score_tolerance_relative"] = e["mesh"]["headline"]["tolerance_relative"];
    }
    if (!e["depth"].is_null() && !e["depth"]["summary"].is_null())
      report["headline"]["depth_within_1pct"] = e["depth"]["summary"]["headline"]["within_1pct"];
  }
  return report;
}

}  // namespace v2m::report
