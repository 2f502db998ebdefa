// `video2mesh eval`: a reconstruction against ground truth — depth maps,
// a mesh or point cloud, camera poses (against a dataset folder written by
// `video2mesh synth`, or any folder with the same layout), or a disparity
// map against a Middlebury ground truth; or, with --model, a textured model
// rendered from posed photos and compared with them (texture/
// render_evaluation.h; --poses then gives the cameras, and --gt only the
// ground-truth depth that says which pixels see the scene). Prints a table,
// writes every figure with --json.
#include "commands.h"
#include "eval_pose_sources.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/progress.h"
#include "v2m/eval/depth_aggregate.h"
#include "v2m/eval/depth_metrics.h"
#include "v2m/eval/disparity_metrics.h"
#include "v2m/eval/error_image.h"
#include "v2m/eval/ground_truth_dataset.h"
#include "v2m/eval/pose_alignment.h"
#include "v2m/eval/scene_mask.h"
#include "v2m/eval/surface_metrics.h"
#include "v2m/io/colmap.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"
#include "v2m/io/obj.h"
#include "v2m/io/ply.h"
#include "v2m/io/pose_source.h"
#include "v2m/texture/render_evaluation.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace v2m::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct EvalOptions {
  std::string gt, depth, mesh, points, poses, json_path, error_images;
  std::string reference_poses;  // --poses scored against this pose source (eval_pose_sources.h)
  int labels = 128;
  std::vector<double> tolerances = {0.002, 0.005};  // × the scene diagonal
  bool absolute_tolerances = false;
  std::string disparity, gt_disparity;
  double gt_scale = 1;
  int border = 0;
  std::string model, images, gt_depth, comparisons;  // --model: render evaluation
  std::string scene_masks;  // --model: folder of <stem>.png, non-zero = scene pixel
  int holdout = 0;
};

void PrintRow(const std::string& name, const std::string& value) {
  std::printf("  %-34s %s\n", name.c_str(), value.c_str());
}
std::string Percent(double fraction) { return fmt::format("{:.3f} %", 100 * fraction); }

// ------------------------------------------------------------------ depth

json EvaluateDepthMaps(const EvalOptions& o, const fs::path& gt) {
  std::vector<fs::path> truths;
  for (const auto& entry : fs::directory_iterator(gt / "depth"))
    if (entry.path().string().ends_with(".depth.bin")) truths.push_back(entry.path());
  if (truths.empty()) throw IoError((gt / "depth").string() + ": no ground-truth <stem>.depth.bin");
  std::sort(truths.begin(), truths.end(), [](const fs::path& a, const fs::path& b) { return io::NaturalLess(a.string(), b.string()); });
  eval::DepthAggregate aggregate;
  std::int64_t missing_frames = 0;
  json frames = json::array();
  Progress progress("eval depth", static_cast<std::int64_t>(truths.size()));
  for (const fs::path& truth_path : truths) {
    const std::string stem = truth_path.filename().string().substr(0, truth_path.filename().string().size() - 10);
    const DepthMap truth = io::ReadDepthMap(truth_path);
    const fs::path estimate_path = io::FindDepthMap(o.depth, stem);
    DepthMap estimate(truth.width(), truth.height());
    if (estimate_path.empty()) ++missing_frames;
    else estimate = io::ReadDepthMap(estimate_path);
    eval::DepthEvalOptions options;
    options.labels = eval::LabelsOver(truth, o.labels);
    const auto regions = eval::WeakTextureRegion(gt, stem, truth);
    const eval::DepthEvaluation e = eval::EvaluateDepth(estimate, truth, options, regions);
    json frame = eval::ToJson(e);
    frame["frame"] = stem;
    frame["estimate"] = estimate_path.empty() ? json(nullptr) : json(estimate_path.string());
    frames.push_back(frame);
    if (!o.error_images.empty())
      io::WriteImage(fs::path(o.error_images) / (stem + ".error.png"), eval::DepthErrorImage(estimate, truth));
    aggregate.Add(estimate, truth, e, regions);
    progress.Advance();
  }
  progress.Finish();
  if (missing_frames) V2M_LOG_WARN("{} of {} frames have no estimate in {} (counted as missing)", missing_frames, truths.size(), o.depth);
  eval::DepthEvaluation total;
  const json summary = aggregate.Summary(o.labels, &total);
  std::printf("depth maps (%zu frames, %s vs %s)\n", truths.size(), o.depth.c_str(), (gt / "depth").string().c_str());
  PrintRow("density (valid / ground truth)", Percent(total.all.density));
  PrintRow("relative error median / mean", fmt::format("{:.4g} / {:.4g}", total.all.relative_error.median, total.all.relative_error.mean));
  PrintRow("relative error RMSE", fmt::format("{:.4g}", total.all.relative_error.rms));
  for (const auto& w : total.all.within) PrintRow(fmt::format("within {:g} % (of ground truth)", 100 * w.tolerance), Percent(w.of_truth));
  PrintRow(fmt::format("N_B, label error > 1 ({} labels)", o.labels), fmt::format("{:.2f} ‰ ({:.2f} ‰ with 3x3 tolerance)",
           summary["label_metrics"]["bad_permille"].get<double>(), summary["label_metrics"]["bad_tolerant_permille"].get<double>()));
  for (const auto& [name, stats] : total.regions) {
    PrintRow(name + ": density", Percent(stats.density));
    for (const auto& w : stats.within) PrintRow(fmt::format("{}: within {:g} %", name, 100 * w.tolerance), Percent(w.of_truth));
  }
  return {{"summary", summary}, {"frames", frames}};
}

