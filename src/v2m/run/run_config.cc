#include "v2m/run/run_config.h"

#include "v2m/core/error.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/sfm/sfm_job.h"

#include <fstream>

namespace v2m::run {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The default preset, built from the stages' own defaults so the two cannot
// drift apart. Enumerations are written by name.
json DefaultDepth() {
  const dense::DepthJobOptions d;
  const dense::MultiViewOptions& o = d.multiview;
  return {{"method", "sgm"},          {"cost", dense::SweepCostName(o.sweep.cost)},
          {"exposure_gain", o.exposure_gain},
          // 4 neighbours and a label window of 8 around the triangulation
          // prior: the depth stage's CPU time halves (demo 126 → 45 s, the
          // lab's interior 76 → 37 s) for the same geometry (demo F at 0.5 %
          // 0.9729 → 0.9755; interior completeness at 1/2/5 cm 0.523/0.693/
          // 0.825 → 0.517/0.704/0.821, accuracy 0.402/0.577/0.758 → 0.417/
          // 0.615/0.797) and 0.2–0.4 dB less PSNR: docs/pipeline.md, "Depth
          // defaults"; `video2mesh depth` keeps MultiViewOptions' 6 and 0.
          {"neighbours", 4},
          {"paths", o.paths},         {"labels", o.labels},
          {"max_labels", o.max_labels}, {"window", o.sweep.window},
          {"truncation", o.sweep.sad_truncation},
          {"prior", o.prior},         {"min_contrast", o.min_contrast},
          {"mode", dense::MultiViewModeName(o.mode)},
          {"label_window", 8},
          {"cost_storage", dense::CostStorageName(o.cost_storage)},
          {"recompute_above_mib", o.recompute_above_mib},
          {"lambda_factor", o.lambda_factor},
          {"few_views_lambda_factor", o.few_views_lambda_factor},
          {"snap", o.prior_options.snap},
          {"fill_border", o.fill_border},
          {"consistency", dense::ToString(d.consistency)},
          {"tolerance", d.tolerance}, {"every", 1},
          // the piecewise-planar fill (docs/dense_multiview.md, "Plain walls"):
          // on in the run (better F and coverage on the demo flight, far
          // better completeness on the lab's interior); `video2mesh depth`
          // keeps DepthJobOptions' off
          {"plane_fill", true},
          {"plane_fill_k", d.plane_fill_options.segment_k},
          {"plane_fill_confirmations", d.plane_fill_options.min_confirmations},
          {"plane_fill_min_share", d.plane_fill_options.min_share},
          {"plane_fill_planes", d.plane_fill_options.max_planes},
          {"plane_fill_keep_off_plane", d.plane_fill_options.keep_off_plane},
          {"plane_fill_world", true},
          {"plane_fill_world_angle", d.world_plane_options.max_angle_deg},
          {"plane_fill_world_min_frames", d.world_plane_options.min_frames},
          {"plane_fill_world_tolerance", d.world_plane_options.assign_tolerance},
          {"plane_fill_world_min_share", d.world_plane_options.min_share},
          {"plane_fill_world_flat_contrast", d.world_plane_options.flat_contrast},
          {"plane_fill_world_contrast_window", d.world_plane_options.contrast_window},
          {"plane_fill_check", d.plane_fill_check}};
}

// The run fuses by the Delaunay graph cut and cleans the result: one closed
// surface, the best scores end to end on the demo flight (F at 0.5 %,
// textured coverage, PSNR), the lab's interior and the temple
// (docs/graph_cut_surface.md, "Which fusion by default"); the `tessellate`
// command keeps LIFT as its default, the dissertation's method.
json DefaultTessellate() {
  tessellate::SequenceOptions o;
  o.fusion = tessellate::FusionMode::kGraphCut;
  o.clean = true;
  // The model's budget is texture.max_faces (150 000): decimation stops 5 000
  // below it, room for the texture stage's splits of partly seen faces (about
  // 2 000 on the demo flight).
  o.cleanup.max_faces = 145000;
  return {{"fusion", tessellate::ToString(o.fusion)},
          {"q0", o.rtdqt.q0},
          {"max_generation", o.rtdqt.max_generation},
          {"split_eps", o.rtdqt.split_eps},
          {"jump_eps", o.rtdqt.jump_eps},
          {"fill_holes", o.rtdqt.fill_holes},
          {"lift_window", o.lift.window},
          {"lift_eps", o.lift.eps},
          // LIFT's single-layer output (docs/tessellate.md, "Layer consolidation")
          {"lift_consolidate", o.lift.consolidate},
          {"lift_consolidate_uncertainty", o.lift.consolidation.depth_uncertainty},
          {"lift_consolidate_splits", o.lift.consolidation.max_splits},
          {"fuse_vertices", o.vertex_fusion.enabled},
          {"voxel_px", o.volume.voxel_px},
          {"voxel_size", o.volume.voxel_size},
          {"truncation_voxels", o.volume.truncation_voxels},
          {"min_weight", o.volume.min_weight},
          {"confidence_full", o.volume.confidence_full},
          {"max_jump", o.volume.max_jump},
          {"carve", o.volume.carve},
          // fusion "graphcut" (docs/graph_cut_surface.md)
          {"gc_stride", o.graph_cut.pixel_stride},
          {"gc_merge_depth", o.graph_cut.merge_depth},
          {"gc_min_views", o.graph_cut.min_views},
          {"gc_max_points", o.graph_cut.max_points},
          {"gc_sigma_px", o.graph_cut.sigma_px},
          {"gc_inside_px", o.graph_cut.inside_px},
          {"gc_smoothness", o.graph_cut.smoothness},
          {"gc_max_edge_px", o.graph_cut.max_edge_px},
          {"gc_min_view_cos", o.graph_cut.min_view_cos},
          {"gc_grazing_edge_px", o.graph_cut.grazing_edge_px},
          {"gc_border_px", o.graph_cut.border_px},
          {"gc_keep_gap_faces", o.graph_cut.keep_gap_faces},
          {"gc_seen_through", o.graph_cut.seen_through},
          {"clean", o.clean},
          {"min_component_fraction", o.cleanup.min_component_fraction},
          {"min_component_faces", o.cleanup.min_component_faces},
          {"max_hole_edges", o.cleanup.max_hole_edges},
          {"max_faces", o.cleanup.max_faces},
          {"max_error", o.cleanup.max_error}};
}

json DefaultTexture() {
  const texture::TextureOptions o;
  return {{"views", texture::ToString(o.selection.method)},
          {"color_adjust", o.color.enabled},
          {"untextured", texture::ToString(o.untextured)},
          {"min_cos", o.visibility.min_cos_angle},
          {"fallback_min_cos", o.visibility.fallback_min_cos},
          {"refine", o.refine.enabled},
          {"max_faces", 150000},  // the model's face budget (DefaultTessellate)
          {"min_textured_area", o.min_textured_area},
          {"max_page_size", o.atlas.max_page_size},
          {"texel_scale", o.atlas.texel_scale}};
}

// Structure from motion, when no poses are given (sfm/sfm_job.h).
json DefaultSfm() {
  const sfm::SfmJobOptions o;
  return {{"focal_px", 0.0},  // 0 = the default guess
          {"refine_intrinsics", o.global.refine_intrinsics},
          {"refine_principal_point", false},
          {"refine_distortion", false},
          {"feature_budget", o.global.feature_budget},
          {"seed", static_cast<std::int64_t>(o.local.seed)}};
}

json DefaultConfig() {
  return {{"keyframes", pipeline::ToJson(pipeline::KeyframeOptions{})},
          {"sfm", DefaultSfm()},
          {"depth", DefaultDepth()},
          {"tessellate", DefaultTessellate()},
          {"texture", DefaultTexture()}};
}

bool SameType(const json& value, const json& reference) {
  if (reference.is_boolean()) return value.is_boolean();
  if (reference.is_string()) return value.is_string();
  if (reference.is_number_integer()) return value.is_number_integer();
  return value.is_number();
}

const char* TypeName(const json& reference) {
  if (reference.is_boolean()) return "true or false";
  if (reference.is_string()) return "a string";
  if (reference.is_number_integer()) return "an integer";
  return "a number";
}

// Overlays `given` on `into`, refusing fields the defaults do not have and
// values of another type. `where` names the file for the messages.
void Overlay(json& into, const json& given, const std::string& where) {
  if (!given.is_object()) throw InvalidArgument(where + ": expected a JSON object of sections");
  for (const auto& [section, fields] : given.items()) {
    if (!into.contains(section))
      throw InvalidArgument(where + ": unknown section '" + section + "' (keyframes, sfm, depth, tessellate, texture)");
    if (!fields.is_object()) throw InvalidArgument(where + ": section '" + section + "' must be an object");
    for (const auto& [key, value] : fields.items()) {
      const std::string name = where + ": " + section + "." + key;
      if (!into[section].contains(key)) throw InvalidArgument(name + ": unknown field");
      if (!SameType(value, into[section][key]))
        throw InvalidArgument(name + ": must be " + TypeName(into[section][key]));
      into[section][key] = value;
    }
  }
}

}  // namespace

