#include "v2m/synth/dataset_writer.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/progress.h"
#include "v2m/io/colmap.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"
#include "v2m/io/ply.h"
#include "v2m/synth/random.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <system_error>

namespace v2m::synth {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

SceneDefaults DefaultsFor(SceneKind kind) {
  SceneDefaults d;
  auto flight = [&d](PathKind path, double altitude, double tilt_deg, int frames) {
    d.path = path;
    d.altitude = altitude;
    d.tilt_deg = tilt_deg;
    d.frames = frames;
  };
  switch (kind) {
    case SceneKind::kUrban: flight(PathKind::kOrbit, 70, 40, 60); break;
    case SceneKind::kFacade: flight(PathKind::kLine, 7, 88, 60); break;
    case SceneKind::kHouse: flight(PathKind::kOrbit, 5, 50, 0); break;
    case SceneKind::kInterior:
      flight(PathKind::kWalk, 1.55, 72, 100);
      d.width = 640;
      d.height = 360;
      d.fov_deg = 70;
      d.effects.noise_sigma = 2.0;
      d.effects.exposure_jitter = 0.04;
      d.effects.motion_blur_px = 1.5;
      break;
  }
  return d;
}

int SynthOptions::ResolvedFrames() const { return frames.value_or(DefaultsFor(scene).frames); }

FlightOptions SynthOptions::ResolvedFlight() const {
  const SceneDefaults d = DefaultsFor(scene);
  FlightOptions f;
  f.path = path.value_or(d.path);
  f.frames = ResolvedFrames();
  f.altitude = altitude.value_or(d.altitude);
  f.tilt_deg = tilt_deg.value_or(d.tilt_deg);
  return f;
}

void SynthOptions::Check() const {
  if (out.empty()) throw InvalidArgument("synth needs --out DIR");
  const int n = ResolvedFrames();
  if (scene == SceneKind::kHouse) {
    if (n != 0 && n < 2)
      throw InvalidArgument("--frames " + std::to_string(n) + ": the house scene needs 0 (point clouds only) or >= 2");
  } else if (n < 2) {
    throw InvalidArgument("--frames " + std::to_string(n) + ": at least 2 frames are needed");
  }
  if (width <= 0 || height <= 0)
    throw InvalidArgument("--size " + std::to_string(width) + "x" + std::to_string(height) +
                          ": width and height must be positive");
  if (width > 16384 || height > 16384)
    throw InvalidArgument("--size " + std::to_string(width) + "x" + std::to_string(height) + ": at most 16384 per side");
  MakeIntrinsics(width, height, fov_deg);  // checks the field of view
  FlightOptions f = ResolvedFlight();
  if (n == 0) f.frames = 2;  // the flight is not used, but its options must still be sane
  f.Check();
  sparse.Check();
  effects.Check();
  if (gt_points < 0) throw InvalidArgument("--gt-points " + std::to_string(gt_points) + ": expected >= 0");
  if (scene == SceneKind::kHouse) house.Check();
}

std::string ImageStem(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "frame_%04d", frame);
  return buf;
}

namespace {

// Marks a folder that WriteDataset is writing; removed once dataset.json is
// complete. A folder with either file is ours to overwrite.
constexpr const char* kPartialMarker = ".synth-incomplete";

void PrepareOutput(const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) throw InvalidArgument("--out " + out.string() + " exists and is not a folder");
    const bool empty = fs::is_empty(out, ec);
    if (!empty && !fs::exists(out / "dataset.json") && !fs::exists(out / kPartialMarker))
      throw InvalidArgument("--out " + out.string() +
                            " is not empty and holds no dataset.json: refusing to write a dataset into it");
  }
  fs::create_directories(out, ec);
  if (ec) throw IoError("cannot create " + out.string() + ": " + ec.message());
  WriteFileAtomically(out / kPartialMarker, [](std::ostream& s) { s << "video2mesh synth is writing this folder\n"; });
  fs::remove(out / "dataset.json", ec);
  for (const char* sub : {"images", "depth", "sparse", "gt"}) fs::remove_all(out / sub, ec);
  fs::remove(out / "points.ply", ec);
  for (const char* sub : {"images", "depth", "sparse", "gt/weak"}) {
    fs::create_directories(out / sub, ec);
    if (ec) throw IoError("cannot create " + (out / sub).string() + ": " + ec.message());
  }
}

