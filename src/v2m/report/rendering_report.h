// The report's "rendering" section (issue 12; docs/report.md): the model
// stage's textured OBJ drawn from the run's cameras and compared with their
// photos by texture/render_evaluation.h — the input views (WORK/frames with
// the poses of WORK/sparse) and, after `run --holdout K`, the held-out ones
// (WORK/frames/holdout, WORK/sparse/holdout), scored apart as novel views.
//
// One frame at a time is loaded, rendered, scored and its comparison picture
// (photo | rendering | error) written, so the stage holds one photo and one
// depth map per frame in flight, not the whole sequence.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace v2m::report {

struct RenderingSources {
  std::filesystem::path model_obj;               // with its MTL and pages beside it
  std::filesystem::path frames, sparse;          // input views: photos, COLMAP text model
  std::filesystem::path holdout_frames, holdout_sparse;  // held-out views; none when holdout_sparse has no images.txt
  std::filesystem::path gt_depth;  // <stem>.depth.bin: depth > 0 marks the scene pixels; empty = every pixel
};

struct RenderingReportOptions {
  // Render every k-th input view (natural name order, from the first); the
  // held-out views are always all rendered (there are few, and they are the
  // novel-view figure).
  int every = 1;
  int panel_width = 480;  // each of the picture's three panels at most this wide
  int jpeg_quality = 85;  // photos: JPEG keeps the report small (~120 KB a 640×480 frame)
  std::string picture_folder = "rendering";  // under the report folder

  void Check() const;  // InvalidArgument naming the field
};

// Renders the model from the selected views, writes out_dir/<picture_folder>/
// <stem>.jpg per frame (atomically) and returns the section:
//   {model, scene_pixels, every, views {input, input_rendered, held_out},
//    ssim {...}, error_full_scale, overall, input_views + held_out (only with
//    held-out views), frames[{name, held_out, scene, <figures>, comparison}],
//    pictures_bytes, wall_s}
// with <figures> = frames (pooled only), pixel counts, coverage,
// textured_coverage, psnr_db, psnr_all_db, ssim — a PSNR is null when it is
// +inf (no error) or has no pixel, an SSIM when it has no pixel; frames in
// natural name order, held-out ones among them. IoError / FormatError for a
// model, photo or pose that does not load (the message names it).
nlohmann::json RenderingSection(const RenderingSources& sources, const RenderingReportOptions& options,
                                const std::filesystem::path& out_dir);

}  // namespace v2m::report