const std::vector<std::string>& PresetNames() {
  static const std::vector<std::string> names = {"fast", "default", "quality"};
  return names;
}

json PresetConfig(const std::string& preset) {
  json config = DefaultConfig();
  if (preset == "default") return config;
  if (preset == "fast") {
    // Half the reference frames, fewer neighbours and labels, each pixel's
    // labels restricted to ±8 around the triangulation (docs/dense_multiview.md:
    // no measurable accuracy cost, 40 % less time), the dissertation's
    // per-face view choice and a half-resolution atlas.
    // Volume fusion: a faster tessellation than the graph cut.
    Overlay(config, {{"depth", {{"neighbours", 4}, {"max_labels", 96}, {"every", 2}, {"label_window", 8}}},
                     {"tessellate", {{"fusion", "volume"}}},
                     {"texture", {{"views", "best"}, {"color_adjust", false}, {"texel_scale", 0.5}}}},
            "preset fast");
    return config;
  }
  if (preset == "quality") {
    // Census costs score higher on the synthetic flights (docs/dense_multiview.md);
    // depth that no neighbour confirms is dropped before meshing.
    Overlay(config, {{"depth", {{"cost", "census"}, {"consistency", "filter"}}}}, "preset quality");
    return config;
  }
  throw InvalidArgument("--preset '" + preset + "': expected fast, default or quality");
}

