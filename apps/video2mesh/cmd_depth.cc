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

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/progress.h"
#include "v2m/dense/depth_consistency.h"
#include "v2m/dense/multiview_input.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/ply.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

namespace v2m::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct DepthCliOptions {
  std::string images, poses, out, frames = "all", method = "sgm", cost = "sad", prior = "on", consistency = "report",
              range;
  int neighbours = 6, paths = 8, labels = 0, window = 3;
  double tolerance = 0.01;
  bool no_points = false;
  dense::MultiViewOptions o;
};

PointCloud DensePoints(const DepthMap& depth, const Mat34d& P, const cv::Mat& image) {
  const ReferenceView ref(P);
  PointCloud cloud;
  for (int y = 0; y < depth.height(); ++y)
    for (int x = 0; x < depth.width(); ++x) {
      const float d = depth.at(x, y);
      if (!(d > 0)) continue;
      cloud.positions.push_back(ref.BackProject(Vec2d(x, y), d).cast<float>());
      const cv::Vec3b c = image.at<cv::Vec3b>(y, x);
      cloud.colors.emplace_back(c[2], c[1], c[0]);
      cloud.confidences.push_back(depth.confidence_at(x, y));
    }
  return cloud;
}

void WriteOutputs(const fs::path& out, const std::string& stem, const DepthMap& depth, const Mat34d& P,
                  const cv::Mat& image, bool points) {
  io::WriteDepthMap(out / "depth" / (stem + ".depth.bin"), depth);
  io::WriteConfidenceMap(out / "depth" / (stem + ".conf.bin"), depth);
  fs::create_directories(out / "preview");
  io::WriteDepthPreview(out / "preview" / (stem + ".png"), depth);
  if (points) {
    fs::create_directories(out / "points");
    io::WritePly(out / "points" / (stem + ".ply"), DensePoints(depth, P, image));
  }
}

json FrameJson(const std::string& stem, const dense::MultiViewResult& r, const std::vector<std::string>& stems) {
  json n = json::array();
  for (int k : r.subsequence.neighbours) n.push_back(stems[k]);
  return {{"frame", stem},
          {"neighbours", n},
          {"d_min", r.range.d_min},
          {"d_max", r.range.d_max},
          {"range_from_points", r.range.from_points},
          {"sparse_points", r.sparse_points},
          {"labels", r.S + 1},
          {"p1", r.p1},
          {"p2", r.p2},
          {"triangles", r.triangles},
          {"consistent_triangles", r.consistent_triangles},
          {"corrected_triangles", r.corrected_triangles},
          {"snapped_pixels", r.snapped_pixels},
          {"density", r.depth.Density()},
          {"peak_bytes", r.peak_bytes},
          {"seconds", {{"sweep", r.seconds_sweep}, {"prior", r.seconds_prior}, {"optimise", r.seconds_optimise},
                       {"total", r.seconds_total}}},
          {"warnings", r.warnings}};
}

