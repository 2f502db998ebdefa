#include "v2m/report/rendering_report.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/core/interrupt.h"
#include "v2m/core/parallel.h"
#include "v2m/core/progress.h"
#include "v2m/io/colmap.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"
#include "v2m/io/obj.h"
#include "v2m/texture/render_evaluation.h"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <set>

namespace v2m::report {

namespace fs = std::filesystem;
using nlohmann::json;

void RenderingReportOptions::Check() const {
  if (every < 1) throw InvalidArgument("report: rendering_every must be at least 1");
  if (panel_width < 16) throw InvalidArgument("report: the rendering pictures' panel width must be at least 16");
  if (jpeg_quality < 1 || jpeg_quality > 100) throw InvalidArgument("report: jpeg_quality must be in 1..100");
  if (picture_folder.empty() || fs::path(picture_folder).is_absolute())
    throw InvalidArgument("report: the rendering pictures' folder must be relative to the report folder");
}

namespace {

// A camera to render from, before its photo is loaded.
struct ViewSource {
  std::string name;
  Camera camera;
  fs::path image;
  bool held_out = false;
};

std::vector<ViewSource> ViewsOf(const fs::path& frames, const fs::path& sparse, bool held_out) {
  const SparseModel model = io::ReadColmapModel(sparse);
  std::vector<ViewSource> views;
  for (const auto& [id, image] : model.images)
    views.push_back({image.name, model.CameraOf(id), frames / image.name, held_out});
  std::stable_sort(views.begin(), views.end(),
                   [](const ViewSource& a, const ViewSource& b) { return io::NaturalLess(a.name, b.name); });
  return views;
}

// The selected views in natural name order, the held-out among the inputs,
// so that the per-frame plots follow the flight. `counts` gets the sizes.
std::vector<ViewSource> SelectViews(const RenderingSources& s, int every, json& counts) {
  std::vector<ViewSource> input = ViewsOf(s.frames, s.sparse, false), selected;
  for (std::size_t i = 0; i < input.size(); i += static_cast<std::size_t>(every)) selected.push_back(input[i]);
  std::size_t held = 0;
  if (!s.holdout_sparse.empty() && fs::exists(s.holdout_sparse / "images.txt")) {
    for (ViewSource& v : ViewsOf(s.holdout_frames, s.holdout_sparse, true)) selected.push_back(std::move(v)), ++held;
  }
  std::stable_sort(selected.begin(), selected.end(),
                   [](const ViewSource& a, const ViewSource& b) { return io::NaturalLess(a.name, b.name); });
  counts = {{"input", input.size()}, {"input_rendered", selected.size() - held}, {"held_out", held}};
  return selected;
}

texture::TextureView LoadView(const ViewSource& source, const fs::path& gt_depth) {
  if (!fs::exists(source.image)) throw IoError(source.image.string() + ": image named by the poses does not exist");
  texture::TextureView view{source.name, source.camera, io::ReadImage(source.image, cv::IMREAD_COLOR), {}};
  if (!gt_depth.empty()) {
    const fs::path depth = io::FindDepthMap(gt_depth, fs::path(source.name).stem().string());
    if (!depth.empty()) view.depth = io::ReadDepthMap(depth);
  }
  texture::CheckViews({view});
  return view;
}

// A JSON number, or null for NaN and ±inf (JSON has neither, and the page
// is rendered from the object before it is written).
json Finite(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

json FiguresJson(const texture::RenderSums& s) {
  const texture::RenderScores r = texture::ScoresOf(s);
  return {{"pixels", s.pixels},
          {"scene_pixels", s.scene_pixels},
          {"hit_pixels", s.hit_pixels},
          {"textured_pixels", s.textured_pixels},
          {"ssim_pixels", s.ssim_pixels},
          {"coverage", Finite(r.coverage)},
          {"textured_coverage", Finite(r.textured_coverage)},
          {"psnr_db", Finite(r.psnr_db)},
          {"psnr_all_db", Finite(r.psnr_all_db)},
          {"ssim", Finite(r.ssim)}};
}

json PooledJson(const texture::RenderSums& s) {
  json j = FiguresJson(s);
  j["frames"] = s.frames;
  j["frames_without_depth"] = s.frames_without_depth;
  return j;
}

// The picture's file name: the frame's stem made safe for a relative URL
// (only [A-Za-z0-9._-]), made unique by a suffix if two stems map to one.
std::string PictureName(const std::string& frame, std::set<std::string>& taken) {
  std::string stem = fs::path(frame).stem().string();
  for (char& c : stem)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  std::string name = stem + ".jpg";
  for (int i = 2; !taken.insert(name).second; ++i) name = stem + "_" + std::to_string(i) + ".jpg";
  return name;
}

// photo | rendering | error, scaled as a whole (the panels stay aligned)
// so that each panel is at most `panel_width` wide; JPEG. Returns its bytes.
std::size_t WritePicture(const cv::Mat& picture, const RenderingReportOptions& o, const fs::path& path) {
  cv::Mat small = picture;
  const int panel = picture.cols / 3;
  if (panel > o.panel_width) {
    const int height = std::max(1, static_cast<int>(std::lround(double(picture.rows) * o.panel_width / panel)));
    cv::resize(picture, small, cv::Size(3 * o.panel_width, height), 0, 0, cv::INTER_AREA);
  }
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".jpg", small, bytes, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality}))
    throw IoError(path.string() + ": JPEG encoding failed");
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  });
  return bytes.size();
}