json LoadRunConfig(const std::string& preset, const fs::path& config_file) {
  json config = PresetConfig(preset);
  if (config_file.empty()) return config;
  std::ifstream in(config_file);
  if (!in) throw IoError(config_file.string() + ": cannot open the config file");
  json given;
  try {
    given = json::parse(in);
  } catch (const json::parse_error& e) {
    throw FormatError(config_file.string() + ": not valid JSON (" + e.what() + ")");
  }
  Overlay(config, given, config_file.string());
  // Parse every section now so a bad value is reported before any stage runs.
  try {
    pipeline::KeyframeOptionsFromJson(config["keyframes"]);
    SfmOptionsFromJson(config["sfm"]);
    DepthOptionsFromJson(config["depth"]);
    TessellateOptionsFromJson(config["tessellate"]);
    TextureOptionsFromJson(config["texture"]);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(config_file.string() + ": " + e.what());
  }
  return config;
}

dense::DepthJobOptions DepthOptionsFromJson(const json& s) {
  dense::DepthJobOptions d;
  dense::MultiViewOptions& o = d.multiview;
  o.method = dense::ParseMultiViewMethod(s.at("method"));
  o.sweep.cost = dense::ParseSweepCost(s.at("cost"));
  o.exposure_gain = s.at("exposure_gain");
  o.subsequence.neighbours = s.at("neighbours");
  o.paths = s.at("paths");
  o.labels = s.at("labels");
  o.max_labels = s.at("max_labels");
  o.sweep.window = s.at("window");
  o.sweep.sad_truncation = s.at("truncation");
  o.prior = s.at("prior");
  o.min_contrast = s.at("min_contrast");
  o.mode = dense::ParseMultiViewMode(s.at("mode"));
  o.label_window = s.at("label_window");
  o.cost_storage = dense::ParseCostStorage(s.at("cost_storage"));
  o.recompute_above_mib = s.at("recompute_above_mib");
  o.lambda_factor = s.at("lambda_factor");
  o.few_views_lambda_factor = s.at("few_views_lambda_factor");
  o.prior_options.snap = s.at("snap");
  o.fill_border = s.at("fill_border");
  d.consistency = dense::ParseConsistencyMode(s.at("consistency"));
  d.tolerance = s.at("tolerance");
  d.plane_fill = s.at("plane_fill");
  d.plane_fill_options.segment_k = s.at("plane_fill_k");
  d.plane_fill_options.min_confirmations = s.at("plane_fill_confirmations");
  d.plane_fill_options.min_share = s.at("plane_fill_min_share");
  d.plane_fill_options.max_planes = s.at("plane_fill_planes");
  d.plane_fill_options.keep_off_plane = s.at("plane_fill_keep_off_plane");
  d.world_planes = s.at("plane_fill_world");
  d.world_plane_options.max_angle_deg = s.at("plane_fill_world_angle");
  d.world_plane_options.min_frames = s.at("plane_fill_world_min_frames");
  d.world_plane_options.assign_tolerance = s.at("plane_fill_world_tolerance");
  d.world_plane_options.min_share = s.at("plane_fill_world_min_share");
  d.world_plane_options.flat_contrast = s.at("plane_fill_world_flat_contrast");
  d.world_plane_options.contrast_window = s.at("plane_fill_world_contrast_window");
  d.plane_fill_check = s.at("plane_fill_check");
  d.plane_fill_options.Check();
  d.world_plane_options.Check();
  if (ReferenceEvery(s) < 1) throw InvalidArgument("depth.every must be >= 1");
  o.Check();
  return d;
}

