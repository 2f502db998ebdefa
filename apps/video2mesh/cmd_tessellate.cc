// `video2mesh tessellate`: depth maps of reference frames → per-frame RTDQT
// meshes and one fused mesh (LIFT, view-centred filtering, or the plain
// union), with vertex colours from the images. See docs/tessellate.md.
#include "commands.h"

#include "v2m/core/error.h"
#include "v2m/tessellate/tessellate_job.h"

#include <cstdio>
#include <memory>

namespace v2m::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct TessellateCliOptions {
  std::string depth, images, poses, out, fusion = "lift", split = "range", plane_preference = "old", redundancy = "cover";
  int every = 1, first = 0, max_frames = -1;
  bool no_frame_meshes = false, ascii = false, fate_images = false;
  std::vector<double> duplication;  // τ for the duplicated-surface metric, scene units
  tessellate::SequenceOptions o;
};

void Run(const TessellateCliOptions& c) {
  using namespace tessellate;
  TessellateJobOptions job;
  job.depth = c.depth;
  job.images = c.images;
  job.poses = c.poses;
  job.every = c.every;
  job.first = c.first;
  job.max_frames = c.max_frames;
  job.frame_meshes = !c.no_frame_meshes;
  job.fate_images = c.fate_images;
  job.ascii = c.ascii;
  job.duplication = c.duplication;
  SequenceOptions& o = job.sequence;
  o = c.o;
  o.fusion = ParseFusionMode(c.fusion);
  o.rtdqt.criterion = ParseSplitCriterion(c.split);
  if (c.plane_preference == "old") o.lift.plane_preference = PlanePreference::kOld;
  else if (c.plane_preference == "new") o.lift.plane_preference = PlanePreference::kNew;
  else throw InvalidArgument("--plane-preference '" + c.plane_preference + "': expected old or new");
  o.filter.redundancy_rule = ParseRedundancyRule(c.redundancy);
  const json summary = RunTessellateJob(job, c.out);
  PrintTessellateSummary(summary, stdout);
  std::printf("  %-34s %s, %s\n", "wrote", (fs::path(c.out) / "fused.ply").string().c_str(),
              (fs::path(c.out) / "summary.json").string().c_str());
}

}  // namespace