// ---------------------------------------------------------------- surface

json EvaluateShape(const EvalOptions& o, const fs::path& gt) {
  const eval::SurfaceTruth truth = eval::LoadSurfaceTruth(gt);
  const double diagonal = truth.scene_diagonal;
  eval::SurfaceEvalOptions options;
  options.tolerances.clear();
  for (double t : o.tolerances) options.tolerances.push_back(o.absolute_tolerances ? t : t * diagonal);
  const std::string source = o.mesh.empty() ? o.points : o.mesh;
  TriangleMesh mesh;
  PointCloud cloud;
  if (!o.mesh.empty()) mesh = io::ReadPly(o.mesh);
  else cloud = io::ReadPlyPointCloud(o.points);
  const eval::ShapeView recon = o.mesh.empty() ? eval::ShapeView::Points(cloud) : eval::ShapeView::Mesh(mesh);
  const eval::SurfaceEvaluation e = eval::EvaluateSurface(recon, truth.Target(), truth.Measured(), options);
  std::printf("surface (%s vs %s, scene diagonal %.4g)\n", source.c_str(), truth.mesh_path.string().c_str(), diagonal);
  PrintRow("accuracy mean / median / p90", fmt::format("{:.4g} / {:.4g} / {:.4g}", e.accuracy.distances.mean, e.accuracy.distances.median, e.accuracy.distances.p90));
  PrintRow("completeness mean / median / p90", fmt::format("{:.4g} / {:.4g} / {:.4g}", e.completeness.distances.mean, e.completeness.distances.median, e.completeness.distances.p90));
  PrintRow("Hausdorff d1 / d2", fmt::format("{:.4g} / {:.4g}", e.accuracy.distances.max, e.completeness.distances.max));
  for (std::size_t i = 0; i < e.scores.size(); ++i) {
    const auto& s = e.scores[i];
    PrintRow(fmt::format("tau = {:.4g} ({:g}{})", s.tolerance, o.tolerances[i] * (o.absolute_tolerances ? 1 : 100), o.absolute_tolerances ? "" : " % of diagonal"),
             fmt::format("P {:.4f}  R {:.4f}  F {:.4f}", s.precision, s.recall, s.f_score));
  }
  json j = eval::ToJson(e);
  j["reconstruction"] = source;
  j["completeness_from"] = truth.CompletenessFrom().string();
  j["scene_diagonal"] = diagonal;
  return j;
}

// ------------------------------------------------------------------ poses

json EvaluatePoseSource(const EvalOptions& o, const fs::path& gt) {
  const SparseModel truth = io::ReadColmapModel(gt / "sparse");
  const SparseModel estimate = io::LoadPoses(io::PoseSource::Parse(o.poses), fs::exists(gt / "images") ? gt / "images" : fs::path());
  std::map<std::string, Pose> by_name;
  for (const auto& [id, image] : estimate.images) by_name[image.name] = image.pose();
  std::vector<Pose> est, tru;
  std::vector<std::uint8_t> estimated;
  for (const auto& [id, image] : truth.images) {
    auto it = by_name.find(image.name);
    tru.push_back(image.pose());
    est.push_back(it == by_name.end() ? Pose() : it->second);
    estimated.push_back(it != by_name.end());
  }
  eval::PoseEvalOptions options;
  options.estimated = estimated;
  const eval::PoseEvaluation e = eval::EvaluatePoses(est, tru, options);
  std::printf("poses (%s vs %s)\n", o.poses.c_str(), (gt / "sparse").string().c_str());
  PrintRow("frames estimated", fmt::format("{} of {}", e.estimated_frames, e.frames));
  PrintRow("rotation error mean / max (deg)", fmt::format("{:.4g} / {:.4g}", e.rotation_deg.mean, e.rotation_deg.max));
  PrintRow("centre error RMSE / max", fmt::format("{:.4g} / {:.4g}", e.centre.rms, e.centre.max));
  PrintRow("centre error max (% trajectory)", fmt::format("{:.4g} %", e.centre_percent.max));
  return eval::ToJson(e);
}