int ReferenceEvery(const json& depth_section) { return depth_section.at("every"); }

sfm::SfmJobOptions SfmOptionsFromJson(const json& s) {
  sfm::SfmJobOptions o;
  const double focal = s.at("focal_px");
  if (!(focal >= 0)) throw InvalidArgument("sfm.focal_px: expected a focal length in pixels > 0, or 0 for the guess");
  if (focal > 0) o.focal_px = focal;
  o.global.refine_intrinsics = s.at("refine_intrinsics");
  o.HoldIntrinsics(s.at("refine_principal_point"), s.at("refine_distortion"));
  o.global.feature_budget = s.at("feature_budget");
  if (o.global.feature_budget < 0) throw InvalidArgument("sfm.feature_budget: expected >= 0 (0 = no budget)");
  const std::int64_t seed = s.at("seed");
  if (seed < 0) throw InvalidArgument("sfm.seed: expected >= 0");
  o.local.seed = o.global.seed = static_cast<std::uint64_t>(seed);
  o.Check();
  return o;
}

tessellate::SequenceOptions TessellateOptionsFromJson(const json& s) {
  tessellate::SequenceOptions o;
  o.fusion = tessellate::ParseFusionMode(s.at("fusion"));
  o.rtdqt.q0 = s.at("q0");
  o.rtdqt.max_generation = s.at("max_generation");
  o.rtdqt.split_eps = s.at("split_eps");
  o.rtdqt.jump_eps = s.at("jump_eps");
  o.rtdqt.fill_holes = s.at("fill_holes");
  o.lift.window = s.at("lift_window");
  o.lift.eps = s.at("lift_eps");
  o.lift.consolidate = s.at("lift_consolidate");
  o.lift.consolidation.depth_uncertainty = s.at("lift_consolidate_uncertainty");
  o.lift.consolidation.max_splits = s.at("lift_consolidate_splits");
  o.vertex_fusion.enabled = s.at("fuse_vertices");
  o.volume.voxel_px = s.at("voxel_px");
  o.volume.voxel_size = s.at("voxel_size");
  o.volume.truncation_voxels = s.at("truncation_voxels");
  o.volume.min_weight = s.at("min_weight");
  o.volume.confidence_full = s.at("confidence_full");
  o.volume.max_jump = s.at("max_jump");
  o.volume.carve = s.at("carve");
  o.graph_cut.pixel_stride = s.at("gc_stride");
  o.graph_cut.merge_depth = s.at("gc_merge_depth");
  o.graph_cut.min_views = s.at("gc_min_views");
  o.graph_cut.max_points = s.at("gc_max_points");
  o.graph_cut.sigma_px = s.at("gc_sigma_px");
  o.graph_cut.inside_px = s.at("gc_inside_px");
  o.graph_cut.smoothness = s.at("gc_smoothness");
  o.graph_cut.max_edge_px = s.at("gc_max_edge_px");
  o.graph_cut.min_view_cos = s.at("gc_min_view_cos");
  o.graph_cut.grazing_edge_px = s.at("gc_grazing_edge_px");
  o.graph_cut.border_px = s.at("gc_border_px");
  o.graph_cut.keep_gap_faces = s.at("gc_keep_gap_faces");
  o.graph_cut.seen_through = s.at("gc_seen_through");
  o.clean = s.at("clean");
  o.cleanup.min_component_fraction = s.at("min_component_fraction");
  o.cleanup.min_component_faces = s.at("min_component_faces");
  o.cleanup.max_hole_edges = s.at("max_hole_edges");
  o.cleanup.max_faces = s.at("max_faces");
  o.cleanup.max_error = s.at("max_error");
  o.Check();
  return o;
}

texture::TextureOptions TextureOptionsFromJson(const json& s) {
  texture::TextureOptions o;
  o.selection.method = texture::ParseViewSelectionMethod(s.at("views"));
  o.color.enabled = s.at("color_adjust");
  o.untextured = texture::ParseUntexturedMode(s.at("untextured"));
  o.visibility.min_cos_angle = s.at("min_cos");
  o.visibility.fallback_min_cos = s.at("fallback_min_cos");
  o.refine.enabled = s.at("refine");
  o.refine.max_faces = s.at("max_faces");
  o.min_textured_area = s.at("min_textured_area");
  o.atlas.max_page_size = s.at("max_page_size");
  o.atlas.texel_scale = s.at("texel_scale");
  o.Check();
  return o;
}

}  // namespace v2m::run
