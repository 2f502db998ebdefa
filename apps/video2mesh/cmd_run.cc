// `video2mesh run`: the resumable pipeline (src/v2m/pipeline, docs/pipeline.md):
// frames (keyframes from images or a video) → sparse (the given poses as a
// COLMAP text model, or without --poses structure from motion of the
// keyframes, src/v2m/sfm) → depth → tessellate (+ fusion) → model
// (texturing) → report (src/v2m/report; scored against --gt when given: the
// SfM model is then aligned to the ground-truth cameras, which gives it
// their frame and scale).
// --holdout K puts every K-th keyframe aside (WORK/frames/holdout, poses in
// WORK/sparse/holdout): the report renders the model from those cameras too
// and scores them as novel views (also `video2mesh eval --model`).
#include "commands.h"

#include "v2m/core/error.h"
#include "v2m/core/interrupt.h"
#include "v2m/core/logging.h"
#include "v2m/io/image_io.h"
#include "v2m/io/pose_source.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/run/reconstruction_stages.h"
#include "v2m/run/run_config.h"
#include "v2m/pipeline/sparse_stage.h"
#include "v2m/pipeline/stage_runner.h"
#include "v2m/report/report_stage.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>

namespace v2m::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct RunCliOptions {
  fs::path images, video, out, config, gt;
  std::string poses, from, until, preset = "default";
  bool force = false;
  int holdout = 0;  // every K-th keyframe held out of the reconstruction; 0 = none
  int render_every = 1;  // the report renders the model from every K-th input camera
  std::optional<double> blur_ratio, min_parallax_px;  // override the config's keyframes section
  std::optional<double> focal_px;                       // overrides sfm.focal_px
  // The SfM model's frame and scale without --gt: poses of some frames, or a
  // known distance between two keyframes' camera centres (FRAME FRAME D).
  std::string align_poses;
  std::vector<std::string> known_distance;
};

const char* ActionName(pipeline::StageAction action) {
  switch (action) {
    case pipeline::StageAction::kRan: return "ran";
    case pipeline::StageAction::kSkipped: return "skipped";
    case pipeline::StageAction::kNotSelected: return "not selected";
  }
  return "?";
}

json RunConfig(const RunCliOptions& o) {
  json config = run::LoadRunConfig(o.preset, o.config);
  if (o.blur_ratio) config["keyframes"]["blur_ratio"] = *o.blur_ratio;
  if (o.min_parallax_px) config["keyframes"]["min_parallax_px"] = *o.min_parallax_px;
  if (o.focal_px) config["sfm"]["focal_px"] = *o.focal_px;
  return config;
}

// The report's headline (report.json "headline"): where it is, and the
// F-score and depth accuracy when ground truth was given.
void PrintReportHeadline(const fs::path& dir) {
  std::ifstream in(dir / "report.json");
  const json headline = json::parse(in, nullptr, false).value("headline", json::object());
  const auto number = [&](const char* key) {
    return headline.contains(key) && headline[key].is_number() ? headline[key].get<double>() : -1.0;
  };
  std::printf("report: %s\n", (dir / "report.html").string().c_str());
  if (number("f_score") >= 0)
    std::printf("ground truth: F-score %.4f at %.2g %% of the scene diagonal\n", number("f_score"),
                100 * number("f_score_tolerance_relative"));
  if (number("depth_within_1pct") >= 0)
    std::printf("ground truth: %.2f %% of the depth within 1 %%\n", 100 * number("depth_within_1pct"));
  // The model rendered from the cameras against the photos (PSNR is null when
  // no pixel was textured: then only the coverage is printed).
  if (number("textured_coverage") >= 0) {
    std::printf("rendering: textured coverage %.2f %% of the scene pixels", 100 * number("textured_coverage"));
    if (number("psnr_db") >= 0) std::printf(", PSNR %.2f dB from the input views", number("psnr_db"));
    if (number("novel_view_psnr_db") >= 0) std::printf(", %.2f dB from the held-out views", number("novel_view_psnr_db"));
    std::printf("\n");
  }
}

