// `video2mesh synth`: a synthetic dataset with exact ground truth (images,
// COLMAP sparse model, depth maps, scene mesh, dense surface points, weak-
// texture masks; for the house scene the noisy point clouds of Sec. 6.5.3).
#include "commands.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/io/image_io.h"
#include "v2m/synth/dataset_writer.h"

#include <cstdio>
#include <filesystem>
#include <memory>

namespace v2m::cli {

namespace {

namespace fs = std::filesystem;

struct SynthCliOptions {
  synth::SynthOptions o;
  std::string scene = "urban", path, size = "640x480", out, video;
  int frames = 0;
  double video_fps = 10;
  double altitude = 0, tilt = 0;
  bool no_shadows = false, no_antialias = false;
  CLI::Option *frames_opt = nullptr, *path_opt = nullptr, *altitude_opt = nullptr, *tilt_opt = nullptr;
  CLI::Option *noise_opt = nullptr, *house_points_opt = nullptr;
  CLI::Option *size_opt = nullptr, *fov_opt = nullptr, *noise_sigma_opt = nullptr, *blur_opt = nullptr,
              *exposure_opt = nullptr;
  bool house_only_given() const { return noise_opt->count() > 0 || house_points_opt->count() > 0; }
};

void ParseSize(const std::string& text, int* w, int* h) {
  int width = 0, height = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &width, &x, &height, &extra) != 3 || (x != 'x' && x != 'X'))
    throw InvalidArgument("--size '" + text + "': expected WIDTHxHEIGHT, e.g. 640x480");
  *w = width;
  *h = height;
}

}  // namespace