Json Vec(const Vec3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

// Image motion of the frame centre towards the next frame (from the previous
// one for the last frame), in pixels.
Vec2d CentreMotion(const std::vector<Camera>& cams, int f, const DepthMap& depth, double fallback_depth) {
  const Camera& c = cams[f];
  const Vec2d centre(c.intrinsics.cx, c.intrinsics.cy);
  const int x = static_cast<int>(std::lround(centre.x())), y = static_cast<int>(std::lround(centre.y()));
  const double z = depth.at(x, y) > 0 ? depth.at(x, y) : fallback_depth;
  const Vec3d X = c.pose.Center() + c.pose.R.transpose() * (c.intrinsics.Unproject(centre) * z);
  const int g = f + 1 < static_cast<int>(cams.size()) ? f + 1 : f - 1;
  if (g < 0 || !cams[g].InFront(X)) return Vec2d(1, 0);
  const Vec2d flow = cams[g].Project(X) - centre;
  return g > f ? flow : Vec2d(-flow);
}

}  // namespace

DatasetSummary WriteDataset(const SynthOptions& o) {
  o.Check();
  const auto t_start = std::chrono::steady_clock::now();
  DatasetSummary summary;
  const int frames = o.ResolvedFrames();
  const FlightOptions flight = o.ResolvedFlight();
  PrepareOutput(o.out);

  const Scene scene = BuildScene(o.scene, o.seed);
  summary.faces = scene.mesh.faces.size();
  summary.diagonal = scene.Diagonal();
  V2M_LOG_INFO("synth: scene {} with {} faces, {} materials, diagonal {:.1f} m", scene.name, scene.mesh.faces.size(),
               scene.materials.size(), scene.Diagonal());

  // Cameras.
  const Intrinsics K = MakeIntrinsics(o.width, o.height, o.fov_deg);
  std::vector<Camera> cameras;
  std::vector<std::string> names;
  if (frames > 0) {
    for (const Pose& p : MakeFlightPath(flight, scene.hints, K)) cameras.push_back({K, p});
    for (int f = 0; f < frames; ++f) names.push_back(ImageStem(f) + ".png");
  }

  // Dense ground-truth samples (counted against every frame's depth).
  std::vector<double> weights(scene.materials.size(), 1.0);
  SurfaceSamples samples = SampleSurface(scene, o.gt_points, weights, scene.roi, HashCombine(o.seed, 0x67));
  std::vector<int> view_counts(samples.cloud.size(), 0);

  Json images = Json::array();
  std::vector<std::uint64_t> sparse_outlier_ids;
  std::vector<CornerCandidate> candidates;
  const auto t_render = std::chrono::steady_clock::now();
  if (frames > 0) {
    const Renderer renderer(scene);
    Progress progress("synth", frames);
    for (int f = 0; f < frames; ++f) {
      std::optional<Camera> odd;
      if (o.effects.interlace) {
        const double s = o.effects.interlace_shift;
        const Pose half = f + 1 < frames ? InterpolatePose(cameras[f].pose, cameras[f + 1].pose, s)
                                         : InterpolatePose(cameras[f - 1].pose, cameras[f].pose, 1.0 + s);
        odd = Camera{K, half};
      }
      RenderOutput r = renderer.Render(cameras[f], o.render, odd ? &*odd : nullptr);
      if (o.effects.Any()) {
        const Vec2d motion = CentreMotion(cameras, f, r.depth, scene.Diagonal());
        ApplySensorEffects(r.rgb, o.effects, motion, o.seed, f);
      }
      const cv::Mat bgr = ToBgr8(r.rgb);
      const std::string stem = ImageStem(f);
      io::WriteImage(o.out / "images" / names[f], bgr);
      io::WriteDepthMap(o.out / "depth" / (stem + ".depth.bin"), r.depth);
      if (o.previews) io::WriteDepthPreview(o.out / "depth" / (stem + ".png"), r.depth);
      cv::Mat weak(o.height, o.width, CV_8UC1, cv::Scalar(0));
      std::int64_t weak_pixels = 0;
      for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
          const int face = r.face.at<std::int32_t>(y, x);
          if (face >= 0 && scene.materials[scene.face_material[face]].weak) {
            weak.at<std::uint8_t>(y, x) = 255;
            ++weak_pixels;
          }
        }
      io::WriteImage(o.out / "gt" / "weak" / (stem + ".png"), weak);
      std::vector<CornerCandidate> corners = DetectCorners(bgr, r.depth, r.face, cameras[f], f, o.sparse);
      candidates.insert(candidates.end(), corners.begin(), corners.end());
      AddViews(samples, cameras[f], r.depth, renderer, view_counts);
      summary.sky_pixels += r.sky_pixels;
      images.push_back({{"name", names[f]}, {"sky_pixels", r.sky_pixels}, {"weak_pixels", weak_pixels}});
      progress.Advance();
    }
    progress.Finish();
    summary.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_render).count();

    const SparseResult sparse = BuildSparseModel(std::move(candidates), cameras, names, renderer, o.sparse, o.seed);
    io::WriteColmapModel(sparse.model, o.out / "sparse", io::ColmapFormat::kText);
    summary.sparse_points = sparse.model.points.size();
    summary.sparse_outliers = sparse.outlier_ids.size();
    for (const auto& [id, p] : sparse.model.points) summary.observations += p.track.size();
    summary.frames = frames;
    sparse_outlier_ids = sparse.outlier_ids;
  }

  // Ground truth.
  io::WritePly(o.out / "gt" / "mesh.ply", scene.mesh);
  WriteFileAtomically(
      o.out / "gt" / "labels.txt",
      [&](std::ostream& s) {
        for (std::int32_t m : scene.face_material) s << m << '\n';
      },
      false);
  const SurfaceSamples visible = frames > 0 ? KeepVisible(samples, view_counts) : samples;
  summary.gt_points = visible.cloud.size();
  if (!visible.cloud.empty()) io::WritePly(o.out / "gt" / "points.ply", visible.cloud);

  Json house = nullptr;
  if (o.scene == SceneKind::kHouse) {
    const NoisyCloud cloud = MakeNoisyCloud(scene, o.house, HouseDensityWeights(scene), HashCombine(o.seed, 0x40u));
    io::WritePly(o.out / "points.ply", cloud.cloud);
    house = {{"points", "points.ply"},
             {"count", cloud.cloud.size()},
             {"noise", o.house.noise},
             {"outlier_fraction", o.house.outlier_fraction},
             {"outlier_ids", cloud.outliers},
             {"density_weights", HouseDensityWeights(scene)}};
  }

  // dataset.json, last: its presence marks a complete dataset.
  Json materials = Json::array();
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    const Material& mat = scene.materials[m];
    materials.push_back({{"id", m}, {"name", mat.name}, {"region", ToString(mat.region)}, {"weak", mat.weak},
                         {"hidden", mat.hidden}, {"reflectance", mat.reflectance},
                         {"transmittance", mat.transmittance}, {"emissive", mat.emissive}});
  }
  Json j;
  j["generator"] = "video2mesh synth";
  j["scene"] = ToString(o.scene);
  j["seed"] = o.seed;
  j["frames"] = frames;
  j["width"] = o.width;
  j["height"] = o.height;
  j["fov_deg"] = o.fov_deg;
  j["path"] = ToString(flight.path);
  j["altitude"] = flight.altitude;
  j["tilt_deg"] = flight.tilt_deg;
  j["units"] = "m";
  j["scene_diagonal"] = scene.Diagonal();
  j["roi"] = {{"min", Vec(scene.roi.min)}, {"max", Vec(scene.roi.max)}};
  const SceneInfo& si = scene.info;
  j["scene_info"] = {{"buildings", si.buildings},         {"towers", si.towers},
                     {"flat_roofs", si.flat_roofs},       {"gable_roofs", si.gable_roofs},
                     {"hip_roofs", si.hip_roofs},         {"l_shaped", si.l_shaped},
                     {"balconies", si.balconies},         {"roof_overhangs", si.roof_overhangs},
                     {"rooftop_boxes", si.rooftop_boxes}, {"max_height", si.max_height}};
  j["render"] = {{"antialias", o.render.antialias}, {"shadows", o.render.shadows}, {"ambient", o.render.ambient}};
  j["sensor"] = {{"noise_sigma", o.effects.noise_sigma},
                 {"motion_blur_px", o.effects.motion_blur_px},
                 {"vignetting", o.effects.vignetting},
                 {"exposure_jitter", o.effects.exposure_jitter},
                 {"interlace", o.effects.interlace},
                 {"interlace_shift", o.effects.interlace_shift}};
  j["sparse"] = {{"model", frames > 0 ? "sparse" : ""},
                 {"point_noise_px", o.sparse.point_noise_px},
                 {"outlier_fraction", o.sparse.outlier_fraction},
                 {"points", summary.sparse_points},
                 {"observations", summary.observations},
                 {"outlier_ids", sparse_outlier_ids}};
  j["images"] = images;
  j["sky_pixels"] = summary.sky_pixels;
  j["gt"] = {{"mesh", "gt/mesh.ply"},
             {"faces", scene.mesh.faces.size()},
             {"labels", "gt/labels.txt"},
             {"points", summary.gt_points > 0 ? "gt/points.ply" : ""},
             {"points_count", summary.gt_points},
             {"weak_masks", frames > 0 ? "gt/weak" : ""},
             {"depth", frames > 0 ? "depth" : ""}};
  j["materials"] = materials;
  if (!house.is_null()) j["house"] = house;
  WriteFileAtomically(
      o.out / "dataset.json", [&](std::ostream& s) { s << j.dump(2) << '\n'; }, false);
  std::error_code ec;
  fs::remove(o.out / kPartialMarker, ec);
  summary.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return summary;
}

}  // namespace v2m::synth