Command RegisterTessellate(CLI::App& app) {
  auto c = std::make_shared<TessellateCliOptions>();
  auto& o = c->o;
  app.add_option("--depth", c->depth, "Folder of depth maps <stem>.depth.bin or <stem>.pfm (+ <stem>.conf.bin)")
      ->required();
  app.add_option("--images", c->images, "Folder of the frames (vertex colours; pose pairing)")->required();
  app.add_option("--poses", c->poses, "Pose source: colmap:DIR, par:FILE or projmatrix:DIR")->required();
  app.add_option("--out", c->out, "Output folder: frames/<stem>.ply, fused.ply, summary.json")->required();
  app.add_option("--fusion", c->fusion,
                 "lift, filter (view-centred filtering), volume (signed-distance volume, one surface), graphcut (Delaunay "
                 "tetrahedra labelled by a visibility graph cut, one closed surface) or none (union)")
      ->capture_default_str();
  app.add_option("--every", c->every, "Reference frames: every k-th posed image")->capture_default_str();
  app.add_option("--first", c->first, "Index of the first reference frame")->capture_default_str();
  app.add_option("--max-frames", c->max_frames, "At most this many reference frames (-1 = all)")->capture_default_str();
  app.add_flag("--no-frame-meshes", c->no_frame_meshes, "Do not write frames/<stem>.ply");
  app.add_flag("--ascii", c->ascii, "Write ascii PLY");
  app.add_flag("--fate-images", c->fate_images,
               "Write frames/<stem>.fate.png: triangles coloured by fate (kept green, redundant blue, occluded "
               "magenta, unreliable orange, dropped by RTDQT red)");
  app.add_option("--duplication", c->duplication,
                 "Also measure the duplicated surface of the fused mesh at these tolerances (scene units)")
      ->delimiter(',');
  // RTDQT
  app.add_option("--q0", o.rtdqt.q0, "RTDQT: side of the coarsest squares (pixels)")->capture_default_str();
  app.add_option("--max-generation", o.rtdqt.max_generation, "RTDQT: maximum generation g_max")->capture_default_str();
  app.add_option("--split", c->split, "RTDQT split criterion: range (thesis) or planarity")->capture_default_str();
  app.add_option("--split-eps", o.rtdqt.split_eps, "RTDQT: eps of (dmax-dmin)/(dmin+d~) > eps")->capture_default_str();
  app.add_option("--split-offset", o.rtdqt.split_offset, "RTDQT: d~ (scene units)")->capture_default_str();
  app.add_option("--planarity-eps", o.rtdqt.planarity_eps, "RTDQT planarity criterion: relative deviation")
      ->capture_default_str();
  app.add_option("--jump-eps", o.rtdqt.jump_eps, "RTDQT: drop triangles deviating from their plane by more (relative)")
      ->capture_default_str();
  app.add_option("--relocation", o.rtdqt.relocation, "RTDQT: relocation window / finest leg (0 = off, <= 0.35)")
      ->capture_default_str();
  app.add_flag("--fill-holes", o.rtdqt.fill_holes, "RTDQT: vertices without depth take the median of their window");
  // LIFT
  app.add_option("--window", o.lift.window, "LIFT: previous reference frames tested against")->capture_default_str();
  app.add_option("--lift-eps", o.lift.eps, "LIFT: eps of |delta| < eps d")->capture_default_str();
  app.add_option("--tau-occluded", o.lift.tau_occluded, "LIFT: delete when o/a exceeds")->capture_default_str();
  app.add_option("--tau-redundant", o.lift.tau_redundant, "LIFT: delete when (o+r)/a exceeds")->capture_default_str();
  app.add_option("--pixel-stride", o.lift.pixel_stride, "LIFT: test every n-th pixel in x and y")->capture_default_str();
  app.add_flag("--planes", o.lift.dominant_planes, "LIFT: dominant planes (RANSAC) before the test");
  app.add_option("--plane-tolerance", o.lift.planes.tolerance, "LIFT planes: inlier distance / median depth")
      ->capture_default_str();
  app.add_option("--plane-preference", c->plane_preference, "LIFT planes: old (prefer old plane triangles) or new")
      ->capture_default_str();
  app.add_flag("--fuse-vertices", o.vertex_fusion.enabled, "LIFT: fuse new vertices with close old ones");
  app.add_option("--fuse-eps", o.vertex_fusion.eps, "LIFT vertex fusion: distance / depth")->capture_default_str();
  // Filter
  app.add_option("--neighbours", o.filter.neighbours, "Filter: N(i) = frames i-k..i+k of the posed sequence")
      ->capture_default_str();
  app.add_option("--alpha0", o.filter.reliability_deg, "Filter: reliability angle (degrees)")->capture_default_str();
  app.add_option("--u0", o.filter.u0, "Filter: uncertainty ratio")->capture_default_str();
  app.add_option("--sigma-px", o.filter.sigma_px, "Filter: angle error in pixels")->capture_default_str();
  app.add_flag("!--no-visibility", o.filter.visibility, "Filter: ignore visibility in the uncertainty test (paper)");
  app.add_flag("!--no-redundancy", o.filter.redundancy, "Filter: skip the redundancy filter");
  app.add_option("--redundancy", c->redundancy,
                 "Filter: redundant = other models cover the triangle (cover) or touch its neighbourhood (touch, the "
                 "paper's literal rule; erodes)")
      ->capture_default_str();
  // Volume
  app.add_option("--voxel-px", o.volume.voxel_px, "Volume: voxel side in pixels at the first frame's median depth")
      ->capture_default_str();
  app.add_option("--voxel-size", o.volume.voxel_size, "Volume: voxel side in scene units (0 = from --voxel-px)")
      ->capture_default_str();
  app.add_option("--truncation", o.volume.truncation_voxels, "Volume: truncation distance in voxels")
      ->capture_default_str();
  app.add_option("--min-weight", o.volume.min_weight, "Volume: observations a voxel needs to take part in the surface")
      ->capture_default_str();
  app.add_option("--confidence-full", o.volume.confidence_full,
                 "Volume: depth confidence that counts as one whole observation (0 = ignore confidence)")
      ->capture_default_str();
  app.add_option("--max-jump", o.volume.max_jump, "Volume: largest signed-distance step across a surface edge (2 = off)")
      ->capture_default_str();
  app.add_flag("!--no-carve", o.volume.carve, "Volume: do not erase surfaces that other frames look through");
  // Graph cut
  app.add_option("--gc-stride", o.graph_cut.pixel_stride, "Graph cut: every k-th depth pixel in x and y is a point")
      ->capture_default_str();
  app.add_option("--gc-merge-depth", o.graph_cut.merge_depth,
                 "Graph cut: a depth sample joins an older point within this relative depth (0 = never)")
      ->capture_default_str();
  app.add_option("--gc-min-views", o.graph_cut.min_views, "Graph cut: points seen by fewer frames are dropped")
      ->capture_default_str();
  app.add_option("--gc-max-points", o.graph_cut.max_points, "Graph cut: at most this many points (a uniform subset)")
      ->capture_default_str();
  app.add_option("--gc-sigma-px", o.graph_cut.sigma_px,
                 "Graph cut: free-space weights fade within this many pixel footprints of a point")
      ->capture_default_str();
  app.add_option("--gc-inside-px", o.graph_cut.inside_px,
                 "Graph cut: cells up to this many footprints behind a point are tied to inside")
      ->capture_default_str();
  app.add_option("--gc-smoothness", o.graph_cut.smoothness, "Graph cut: cost of a cut triangle, in observations")
      ->capture_default_str();
  app.add_option("--gc-max-edge-px", o.graph_cut.max_edge_px,
                 "Graph cut: drop triangles with an edge longer than this many footprints (0 = keep all)")
      ->capture_default_str();
  app.add_flag("!--gc-keep-back-faces", o.graph_cut.visible_faces_only,
               "Graph cut: keep triangles that no camera sees from the front");
  app.add_option("--gc-min-view-cos", o.graph_cut.min_view_cos,
                 "Graph cut: drop triangles that no camera of their vertices sees at an angle with a larger cosine "
                 "to the normal (grazing tents; 0 = only back faces)")
      ->capture_default_str();
  app.add_option("--gc-grazing-edge-px", o.graph_cut.grazing_edge_px,
                 "Graph cut: --gc-min-view-cos applies to triangles with an edge longer than this many footprints")
      ->capture_default_str();
  app.add_option("--gc-border-px", o.graph_cut.border_px,
                 "Graph cut: depth pixels this close to the image border give no point")
      ->capture_default_str();
  // Clean-up
  app.add_flag("--clean", o.clean, "Clean the fused mesh: small components, small holes, decimation");
  app.add_option("--min-component", o.cleanup.min_component_fraction,
                 "Clean: drop components below this fraction of the area")
      ->capture_default_str();
  app.add_option("--max-hole-edges", o.cleanup.max_hole_edges, "Clean: fill holes of at most this many edges (0 = off)")
      ->capture_default_str();
  app.add_option("--max-faces", o.cleanup.max_faces, "Clean: decimate to at most this many faces (0 = no budget)")
      ->capture_default_str();
  app.add_option("--max-error", o.cleanup.max_error, "Clean: decimation moves the surface by at most this (0 = no bound)")
      ->capture_default_str();
  app.footer(
      "Examples:\n"
      "  video2mesh tessellate --depth data/urban/depth --images data/urban/images --poses colmap:data/urban/sparse \\\n"
      "      --out out/tess-lift --fusion lift\n"
      "  video2mesh tessellate ... --fusion filter --neighbours 2\n"
      "  video2mesh tessellate ... --fusion volume --clean --max-faces 150000\n"
      "  video2mesh tessellate ... --fusion graphcut --clean --max-faces 150000\n"
      "Depth maps without any depth are skipped with a warning; a missing depth map is an error.");
  return [c] { Run(*c); };
}

}  // namespace v2m::cli
