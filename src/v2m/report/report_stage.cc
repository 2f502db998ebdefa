#include "v2m/report/report_stage.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/pose.h"
#include "v2m/io/colmap.h"
#include "v2m/io/read_file.h"
#include "v2m/pipeline/hash.h"
#include "v2m/report/base64.h"
#include "v2m/report/report_content.h"
#include "v2m/report/report_html.h"
#include "v2m/report/viewer_bundle.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace v2m::report {

namespace fs = std::filesystem;
using nlohmann::json;

void ReportOptions::Check() const {
  if (depth_labels < 1) throw InvalidArgument("report: depth_labels must be at least 1");
  if (mesh_tolerances.empty()) throw InvalidArgument("report: mesh_tolerances is empty");
  for (double t : mesh_tolerances)
    if (!(t > 0) || !std::isfinite(t)) throw InvalidArgument("report: mesh_tolerances must be positive and finite");
  if (std::find(mesh_tolerances.begin(), mesh_tolerances.end(), headline_tolerance) == mesh_tolerances.end())
    throw InvalidArgument("report: headline_tolerance must be one of mesh_tolerances");
  if (thumbnail_width < 16) throw InvalidArgument("report: thumbnail_width must be at least 16");
  if (rendering_every < 1) throw InvalidArgument("report: rendering_every must be at least 1");
  if (!gt.empty() && !fs::is_directory(gt)) throw IoError(gt.string() + ": not a ground-truth dataset folder");
}

json ToJson(const ReportOptions& o) {
  return {{"gt", o.gt.empty() ? json(nullptr) : json(fs::absolute(o.gt).lexically_normal().string())},
          {"depth_labels", o.depth_labels},
          {"mesh_tolerances", o.mesh_tolerances},
          {"headline_tolerance", o.headline_tolerance},
          {"thumbnail_width", o.thumbnail_width},
          {"rendering_every", o.rendering_every}};
}

const std::vector<std::string>& ReportedStages() {
  static const std::vector<std::string> stages = {"depth", "tessellate", "model"};
  return stages;
}

const std::vector<std::string>& RenderingInputStages() {
  static const std::vector<std::string> stages = {"frames", "sparse"};
  return stages;
}

pipeline::Stage MakeReportStage(const ReportOptions& options) {
  return MakeReportStage(options, {"frames", "sparse", "depth", "tessellate", "model"});
}

pipeline::Stage MakeReportStage(const ReportOptions& options, const std::vector<std::string>& present_stages) {
  options.Check();
  pipeline::Stage stage;
  stage.name = "report";
  const auto present = [&](const std::string& name) {
    return std::find(present_stages.begin(), present_stages.end(), name) != present_stages.end();
  };
  // In pipeline order (frames and sparse come first): the runner hashes the
  // outputs of the stages read, so new photos or poses rerun the rendering.
  if (present("model"))
    for (const std::string& name : RenderingInputStages())
      if (present(name)) stage.reads.push_back(name);
  for (const std::string& name : ReportedStages())
    if (present(name)) stage.reads.push_back(name);
  if (!options.gt.empty()) stage.input_paths.push_back(options.gt);
  stage.options = ToJson(options);
  // The viewer is part of the output: a binary built with another bundle
  // (other pinned versions, or another viewer.js) reruns the report.
  stage.options["viewer"] = std::string(ViewerBuildNote());
  stage.options["viewer_hash"] = pipeline::HashToHex(pipeline::HashBytes(ViewerBundle()));
  // The same for the page: a binary that lays report.html out differently
  // rewrites the report of an existing workspace (bump with the layout).
  stage.options["page_layout"] = kPageLayoutVersion;
  stage.run = [options](const pipeline::StageContext& ctx) { WriteReport(ctx, options); };
  return stage;
}

namespace {

void WriteText(const fs::path& path, const std::string& text) {
  WriteFileAtomically(path, [&](std::ostream& out) { out << text; }, true);
}

// How the cameras saw the scene, for the viewer's first view: their mean
// image "up" (−y) axis in the world — guessing up from the model's box alone
// lays an upright object on its side — and the centre of the first camera
// (by image name), so the model first appears as it was photographed, its
// textured side towards the viewer. Nothing without poses in the workspace.
struct CameraHints {
  std::optional<Vec3d> up, eye;
};

CameraHints HintsFromCameras(const fs::path& sparse) {
  CameraHints hints;
  if (!fs::exists(sparse / "images.txt")) return hints;
  Vec3d sum = Vec3d::Zero();
  std::string first_name;
  for (const auto& [id, image] : io::ReadColmapModel(sparse).images) {
    const Pose pose = Pose::FromQuaternion(image.qvec, image.tvec);
    sum -= pose.R.row(1).transpose();
    if (first_name.empty() || image.name < first_name) first_name = image.name, hints.eye = pose.Center();
  }
  if (sum.norm() > 0) hints.up = sum.normalized();
  return hints;
}

std::string JsVector(const Vec3d& v) { return fmt::format("[{:.9g}, {:.9g}, {:.9g}]", v.x(), v.y(), v.z()); }

// model.js: the .glb as a base64 string in a global, which viewer.js parses
// (a page from file:// may not fetch() the file itself), and the camera hints.
void WriteModelScript(const fs::path& glb, const CameraHints& hints, const fs::path& out) {
  const std::string bytes = io::ReadWholeFile(glb, "model");
  WriteFileAtomically(out, [&](std::ostream& stream) {
    stream << "// " << glb.filename().string() << " (" << bytes.size() << " bytes) for viewer.js\n"
           << "window.V2M_MODEL_GLB_BASE64 = \"" << Base64Encode(bytes) << "\";\n";
    if (hints.up) stream << "window.V2M_MODEL_UP = " << JsVector(*hints.up) << ";\n";
    if (hints.eye) stream << "window.V2M_MODEL_EYE = " << JsVector(*hints.eye) << ";\n";
  }, true);
}

}  // namespace

void WriteReport(const pipeline::StageContext& ctx, const ReportOptions& options) {
  options.Check();
  const json report = BuildReportJson(ctx, options);
  if (!report["viewer"]["script"].is_null()) {
    WriteText(ctx.output_dir / "viewer.js", std::string(ViewerBundle()));
    WriteModelScript(ctx.workspace.root() / report["model"]["glb"].get<std::string>(),
                     HintsFromCameras(ctx.workspace.folder("sparse")), ctx.output_dir / "model.js");
  } else if (!report["model"].is_null()) {
    V2M_LOG_WARN("report: no 3D viewer in the report ({})", report["viewer"]["note"].get<std::string>());
  }
  WriteText(ctx.output_dir / "report.json", report.dump(2) + "\n");
  WriteText(ctx.output_dir / "report.html", RenderReportHtml(report));
  const json& headline = report["headline"];
  const auto figure = [&](const char* key, const char* format, double scale) {
    return headline[key].is_number() ? fmt::format(fmt::runtime(format), scale * headline[key].get<double>()) : "n/a";
  };
  V2M_LOG_INFO("report: {} (F-score {}, textured coverage {}, PSNR {} / novel views {}, stages {:.1f} s)",
               (ctx.workspace.folder("report") / "report.html").string(), figure("f_score", "{:.4f}", 1),
               figure("textured_coverage", "{:.2f} %", 100), figure("psnr_db", "{:.2f} dB", 1),
               figure("novel_view_psnr_db", "{:.2f} dB", 1), headline["total_wall_s"].get<double>());
}

}  // namespace v2m::report
