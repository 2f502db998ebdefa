// `video2mesh sfm`: cameras, poses and sparse points of an image sequence
// with no poses given (structure from motion, src/v2m/sfm/sfm_job.h): a
// COLMAP text model and sfm.json in one folder, which `depth`, `tessellate`
// and `texture` take as colmap:DIR.
#include "commands.h"

#include "v2m/core/error.h"
#include "v2m/io/image_io.h"
#include "v2m/io/pose_source.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/pipeline/undistortion.h"
#include "v2m/sfm/sfm_job.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace v2m::cli {

namespace fs = std::filesystem;

namespace {

struct SfmCliOptions {
  sfm::SfmJobOptions o;
  std::vector<std::string> known_distance;
  std::string images, out, reference, matcher = "auto";
  double focal = 0;
  bool refine_principal_point = false, refine_distortion = false;
};

}  // namespace

sfm::SfmJobOptions::KnownDistance ParseKnownDistance(const std::vector<std::string>& words, const std::string& command) {
  sfm::SfmJobOptions::KnownDistance known{words.at(0), words.at(1), 0};
  try {
    std::size_t used = 0;
    known.distance = std::stod(words.at(2), &used);
    if (used != words[2].size()) throw std::invalid_argument(words[2]);
  } catch (const std::exception&) {
    throw InvalidArgument(command + ": --known-distance FRAME FRAME DISTANCE: '" + words[2] + "' is not a number");
  }
  if (!(std::isfinite(known.distance) && known.distance > 0))
    throw InvalidArgument(command + ": --known-distance: the distance must be positive, got " + words[2]);
  return known;
}

Command RegisterSfm(CLI::App& app) {
  auto c = std::make_shared<SfmCliOptions>();
  app.add_option("--images", c->images, "Folder of the frames, in sequence order by (natural) file name")
      ->required();
  app.add_option("--out", c->out, "Output folder: cameras.txt, images.txt, points3D.txt (COLMAP text), sfm.json")
      ->required();
  app.add_option("--focal", c->focal,
                 "Initial focal length in pixels for self-calibration (0 = 1.2 x the larger image side)")
      ->capture_default_str();
  app.add_flag("!--no-refine-intrinsics", c->o.global.refine_intrinsics,
               "Keep the camera as given (--focal, centred principal point, no distortion)");
  app.add_flag("--refine-principal-point", c->refine_principal_point,
               "Also refine cx, cy (held at the image centre by default, as COLMAP does)");
  app.add_flag("--refine-distortion", c->refine_distortion,
               "Also refine k1, k2, and write the frames undistorted to OUT/images with a pinhole model in OUT "
               "(the model with k1, k2 in OUT/distorted) for depth, tessellate and texture");
  app.add_option("--budget", c->o.global.feature_budget, "Points per image in the bundle adjustments (0 = all)")
      ->capture_default_str();
  app.add_option("--reference", c->reference,
                 "Known poses of some frames (colmap:DIR, par:FILE or projmatrix:DIR): the model is aligned to "
                 "them by a similarity, taking their scale, and sfm.json reports the pose errors");
  app.add_option("--known-distance", c->known_distance,
                 "FRAME FRAME DISTANCE: the camera centres of two frames (file name, stem or frame number) are "
                 "DISTANCE apart: the model takes that scale (instead of --reference)")
      ->expected(3);
  app.add_option("--matcher", c->matcher,
                 "Feature tracks: klt (along a video), descriptors (SIFT matches for an image set such as a ring "
                 "of photos: every pair up to 60 images, the frames then ordered along the strongest chain of "
                 "matches; else each image with its next --neighbours), or auto (klt unless it loses most tracks "
                 "between the first frames)")
      ->capture_default_str()->check(CLI::IsMember({"auto", "klt", "descriptors"}));
  app.add_option("--neighbours", c->o.front_end.descriptors.neighbours,
                 "With descriptor matching of more than 60 images: later images each image is matched with (the "
                 "order wraps around: the last images also neighbour the first)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", c->o.local.seed, "Seed of the RANSAC and of the feature budget")->capture_default_str();
  app.footer(
      "Examples:\n"
      "  video2mesh sfm --images data/urban/images --out out/sfm\n"
      "  video2mesh sfm --images data/urban/images --out out/sfm --reference colmap:data/urban/sparse\n"
      "  video2mesh sfm --images templeSparseRing --out out/temple --matcher descriptors --reference "
      "par:templeSparseRing/templeSR_par.txt\n"
      "  video2mesh eval --poses colmap:out/sfm --gt data/urban   (pose errors after alignment)");
  return [c] {
    if (c->focal < 0 || !std::isfinite(c->focal))
      throw InvalidArgument("--focal must be a positive number of pixels (or 0 for the default guess)");
    if (c->focal > 0) c->o.focal_px = c->focal;
    c->o.global.seed = c->o.local.seed;
    c->o.front_end.descriptors.seed = c->o.local.seed;
    c->o.front_end.method = sfm::ParseFrontEnd(c->matcher);
    c->o.HoldIntrinsics(c->refine_principal_point, c->refine_distortion);
    const fs::path dir = c->images;
    if (!fs::is_directory(dir)) throw IoError(dir.string() + ": not a folder of images");
    const std::vector<fs::path> frames = io::ListImages(dir);
    if (!c->known_distance.empty()) {
      if (!c->reference.empty()) throw InvalidArgument("sfm: give one of --reference and --known-distance");
      sfm::SfmJobOptions::KnownDistance k = ParseKnownDistance(c->known_distance, "sfm");
      k.frame_a = pipeline::FindFrameByName(k.frame_a, frames, "sfm: --known-distance");
      k.frame_b = pipeline::FindFrameByName(k.frame_b, frames, "sfm: --known-distance");
      c->o.known_distance = k;
    }
    if (!c->reference.empty()) {
      const SparseModel reference = io::LoadPoses(io::PoseSource::Parse(c->reference), dir);
      for (const auto& [id, image] : reference.images) c->o.reference_poses[image.name] = image.pose();
    }
    const auto summary = sfm::RunSfmJob(frames, c->o, c->out);
    std::printf("registered %d of %d frames, %d points; mean reprojection error %.3f px; f = %.2f px\n",
                summary["registered"].get<int>(), summary["frames"].get<int>(), summary["points"].get<int>(),
                summary["reprojection_error"].value("mean_px", 0.0), summary["intrinsics"]["f"].get<double>());
    const std::string note = summary["self_calibration"]["note"].get<std::string>();
    if (!note.empty()) std::printf("%s\n", note.c_str());
    if (!summary["reference"].is_null()) {
      const auto& r = summary["reference"];
      std::printf("after alignment to %s: rotation error median %.4f deg, centre error median %.4f %% of the "
                  "trajectory\n",
                  c->reference.c_str(), r["rotation_deg"]["median"].get<double>(),
                  r["centre_percent"]["median"].get<double>());
    }
    if (pipeline::UndistortSparseModel(c->out, dir))
      std::printf("undistorted frames: %s, their pinhole model in %s (the model with k1, k2: %s)\n",
                  (fs::path(c->out) / pipeline::kUndistortedImagesFolder).c_str(), c->out.c_str(),
                  (fs::path(c->out) / "distorted").c_str());
    std::printf("model: %s (COLMAP text), summary: %s\n", c->out.c_str(), (fs::path(c->out) / "sfm.json").c_str());
  };
}

}  // namespace v2m::cli