// -------------------------------------------------------------- disparity

json EvaluateDisparityMap(const EvalOptions& o) {
  const cv::Mat estimate = io::ReadFloatImage(o.disparity);
  const cv::Mat truth = io::ReadImage(o.gt_disparity, cv::IMREAD_UNCHANGED);
  eval::DisparityEvalOptions options;
  options.truth_scale = o.gt_scale;
  options.border = o.border;
  const eval::DisparityEvaluation e = eval::EvaluateDisparity(estimate, truth, options);
  std::printf("disparity (%s vs %s, ground truth ×%g)\n", o.disparity.c_str(), o.gt_disparity.c_str(), o.gt_scale);
  PrintRow("density", Percent(e.density));
  for (const auto& r : e.rates)
    PrintRow(fmt::format("bad > {:g} px (all / valid only)", r.threshold), fmt::format("{} / {}", Percent(r.bad_all), Percent(r.bad_valid)));
  if (!o.error_images.empty())
    io::WriteImage(o.error_images, eval::DisparityErrorImage(eval::DisparityToFloat(estimate, 1, true),
                                                             eval::DisparityToFloat(truth, o.gt_scale, true)));
  return eval::ToJson(e);
}

// ------------------------------------------------------ model by rendering

// Which frames are held out: index i in natural name order with i % K == K − 1
// (the rule of `run --holdout K`).
std::vector<bool> HeldOut(std::size_t frames, int every) {
  std::vector<bool> held(frames, false);
  for (std::size_t i = 0; every > 0 && i < frames; ++i) held[i] = i % static_cast<std::size_t>(every) == static_cast<std::size_t>(every - 1);
  return held;
}

json ToJson(const texture::RenderSums& s) {
  const texture::RenderScores r = texture::ScoresOf(s);
  // NaN (no pixel) and +inf (identical) become null in JSON.
  return {{"frames", s.frames},
          {"frames_without_depth", s.frames_without_depth},
          {"pixels", s.pixels},
          {"scene_pixels", s.scene_pixels},
          {"hit_pixels", s.hit_pixels},
          {"textured_pixels", s.textured_pixels},
          {"ssim_pixels", s.ssim_pixels},
          {"coverage", r.coverage},
          {"textured_coverage", r.textured_coverage},
          {"psnr_db", r.psnr_db},
          {"psnr_all_db", r.psnr_all_db},
          {"ssim", r.ssim}};
}

void PrintRenderRow(const char* name, const texture::RenderSums& s) {
  const texture::RenderScores r = texture::ScoresOf(s);
  std::printf("  %-10s %6zu %9.2f %% %9.2f %% %9.2f %11.2f %8.4f\n", name, s.frames, 100 * r.coverage,
              100 * r.textured_coverage, r.psnr_db, r.psnr_all_db, r.ssim);
}

fs::path RenderDepthFolder(const EvalOptions& o) {
  const int given = !o.gt.empty() + !o.gt_depth.empty() + !o.scene_masks.empty();
  if (given > 1) throw InvalidArgument("eval --model: give one of --gt, --gt-depth and --scene-masks");
  if (!o.scene_masks.empty()) return {};
  if (!o.gt.empty() && !fs::is_directory(o.gt)) throw IoError(o.gt + ": not a dataset folder");
  if (!o.gt.empty()) return fs::path(o.gt) / "depth";
  return o.gt_depth;
}

// Writes OUTDIR/<stem>.compare.jpg per frame (photo | rendering | error).
texture::ComparisonSink ComparisonWriter(const std::string& dir, json& frames_json) {
  if (dir.empty()) return {};
  return [dir, &frames_json](const texture::TextureView& v, const cv::Mat& picture) {
    const fs::path path = fs::path(dir) / (fs::path(v.name).stem().string() + ".compare.jpg");
    io::WriteImage(path, picture);
    frames_json[v.name] = path.string();
  };
}