std::string SceneRule(const texture::RenderSums& all) {
  if (all.frames_without_depth == 0) return "ground-truth depth > 0";
  if (all.frames_without_depth == all.frames) return "every pixel (no ground-truth depth)";
  return fmt::format("ground-truth depth > 0; every pixel in {} frames without depth", all.frames_without_depth);
}

}  // namespace

namespace {

// One frame's result, filled by whichever thread renders it.
struct FrameResult {
  texture::FrameRenderEvaluation evaluation;
  std::string picture;  // relative to the report folder
  std::size_t picture_bytes = 0;
};

// Loads, renders and scores view `source`, and writes its picture.
FrameResult RenderFrame(const ViewSource& source, const io::TexturedObj& model, const texture::RayCaster& caster,
                        const RenderingSources& sources, const RenderingReportOptions& options,
                        const std::string& picture, const fs::path& out_dir) {
  const texture::TextureView view = LoadView(source, sources.gt_depth);
  const texture::TexturedRender render = texture::RenderTextured(caster, model.mesh, model.pages, view.camera);
  cv::Mat comparison;
  FrameResult r;
  r.evaluation = texture::CompareRendering(render, view.image, texture::SceneMask(view), {}, &comparison);
  r.picture = picture;
  r.picture_bytes = WritePicture(comparison, options, out_dir / picture);
  return r;
}

json FrameJson(const ViewSource& source, const FrameResult& r) {
  json j = FiguresJson(r.evaluation.sums);
  j["name"] = source.name;
  j["held_out"] = source.held_out;
  j["scene"] = r.evaluation.scene_from_depth ? "ground-truth depth > 0" : "every pixel";
  j["comparison"] = r.picture;
  return j;
}

}  // namespace

json RenderingSection(const RenderingSources& sources, const RenderingReportOptions& options, const fs::path& out_dir) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const io::TexturedObj model = io::ReadTexturedObj(sources.model_obj);
  json counts;
  const std::vector<ViewSource> views = SelectViews(sources, options.every, counts);
  const texture::RayCaster caster(model.mesh);  // GeometryError for a model without faces
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::set<std::string> taken;
  std::vector<std::string> pictures;
  for (const ViewSource& v : views)
    pictures.push_back((fs::path(options.picture_folder) / PictureName(v.name, taken)).generic_string());
  // Frames in parallel: the renderer is parallel within a frame, but the
  // scoring (SSIM, sums) and the JPEG encoding are not, and took half the
  // time. Each frame's sums are its own and pooled below in frame order, so
  // the figures do not depend on the threads.
  std::vector<FrameResult> results(views.size());
  Progress progress("report rendering", static_cast<std::int64_t>(views.size()));
  ParallelFor(0, static_cast<std::int64_t>(views.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      ThrowIfInterrupted();
      const auto k = static_cast<std::size_t>(i);
      results[k] = RenderFrame(views[k], model, caster, sources, options, pictures[k], out_dir);
      progress.Advance();
    }
  });
  progress.Finish();
  texture::RenderSums input, held, all;
  json frames = json::array();
  std::size_t picture_bytes = 0;
  for (std::size_t k = 0; k < views.size(); ++k) {
    (views[k].held_out ? held : input).Add(results[k].evaluation.sums);
    all.Add(results[k].evaluation.sums);
    picture_bytes += results[k].picture_bytes;
    frames.push_back(FrameJson(views[k], results[k]));
  }
  const texture::RenderEvalOptions eval;
  json section = {{"model", sources.model_obj.filename().string()},
                  {"scene_pixels", SceneRule(all)},
                  {"every", options.every},
                  {"views", counts},
                  {"ssim", {{"grey", "0.299 R + 0.587 G + 0.114 B"}, {"window", eval.ssim_window},
                            {"sigma", eval.ssim_sigma}, {"region", "windows inside the image"}}},
                  {"error_full_scale", eval.error_full_scale},
                  {"overall", PooledJson(all)}};
  // Without held-out views every frame is an input: "overall" says it all.
  if (held.frames > 0) section["input_views"] = PooledJson(input), section["held_out"] = PooledJson(held);
  section["frames"] = std::move(frames);
  section["pictures_bytes"] = picture_bytes;
  section["model_load_s"] = load_s;  // reading the OBJ and its pages, building the BVH
  section["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return section;
}

}  // namespace v2m::report
