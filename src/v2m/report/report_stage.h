// The report stage of `video2mesh run`: WORK/report/ with
//
//   report.json   every figure: the run's inputs and options, per stage its
//                 status, time, peak memory and summary (depth/depth.json,
//                 tessellate/summary.json, model/texture.json, verbatim), and
//                 with ground truth the depth and mesh metrics (depth_evaluation.h,
//                 mesh_evaluation.h)
//   report.html   the same for people, self-contained and offline (report_html.h)
//   viewer.js     the bundled three.js viewer (viewer_bundle.h), when it was built
//   model.js      model/model.glb as base64 for the viewer (no fetch() from file://)
//   depth_<stem>.png, error_<stem>.png   depth thumbnails, error heat maps
//   rendering/<stem>.jpg   the textured model rendered from a camera against
//                 its photo: photo | rendering | error (rendering_report.h)
//
// docs/report.md describes the content and how the viewer is bundled.
#pragma once

#include "v2m/pipeline/stage_runner.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace v2m::report {

struct ReportOptions {
  std::filesystem::path gt;  // synth dataset dir; empty = none
  int depth_labels = 128;    // S for N_B (per frame over its ground-truth depth range)
  std::vector<double> mesh_tolerances = {0.002, 0.005};  // × the scene diagonal
  double headline_tolerance = 0.005;  // the F-score in the report's headline; one of mesh_tolerances
  // Depth previews and heat maps wider than this are scaled down. The grid
  // shows them small, the lightbox one pair at a time at about half the
  // page's width each: 480 px is near that, and keeps the pictures lighter
  // (the noisy heat maps compress poorly: ~320 KB each at 480 px, ~450 KB at 640).
  int thumbnail_width = 480;
  // The rendering section renders every k-th input view (and every held-out
  // one). 1 = all: 60 frames of 640×480 take ~N s on 2 cores (docs/report.md).
  int rendering_every = 1;

  // InvalidArgument naming the field: labels < 1, a tolerance ≤ 0, a headline
  // tolerance not in the list, a thumbnail width < 16, rendering_every < 1, a
  // gt that is not a folder.
  void Check() const;
};

nlohmann::json ToJson(const ReportOptions& options);

// The stages whose outputs the report reports, in pipeline order (a missing
// one is listed under "stages_missing").
const std::vector<std::string>& ReportedStages();
// The stages the rendering section also reads: the photos and their cameras.
const std::vector<std::string>& RenderingInputStages();

// Stage "report", reading {"frames", "sparse", "depth", "tessellate", "model"}
// (the stages of a run with poses); input_paths = {gt} when given, so that a
// changed ground truth reruns it.
pipeline::Stage MakeReportStage(const ReportOptions& options);
// The same reading only those of ReportedStages() that are in `present_stages`
// (the runner refuses `reads` naming a stage it does not have), and the
// RenderingInputStages() when they and "model" are present: a run without
// texturing gets a report without the model's section, viewer and rendering.
pipeline::Stage MakeReportStage(const ReportOptions& options, const std::vector<std::string>& present_stages);

// Writes the report into ctx.output_dir. A reported stage that is absent from
// the manifest, or not complete, is listed under "stages_missing" and its
// sections are left out; the ground truth's sections need the depth stage
// (depth metrics) or the model stage (mesh metrics). The rendering section
// needs the model stage's model.obj and the frames and sparse stages.
void WriteReport(const pipeline::StageContext& ctx, const ReportOptions& options);

}  // namespace v2m::report