json RenderFramesJson(const texture::RenderEvaluation& e, const std::vector<bool>& held, const json& pictures,
                      const std::string& scene_masks) {
  json frames = json::array();
  for (std::size_t i = 0; i < e.frames.size(); ++i) {
    const texture::FrameRenderEvaluation& f = e.frames[i];
    json j = ToJson(f.sums);
    j.erase("frames");
    j.erase("frames_without_depth");
    j["name"] = f.name;
    j["held_out"] = static_cast<bool>(held[i]);
    j["scene"] = !scene_masks.empty()   ? "scene mask"
                 : f.scene_from_depth ? "ground-truth depth > 0"
                                      : "every pixel";
    if (pictures.contains(f.name)) j["comparison"] = pictures[f.name];
    frames.push_back(j);
  }
  return frames;
}

json EvaluateRendering(const EvalOptions& o) {
  if (o.images.empty() || o.poses.empty()) throw InvalidArgument("eval --model needs --images DIR and --poses SRC");
  if (!o.depth.empty() || !o.mesh.empty() || !o.points.empty() || !o.disparity.empty())
    throw InvalidArgument("eval --model renders the model; evaluate --depth, --mesh, --points or --disparity in a separate call");
  const fs::path depth_dir = RenderDepthFolder(o);
  const io::TexturedObj model = io::ReadTexturedObj(o.model);
  std::vector<texture::TextureView> views = texture::LoadViews(o.images, o.poses, depth_dir);
  // A scene mask enters as the depth map the evaluation reads its scene
  // pixels from (depth > 0).
  if (!o.scene_masks.empty())
    for (texture::TextureView& v : views)
      v.depth = eval::SceneDepthOf(eval::ReadSceneMask(o.scene_masks, v.name, v.camera.intrinsics.width,
                                                       v.camera.intrinsics.height));
  std::stable_sort(views.begin(), views.end(), [](const auto& a, const auto& b) { return io::NaturalLess(a.name, b.name); });
  const std::vector<bool> held = HeldOut(views.size(), o.holdout);
  json pictures = json::object();
  const texture::RenderEvalOptions options;
  const texture::RenderEvaluation e =
      texture::EvaluateByRendering(model.mesh, model.pages, views, options, ComparisonWriter(o.comparisons, pictures));
  const texture::RenderSums all = texture::PoolFrames(e);
  const std::string scene = !o.scene_masks.empty()         ? "scene masks of " + o.scene_masks
                            : all.frames_without_depth == 0 ? "ground-truth depth > 0"
                            : all.frames_without_depth == all.frames ? "every pixel (no ground-truth depth)"
                            : fmt::format("ground-truth depth > 0; every pixel in {} frames without depth", all.frames_without_depth);
  std::printf("model by rendering (%s from %zu cameras of %s; scene pixels: %s)\n", o.model.c_str(), views.size(), o.poses.c_str(), scene.c_str());
  std::printf("  %-10s %6s %11s %11s %9s %11s %8s\n", "views", "frames", "coverage", "textured", "PSNR dB", "PSNR all dB", "SSIM");
  PrintRenderRow("all", all);
  json j = {{"model", o.model}, {"images", o.images}, {"poses", o.poses}, {"scene_pixels", scene},
            {"depth", depth_dir.string()}, {"scene_masks", o.scene_masks}, {"holdout_every", o.holdout},
            {"ssim", {{"grey", "0.299 R + 0.587 G + 0.114 B"}, {"window", options.ssim_window}, {"sigma", options.ssim_sigma},
                      {"region", "windows inside the image"}}},
            {"overall", ToJson(all)}};
  if (o.holdout > 0) {
    std::vector<bool> input(held.size());
    for (std::size_t i = 0; i < held.size(); ++i) input[i] = !held[i];
    const texture::RenderSums in = texture::PoolFrames(e, input), out = texture::PoolFrames(e, held);
    PrintRenderRow("input", in);
    PrintRenderRow("held out", out);
    j["input_views"] = ToJson(in);
    j["held_out_views"] = ToJson(out);
  }
  if (!o.comparisons.empty()) std::printf("  comparisons (photo | rendering | error): %s\n", o.comparisons.c_str());
  j["frames"] = RenderFramesJson(e, held, pictures, o.scene_masks);
  return j;
}