Command RegisterSynth(CLI::App& app) {
  auto c = std::make_shared<SynthCliOptions>();
  synth::SynthOptions& o = c->o;
  app.add_option("--scene", c->scene, "urban, house, facade or interior")->capture_default_str();
  app.add_option("--out", c->out, "Dataset folder to write (empty, or an earlier synth dataset)")->required();
  c->frames_opt = app.add_option("--frames", c->frames,
                                 "Frames to render (default: urban/facade 60, interior 100; house 0 = point clouds only)");
  c->size_opt = app.add_option("--size", c->size, "Image size WIDTHxHEIGHT (default: 640x480, interior 640x360)");
  c->fov_opt = app.add_option("--fov", o.fov_deg, "Horizontal field of view, degrees (default: 60, interior 70)");
  c->path_opt = app.add_option("--path", c->path,
                               "orbit, lawnmower, line or walk (default: urban/house orbit, facade line, interior walk)");
  c->altitude_opt = app.add_option("--altitude", c->altitude,
                                   "Camera height above ground, m (default: urban 70, facade 7, house 5, interior 1.55)");
  c->tilt_opt = app.add_option(
      "--tilt", c->tilt,
      "Optical axis from the nadir, degrees in [0, 89] (default: urban 40, facade 88, house 50, interior 72)");
  app.add_option("--seed", o.seed, "Random seed (scene layout, textures, noise)")->capture_default_str();
  app.add_option("--point-noise", o.sparse.point_noise_px, "Gaussian noise of the sparse observations (pixels)")
      ->capture_default_str();
  app.add_option("--outliers", o.sparse.outlier_fraction,
                 "Fraction of outliers among the sparse points (house: among the noisy cloud's points)")
      ->capture_default_str();
  app.add_option("--corners", o.sparse.max_corners_per_frame, "Corners detected per frame for the sparse points")
      ->capture_default_str();
  c->noise_opt = app.add_option("--noise", o.house.noise, "House: Gaussian noise σ per coordinate (0.025 ... 0.15)")
      ->capture_default_str();
  c->house_points_opt = app.add_option("--house-points", o.house.count, "House: points in the noisy cloud")->capture_default_str();
  app.add_option("--gt-points", o.gt_points, "Dense surface samples for gt/points.ply (before visibility)")
      ->capture_default_str();
  c->noise_sigma_opt = app.add_option("--noise-sigma", o.effects.noise_sigma,
                                      "Sensor noise σ in grey levels (0 = off; default 0, interior 2)");
  c->blur_opt = app.add_option("--motion-blur", o.effects.motion_blur_px,
                               "Motion blur length in pixels (0 = off; default 0, interior 1.5)");
  app.add_option("--vignetting", o.effects.vignetting, "Vignetting strength in [0, 1] (0 = off)")
      ->capture_default_str();
  c->exposure_opt = app.add_option("--exposure-jitter", o.effects.exposure_jitter,
                                   "σ of the per-frame log exposure gain (0 = off; default 0, interior 0.04)");
  app.add_flag("--interlace", o.effects.interlace, "Interlaced sensor: odd rows seen later than even rows");
  app.add_option("--interlace-shift", o.effects.interlace_shift,
                 "With --interlace: delay of the odd rows as a fraction of the frame interval")
      ->capture_default_str();
  app.add_flag("--no-shadows", c->no_shadows, "Render without cast shadows");
  app.add_flag("--no-antialias", c->no_antialias, "One ray per pixel instead of four");
  app.add_flag("--previews", o.previews, "Also write depth/<stem>.png previews");
  app.add_option("--video", c->video,
                 "Also encode the frames as this Motion-JPEG .avi (JPEG quality 95), e.g. to try `run --video`");
  app.add_option("--video-fps", c->video_fps, "Frame rate written into --video")->capture_default_str();
  app.footer(
      "Writes DIR/images, DIR/sparse (COLMAP text), DIR/depth (<stem>.depth.bin), DIR/gt (mesh.ply, labels.txt,\n"
      "points.ply, weak/<stem>.png) and DIR/dataset.json. Examples:\n"
      "  video2mesh synth --out data/urban                       (60 frames 640x480, orbit at 70 m, tilt 40)\n"
      "  video2mesh synth --scene facade --out data/facade\n"
      "  video2mesh synth --scene interior --out data/interior  (100 frames 640x360, a handheld walk through a room)\n"
      "  video2mesh synth --scene house --noise 0.1 --outliers 0.1 --seed 3 --out data/house\n"
      "  video2mesh synth --out data/urban --video data/urban.avi   (and the flight as a video)");
  return [c] {
    // Checked before rendering, so that a bad video option costs no time.
    if (!c->video.empty() && fs::path(c->video).extension() != ".avi")
      throw InvalidArgument("--video '" + c->video + "': the video is written as Motion-JPEG in an .avi file");
    if (!c->video.empty() && !(c->video_fps > 0)) throw InvalidArgument("--video-fps must be > 0");
    synth::SynthOptions o = c->o;
    o.scene = synth::ParseSceneKind(c->scene);
    o.out = c->out;
    const synth::SceneDefaults defaults = synth::DefaultsFor(o.scene);
    o.width = defaults.width;
    o.height = defaults.height;
    if (c->size_opt->count()) ParseSize(c->size, &o.width, &o.height);
    if (!c->fov_opt->count()) o.fov_deg = defaults.fov_deg;
    if (!c->noise_sigma_opt->count()) o.effects.noise_sigma = defaults.effects.noise_sigma;
    if (!c->blur_opt->count()) o.effects.motion_blur_px = defaults.effects.motion_blur_px;
    if (!c->exposure_opt->count()) o.effects.exposure_jitter = defaults.effects.exposure_jitter;
    if (c->frames_opt->count()) o.frames = c->frames;
    if (c->path_opt->count()) o.path = synth::ParsePathKind(c->path);
    if (c->altitude_opt->count()) o.altitude = c->altitude;
    if (c->tilt_opt->count()) o.tilt_deg = c->tilt;
    o.render.shadows = !c->no_shadows;
    o.render.antialias = !c->no_antialias;
    if (o.scene == synth::SceneKind::kHouse) o.house.outlier_fraction = o.sparse.outlier_fraction;
    else if (c->house_only_given())
      V2M_LOG_WARN("synth: --noise and --house-points only apply to --scene house (ignored)");
    const synth::DatasetSummary s = synth::WriteDataset(o);
    V2M_LOG_INFO("synth: wrote {} frames, {} sparse points ({} outliers, {} observations), {} gt points to {}",
                 s.frames, s.sparse_points, s.sparse_outliers, s.observations, s.gt_points, o.out.string());
    if (s.frames > 0)
      V2M_LOG_INFO("synth: rendering {:.2f} s ({:.3f} s per frame), total {:.2f} s", s.render_seconds,
                   s.render_seconds / s.frames, s.total_seconds);
    if (!c->video.empty()) {
      const auto frames = io::ListImages(o.out / "images");
      io::WriteMjpegVideo(c->video, frames, c->video_fps);
      V2M_LOG_INFO("synth: wrote {} frames as {} (Motion-JPEG, {} fps)", frames.size(), c->video, c->video_fps);
    }
  };
}

}  // namespace v2m::cli