void Run(const DepthCliOptions& c) {
  dense::MultiViewOptions o = c.o;
  o.method = dense::ParseMultiViewMethod(c.method);
  o.sweep.cost = dense::ParseSweepCost(c.cost);
  o.sweep.window = c.window;
  o.subsequence.neighbours = c.neighbours;
  o.paths = c.paths;
  o.labels = c.labels;
  if (c.prior != "on" && c.prior != "off") throw InvalidArgument("--prior must be on or off");
  o.prior = c.prior == "on";
  if (c.consistency != "off" && c.consistency != "report" && c.consistency != "filter")
    throw InvalidArgument("--consistency must be off, report or filter");
  if (!c.range.empty()) {
    double a = 0, b = 0;
    char colon = 0, extra = 0;
    if (std::sscanf(c.range.c_str(), "%lf%c%lf%c", &a, &colon, &b, &extra) != 3 || colon != ':')
      throw InvalidArgument("--depth-range '" + c.range + "': expected MIN:MAX");
    o.depth_range = std::make_pair(a, b);
  }
  o.Check();
  const dense::LoadedSequence seq = dense::LoadSequence(c.images, c.poses);
  const std::vector<int> frames = dense::ParseFrameList(c.frames, seq.stems);
  const fs::path out = c.out;
  std::vector<DepthMap> depth(seq.stems.size());
  std::vector<std::vector<int>> neighbours(seq.stems.size());
  json report = json::array();
  Progress progress("depth", static_cast<std::int64_t>(frames.size()));
  for (int f : frames) {
    const dense::MultiViewResult r = dense::ComputeDepthMap(seq.input, f, o);
    for (const std::string& w : r.warnings) V2M_LOG_WARN("{}", w);
    V2M_LOG_INFO("depth {}: {} neighbours, depths [{:.4g}, {:.4g}], {} labels, density {:.1f} %, {:.2f} s",
                 seq.stems[f], r.subsequence.neighbours.size(), r.range.d_min, r.range.d_max, r.S + 1,
                 100 * r.depth.Density(), r.seconds_total);
    WriteOutputs(out, seq.stems[f], r.depth, seq.input.frames[f].P, seq.input.images[f], !c.no_points);
    report.push_back(FrameJson(seq.stems[f], r, seq.stems));
    depth[f] = r.depth;
    neighbours[f] = r.subsequence.neighbours;
    progress.Advance();
  }
  progress.Finish();
  if (c.consistency != "off") {
    long long checks = 0, agreements = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const int f = frames[i];
      std::vector<dense::NeighbourDepth> n;
      for (int k : neighbours[f])
        if (!depth[k].empty()) n.push_back({&depth[k], seq.input.frames[k].P});
      if (n.empty()) continue;
      std::vector<std::uint8_t> agree, checked;
      const dense::AgreementStats s = dense::NeighbourAgreement(depth[f], seq.input.frames[f].P, n, c.tolerance, &agree, &checked);
      checks += s.pair_checks, agreements += s.pair_agreements;
      report[i]["agreement"] = {{"tolerance", c.tolerance}, {"pair_checks", s.pair_checks},
                                {"pair_agreements", s.pair_agreements}, {"fraction", s.Fraction()},
                                {"pixels_checked", s.checked}, {"pixels_confirmed", s.agreed}};
      if (c.consistency == "filter") {
        DepthMap filtered = depth[f];
        report[i]["agreement"]["removed"] = dense::RemoveUnconfirmed(filtered, agree, checked);
        WriteOutputs(out, seq.stems[f], filtered, seq.input.frames[f].P, seq.input.images[f], !c.no_points);
      }
    }
    if (checks)
      V2M_LOG_INFO("depth: {:.2f} % of {} (pixel, neighbour) checks agree within {:g} %", 100.0 * agreements / checks,
                   checks, 100 * c.tolerance);
  }
  const std::string text = report.dump(1);
  WriteFileAtomically(out / "depth.json", [&](std::ostream& s) { s << text << '\n'; }, false);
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
  app.add_option("--p1", c->o.p1, "SGM/DP penalty lambda1 (0 = automatic)")->capture_default_str();
  app.add_option("--p2", c->o.p2, "SGM/DP penalty lambda2 (0 = 2 lambda1)")->capture_default_str();
  app.add_option("--amplitude", c->o.prior_options.amplitude, "Prior amplitude A (cost units, 1024 = cost 1)")
      ->capture_default_str();
  app.add_option("--sigma", c->o.prior_options.sigma, "Prior decay sigma (pixels)")->capture_default_str();
  app.add_option("--gamma", c->o.prior_options.gamma, "Share of consistent pixels that makes a triangle consistent")
      ->capture_default_str();
  app.add_flag("--colour-correction", c->o.prior_options.colour_correction,
               "Give inconsistent triangles the plane of a similar-coloured consistent neighbour");
  app.add_option("--consistency", c->consistency,
                 "Check against the neighbours' depth maps of this run: off, report, filter (drop unconfirmed)")
      ->capture_default_str();
  app.add_option("--tolerance", c->tolerance, "Relative depth tolerance of the consistency check")->capture_default_str();
  app.add_option("--min-contrast", c->o.min_contrast,
                 "No depth where the 5x5 grey-level std is below this (0 = off; e.g. 4 for a black background)")
      ->capture_default_str();
  app.add_option("--lambda-factor", c->o.lambda_factor,
                 "Automatic penalties: lambda1 = factor x the 0.9-quantile of C1, lambda2 = 2 lambda1")
      ->capture_default_str();
  app.add_option("--label-window", c->o.label_window,
                 "Evaluate each pixel only within the labels of its prior triangle +- this many (0 = all labels)")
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