void Run(const EvalOptions& o) {
  json result;
  if (!o.reference_poses.empty()) {
    if (o.poses.empty()) throw InvalidArgument("eval --reference-poses needs --poses (the poses to score)");
    result["poses"] = EvaluatePoseSources(o.poses, o.reference_poses, o.images);
  } else if (!o.model.empty()) {
    result["render"] = EvaluateRendering(o);
  } else if (!o.disparity.empty()) {
    if (o.gt_disparity.empty()) throw InvalidArgument("eval --disparity needs --gt-disparity");
    result["disparity"] = EvaluateDisparityMap(o);
  } else {
    if (o.gt.empty()) throw InvalidArgument("eval needs --gt DATASET (or --disparity with --gt-disparity)");
    const fs::path gt(o.gt);
    if (!fs::is_directory(gt)) throw IoError(gt.string() + ": not a dataset folder");
    if (o.depth.empty() && o.mesh.empty() && o.points.empty() && o.poses.empty())
      throw InvalidArgument("eval: nothing to evaluate — give --depth, --mesh, --points and/or --poses");
    if (!o.mesh.empty() && !o.points.empty()) throw InvalidArgument("eval: give --mesh or --points, not both");
    if (!o.depth.empty()) result["depth"] = EvaluateDepthMaps(o, gt);
    if (!o.mesh.empty() || !o.points.empty()) result["surface"] = EvaluateShape(o, gt);
    if (!o.poses.empty()) result["poses"] = EvaluatePoseSource(o, gt);
  }
  if (!o.json_path.empty())
    WriteFileAtomically(o.json_path, [&](std::ostream& out) { out << result.dump(2) << "\n"; }, false);
}

}  // namespace

Command RegisterEval(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  app.add_option("--gt", o->gt, "Ground-truth dataset folder (depth/, gt/mesh.ply, sparse/, as `synth` writes)");
  app.add_option("--depth", o->depth, "Folder of estimated <stem>.depth.bin (or .pfm) depth maps");
  app.add_option("--labels", o->labels, "Depth labels S for N_B (per frame over the ground-truth depth range)")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--mesh", o->mesh, "Reconstructed mesh (PLY)");
  app.add_option("--points", o->points, "Reconstructed point cloud (PLY)");
  app.add_option("--tolerances", o->tolerances, "Tolerances tau as fractions of the scene diagonal")
      ->capture_default_str()->delimiter(',');
  app.add_flag("--absolute", o->absolute_tolerances, "Tolerances are in scene units");
  app.add_option("--poses", o->poses,
                 "Estimated poses (colmap:DIR, par:FILE, projmatrix:DIR); with --model, the cameras to render from");
  app.add_option("--reference-poses", o->reference_poses,
                 "Score --poses against these poses (colmap:DIR, par:FILE, projmatrix:DIR) instead of a --gt dataset: "
                 "registered frames, errors after a similarity, focal length, reprojection error");
  app.add_option("--disparity", o->disparity, "Estimated disparity map (PFM, 0 = none)");
  app.add_option("--gt-disparity", o->gt_disparity, "Middlebury ground-truth disparity (PNG/PGM/PFM)");
  app.add_option("--gt-scale", o->gt_scale, "Stored value per pixel of disparity (2003 quarter size: 4; 2006 half: 2)")
      ->capture_default_str();
  app.add_option("--border", o->border, "Ignore this many pixels at the image border")->capture_default_str();
  app.add_option("--json", o->json_path, "Write every figure to this JSON file");
  app.add_option("--model", o->model,
                 "Textured model (OBJ + MTL + pages) to render from the cameras of --poses and compare with --images");
  app.add_option("--images", o->images,
                 "With --model: folder of the photos the poses name; with --reference-poses: the folder the pose "
                 "sources' images are in (default for par: the file's folder)");
  app.add_option("--gt-depth", o->gt_depth,
                 "With --model: folder of ground-truth <stem>.depth.bin; depth > 0 marks the pixels that see the scene "
                 "(--gt DATASET uses DATASET/depth)");
  app.add_option("--scene-masks", o->scene_masks,
                 "With --model: folder of 8-bit <stem>.png masks, non-zero = the pixel sees the scene (for scenes "
                 "without ground-truth depth, e.g. an object on a black background; instead of --gt / --gt-depth)");
  app.add_option("--holdout", o->holdout,
                 "With --model: score frame i (natural order) with i % K == K-1 as held out, as `run --holdout K`")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--comparisons", o->comparisons, "With --model: folder for <stem>.compare.jpg (photo | rendering | error)");
  app.add_option("--error-images", o->error_images, "Folder for per-frame depth error images (disparity: a PNG path)");
  return [o] { Run(*o); };
}

}  // namespace v2m::cli