// Where the held-out keyframes are, and the command that scores them.
void PrintHoldout(const RunCliOptions& o) {
  const fs::path frames = o.out / "frames" / pipeline::kHoldoutFolder;
  if (o.holdout <= 0 || !fs::is_directory(frames)) return;
  std::size_t n = 0;
  for (const auto& entry : fs::directory_iterator(frames)) n += entry.path().extension() == ".png";
  std::printf("held out: %zu keyframes (every %d-th) in %s, poses in %s\n", n, o.holdout, frames.string().c_str(),
              (o.out / "sparse" / pipeline::kHoldoutFolder).string().c_str());
  if (fs::exists(o.out / "model" / "model.obj"))
    std::printf("the report scores them; alone: video2mesh eval --model %s --images %s --poses colmap:%s\n",
                (o.out / "model" / "model.obj").string().c_str(), frames.string().c_str(),
                (o.out / "sparse" / pipeline::kHoldoutFolder).string().c_str());
}

// A workspace this run created and in which no stage completed holds only
// the manifest of a failure: remove it, so bad input leaves nothing behind.
void RemoveIfNothingCompleted(const fs::path& out) {
  try {
    for (const pipeline::StageRecord& r : pipeline::ReadManifest(out / "manifest.json").stages)
      if (r.status == pipeline::StageStatus::kComplete) return;
  } catch (const Error&) {
  }
  std::error_code ec;
  fs::remove_all(out, ec);
}

// frames, sparse (the poses given, or structure from motion), depth,
// tessellate, model and report.
void AddStages(const RunCliOptions& o, const json& config, pipeline::StageRunner& runner) {
  runner.Add(pipeline::MakeFramesStage({o.images, o.video, {}}, pipeline::KeyframeOptionsFromJson(config["keyframes"]),
                                       o.holdout));
  if (o.poses.empty()) {
    run::SfmScaleSource scale;
    scale.reference = o.gt.empty() ? o.align_poses : "colmap:" + (o.gt / "sparse").string();
    if (!o.known_distance.empty()) scale.known_distance = ParseKnownDistance(o.known_distance, "run");
    runner.Add(run::MakeSfmStage(config["sfm"], scale));
  } else {
    runner.Add(pipeline::MakeSparseStage(io::PoseSource::Parse(o.poses), o.images));
  }
  runner.Add(run::MakeDepthStage(config["depth"]));
  runner.Add(run::MakeTessellateStage(config["tessellate"], config["depth"]));
  runner.Add(run::MakeModelStage(config["texture"]));
  report::ReportOptions report;
  report.gt = o.gt;
  report.rendering_every = o.render_every;
  runner.Add(report::MakeReportStage(report));
}

void Run(const RunCliOptions& o) {
  if (o.images.empty() == o.video.empty()) throw InvalidArgument("run: give exactly one of --images and --video");
  if (!o.video.empty() && !o.poses.empty() && io::PoseSource::Parse(o.poses).kind != io::PoseSource::Kind::kColmap)
    throw InvalidArgument("run: with --video the poses must be a COLMAP model (colmap:DIR, images paired with the "
                          "decoded frames by frame number); par: and projmatrix: need the image files: extract "
                          "the frames and give --images");
  const bool scaled = !o.align_poses.empty() || !o.known_distance.empty();
  if (scaled && !o.poses.empty())
    throw InvalidArgument("run: --align-poses and --known-distance scale the structure from motion; with --poses "
                          "there is none");
  if (scaled && !o.gt.empty())
    throw InvalidArgument("run: with --gt the model is aligned to the ground truth's cameras; --align-poses and "
                          "--known-distance are for runs without it");
  if (!o.align_poses.empty() && !o.known_distance.empty())
    throw InvalidArgument("run: give one of --align-poses and --known-distance");
  if (o.focal_px && !o.poses.empty())
    throw InvalidArgument("run: --focal is the guess structure from motion starts from; with --poses the cameras "
                          "are given");
  if (o.holdout > 0 && o.poses.empty())
    throw InvalidArgument("run: --holdout needs --poses (held-out keyframes need poses to be scored)");
  const json config = RunConfig(o);
  // Fail fast: poses that do not load or do not match the frames are
  // reported before any stage runs (the sparse stage loads them again).
  if (!o.images.empty()) io::ListImages(o.images);  // Error naming the folder when it holds no image
  if (!o.poses.empty()) io::LoadPoses(io::PoseSource::Parse(o.poses), o.images);
  if (!o.align_poses.empty()) io::LoadPoses(io::PoseSource::Parse(o.align_poses), {});
  json inputs = o.images.empty() ? json{{"video", fs::absolute(o.video).string()}}
                                 : json{{"images", fs::absolute(o.images).string()}};
  if (!o.poses.empty()) inputs["poses"] = o.poses;
  const bool existed = fs::exists(o.out);
  json run_options = {{"preset", o.preset}, {"config", config}};
  if (o.holdout > 0) run_options["holdout_every"] = o.holdout;
  pipeline::StageRunner runner(pipeline::Workspace::Open(o.out), inputs, run_options);
  InstallInterruptHandler();
  std::vector<pipeline::StageOutcome> outcomes;
  try {
    AddStages(o, config, runner);  // may refuse options (e.g. a --gt that is not a folder)
    outcomes = runner.Run({o.from, o.until, o.force});
  } catch (...) {
    if (!existed) RemoveIfNothingCompleted(o.out);
    throw;
  }
  for (const auto& outcome : outcomes) {
    std::printf("%-10s %-12s %s\n", outcome.name.c_str(), ActionName(outcome.action), outcome.reason.c_str());
  }
  std::printf("workspace: %s (manifest.json)\n", o.out.string().c_str());
  if (fs::exists(o.out / "model" / "model.glb"))
    std::printf("model: %s (also model.obj, model.ply)\n", (o.out / "model" / "model.glb").string().c_str());
  if (fs::exists(o.out / "report" / "report.json")) PrintReportHeadline(o.out / "report");
  PrintHoldout(o);
}

}  // namespace

