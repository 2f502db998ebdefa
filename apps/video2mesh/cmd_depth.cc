// `video2mesh depth`: multi-view depth maps of reference frames (dissertation
// Sec. 4.5.3; src/v2m/dense/multiview.h, docs/dense_multiview.md).
//
//   OUT/depth/<stem>.depth.bin   depth along the optical axis, COLMAP float
//                                layout, 0 = none (read by `video2mesh eval depth`)
//   OUT/depth/<stem>.conf.bin    confidence in [0, 1]
//   OUT/preview/<stem>.png       coloured inverse-depth preview
//   OUT/points/<stem>.ply        the frame's dense points with colours and
//                                confidences (the frame is the file's stem)
//   OUT/depth.json               per frame: neighbours, range, S, penalties,
//                                times, neighbour agreement
#include "commands.h"

#include "v2m/core/error.h"
#include "v2m/dense/depth_job.h"

#include <cstdio>
#include <memory>

namespace v2m::cli {

namespace {

struct DepthCliOptions {
  std::string images, poses, out, frames = "all", method = "sgm", cost = "sad", prior = "on", consistency = "report",
              range;
  int neighbours = 6, paths = 8, labels = 0, window = 3;
  double tolerance = 0.01;
  bool no_points = false;
  dense::MultiViewOptions o;
};

void Run(const DepthCliOptions& c) {
  dense::DepthJobOptions job;
  job.images = c.images;
  job.poses = c.poses;
  job.frames = c.frames;
  job.tolerance = c.tolerance;
  job.consistency = dense::ParseConsistencyMode(c.consistency);
  dense::MultiViewOptions& o = job.multiview;
  o = c.o;
  o.method = dense::ParseMultiViewMethod(c.method);
  o.sweep.cost = dense::ParseSweepCost(c.cost);
  o.sweep.window = c.window;
  o.subsequence.neighbours = c.neighbours;
  o.paths = c.paths;
  o.labels = c.labels;
  if (c.prior != "on" && c.prior != "off") throw InvalidArgument("--prior must be on or off");
  o.prior = c.prior == "on";
  if (!c.range.empty()) {
    double a = 0, b = 0;
    char colon = 0, extra = 0;
    if (std::sscanf(c.range.c_str(), "%lf%c%lf%c", &a, &colon, &b, &extra) != 3 || colon != ':')
      throw InvalidArgument("--depth-range '" + c.range + "': expected MIN:MAX");
    o.depth_range = std::make_pair(a, b);
  }
  dense::RunDepthJob(job, dense::DepthJobLayout::Separate(c.out, !c.no_points));
}

}  // namespace

Command RegisterDepth(CLI::App& app) {
  auto c = std::make_shared<DepthCliOptions>();
  app.add_option("--images", c->images, "Folder of the frames")->required();
  app.add_option("--poses", c->poses, "Pose source: colmap:DIR (with sparse points), par:FILE, projmatrix:DIR")->required();
  app.add_option("--out", c->out, "Output folder (depth/, preview/, points/, depth.json)")->required();
  app.add_option("--frames", c->frames, "Reference frames: all, or indices, ranges a-b and stems, comma-separated")
      ->capture_default_str();
  app.add_option("--method", c->method, "local, dp or sgm")->capture_default_str();
  app.add_option("--neighbours", c->neighbours, "Neighbours K per reference frame")->capture_default_str();
  app.add_option("--paths", c->paths, "SGM paths: 8 or 16")->capture_default_str();
  app.add_option("--max-angle", c->o.subsequence.max_angle_deg, "Largest angle between a neighbour's and the reference's optical axes (degrees)")
      ->capture_default_str();
  app.add_option("--max-baseline", c->o.subsequence.max_baseline_ratio, "Largest neighbour baseline / scene depth")
      ->capture_default_str();
  app.add_option("--cost", c->cost, "sad (truncated), zncc or census")->capture_default_str();
  app.add_option("--window", c->window, "Matching window side (odd, 1 ... 9)")->capture_default_str();
  app.add_option("--labels", c->labels, "Depth label count S (0 = longest epipolar segment)")->capture_default_str();
  app.add_option("--max-labels", c->o.max_labels, "Upper bound of the automatic S")->capture_default_str();
  app.add_option("--prior", c->prior, "Triangulation prior of the sparse points: on or off")->capture_default_str();
  app.add_option("--depth-range", c->range, "MIN:MAX instead of the range from the sparse points");
  app.add_option("--truncation", c->o.sweep.sad_truncation, "SAD truncation eps_max (grey levels)")->capture_default_str();
  app.add_option("--aggregation-b", c->o.sweep.aggregation.b,
                 "Occlusion-robust view aggregation (4.20): weight b of each further agreeing view")
      ->capture_default_str();
  app.add_option("--k0", c->o.sweep.aggregation.k0,
                 "(4.20): a label needs more than K0 agreeing views (K0 = 0 from --single-view-neighbours neighbours on)")
      ->capture_default_str();
  app.add_option("--aggregation-accept", c->o.sweep.aggregation.accept,
                 "(4.20): a view agrees when its normalised cost is below this (0 ... 1]")
      ->capture_default_str();
  app.add_option("--p1", c->o.p1, "SGM/DP penalty lambda1 (0 = automatic)")->capture_default_str();
  app.add_option("--p2", c->o.p2, "SGM/DP penalty lambda2 (0 = 2 lambda1)")->capture_default_str();
  app.add_option("--amplitude", c->o.prior_options.amplitude, "Prior amplitude A (cost units, 1024 = cost 1)")
      ->capture_default_str();
  app.add_option("--sigma", c->o.prior_options.sigma, "Prior decay sigma (pixels)")->capture_default_str();
  app.add_option("--gamma", c->o.prior_options.gamma, "Share of consistent pixels that makes a triangle consistent")
      ->capture_default_str();
  app.add_flag("--snap", c->o.prior_options.snap,
               "Consistent triangles take the depth interpolated from their vertices (off by default: the sparse "
               "points' noise then enters the depth map)");
  app.add_flag("--colour-correction", c->o.prior_options.colour_correction,
               "Give inconsistent triangles the plane of a similar-coloured consistent neighbour");
  app.add_option("--consistency", c->consistency,
                 "Check against the neighbours' depth maps of this run: off, report, filter (drop unconfirmed)")
      ->capture_default_str();
  app.add_option("--tolerance", c->tolerance, "Relative depth tolerance of the consistency check")->capture_default_str();
  app.add_option("--min-contrast", c->o.min_contrast,
                 "No depth where the 5x5 grey-level std is below this (0 = off; e.g. 4 for a black background)")
      ->capture_default_str();
  app.add_option("--range-from-sweep", c->o.range_from_sweep,
                 "Without sparse points, narrow the depth range from the optical axes by a coarse sweep: on or off")
      ->transform(CLI::CheckedTransformer(std::map<std::string, bool>{{"on", true}, {"off", false}}))
      ->default_str("on");
  app.add_option("--exposure-gain", c->o.exposure_gain,
                 "SAD: scale each neighbour by its exposure gain relative to the reference, measured on the shared "
                 "sparse points: on or off")
      ->transform(CLI::CheckedTransformer(std::map<std::string, bool>{{"on", true}, {"off", false}}))
      ->default_str("on");
  app.add_option("--lambda-factor", c->o.lambda_factor,
                 "Automatic penalties: lambda1 = factor x the 0.9-quantile of C1, lambda2 = 2 lambda1")
      ->capture_default_str();
  app.add_option("--few-views-lambda-factor", c->o.few_views_lambda_factor,
                 "The factor instead, for a volume of at most 3 neighbours (0 = --lambda-factor always)")
      ->capture_default_str();
  app.add_option("--few-views-window", c->o.few_views_window,
                 "The matching window instead, for a volume of at most 3 neighbours (0 = --window always)")
      ->capture_default_str();
  app.add_option("--single-view-neighbours", c->o.single_view_neighbours,
                 "From this many neighbours on, a label one neighbour alone supports is not rejected (K0 = 0; 0 = never)")
      ->capture_default_str();
  app.add_option("--fill-border", c->o.fill_border,
                 "The frame the matching window cannot cover takes the nearest depth: on or off")
      ->transform(CLI::CheckedTransformer(std::map<std::string, bool>{{"on", true}, {"off", false}}))
      ->default_str("on");
  app.add_option("--label-window", c->o.label_window,
                 "Evaluate each pixel only within the labels of its prior triangle +- this many (0 = all labels)")
      ->capture_default_str();
  app.add_option("--cost-storage", c->o.cost_storage,
                 "SGM data costs: stored (one volume, fastest), recomputed (band by band in each SGM sweep: about "
                 "half the memory, the sweep twice) or auto (recomputed above --recompute-above-mib) [auto]")
      ->transform(CLI::CheckedTransformer(std::map<std::string, dense::CostStorage>{
          {"stored", dense::CostStorage::kStored},
          {"recomputed", dense::CostStorage::kRecomputed},
          {"auto", dense::CostStorage::kAuto}}));
  app.add_option("--recompute-above-mib", c->o.recompute_above_mib,
                 "With --cost-storage auto: recompute when the cost volume would exceed this many MiB")
      ->capture_default_str();
  app.add_option("--mode", c->o.mode,
                 "volume (one cost volume over all views, Sec. 4.5.3) or median (median of the K pairwise depth maps, "
                 "Sec. 4.5.2) [volume]")
      ->transform(CLI::CheckedTransformer(std::map<std::string, dense::MultiViewMode>{
          {"volume", dense::MultiViewMode::kVolume}, {"median", dense::MultiViewMode::kPairwiseMedian}}));
  app.add_option("--min-pairs", c->o.fusion.min_inliers,
                 "Median mode: pairwise depths that must agree (0 = max(2, ceil(K/3)))")
      ->capture_default_str();
  app.add_option("--fusion-tolerance", c->o.fusion.epsilon,
                 "Median mode: relative tolerance of an agreeing pairwise depth")
      ->capture_default_str();
  app.add_flag("--no-points", c->no_points, "Do not write points/<stem>.ply");
  app.footer(
      "Example:\n"
      "  video2mesh synth --out /tmp/urban --frames 7 --size 320x240\n"
      "  video2mesh depth --images /tmp/urban/images --poses colmap:/tmp/urban/sparse --out /tmp/urban-mv\n"
      "  video2mesh eval depth --gt /tmp/urban --depth /tmp/urban-mv/depth");
  return [c] { Run(*c); };
}

}  // namespace v2m::cli