Command RegisterRun(CLI::App& app) {
  auto o = std::make_shared<RunCliOptions>();
  app.add_option("--images", o->images, "Folder of frames");
  app.add_option("--video", o->video, "Video file (keyframes are selected from it)");
  app.add_option("--poses", o->poses,
                 "Pose source: colmap:DIR, par:FILE or projmatrix:DIR (with --video: colmap:DIR, its images "
                 "paired with the decoded frames by the number in their names, from 0); without it, structure "
                 "from motion finds the cameras");
  app.add_option("--out", o->out, "Workspace folder (created; reruns resume)")->required();
  app.add_option("--preset", o->preset, "Option preset: fast, default or quality")->capture_default_str();
  app.add_option("--config", o->config, "JSON file overriding preset fields, by section (docs/pipeline.md)");
  app.add_option("--gt", o->gt,
                 "Ground truth (a `video2mesh synth` dataset): the report scores depth and model; without --poses "
                 "the SfM model is aligned to its cameras first");
  app.add_option("--from", o->from, "Rerun from this stage (frames, sparse, depth, tessellate, model, report)");
  app.add_option("--until", o->until, "Stop after this stage");
  app.add_option("--holdout", o->holdout,
                 "Leave every K-th keyframe out of the reconstruction (WORK/frames/holdout, poses in "
                 "WORK/sparse/holdout), for scoring novel views with `video2mesh eval --model`; 0 = none")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--render-every", o->render_every,
                 "The report renders the model from every K-th input camera (and every held-out one) against "
                 "its photo; 1 = all")
      ->capture_default_str()->check(CLI::Range(1, 1000000));
  app.add_option("--focal", o->focal_px,
                 "Focal length guess in pixels that self-calibration starts from (sfm.focal_px; without --poses)")
      ->check(CLI::PositiveNumber);
  app.add_option("--align-poses", o->align_poses,
                 "Poses known for some keyframes (at least 3, e.g. from a survey; a COLMAP model colmap:DIR, its "
                 "images paired by file stem or frame number): the structure from motion is moved onto them, "
                 "taking their frame and scale (without --poses and --gt)");
  app.add_option("--known-distance", o->known_distance,
                 "FRAME FRAME DISTANCE: the camera centres of two keyframes (file name, stem or frame number) are "
                 "DISTANCE apart: the structure from motion takes that scale (without --poses and --gt)")
      ->expected(3);
  app.add_flag("--force", o->force, "Reuse a workspace that holds another run's inputs");
  app.add_option("--blur-ratio", o->blur_ratio,
                 "Drop frames whose sharpness is below this fraction of the median (keyframes.blur_ratio)");
  app.add_option("--min-parallax", o->min_parallax_px,
                 "Drop frames that moved less than this many pixels since the last keyframe "
                 "(keyframes.min_parallax_px)");
  return [o] { Run(*o); };
}

}  // namespace v2m::cli
