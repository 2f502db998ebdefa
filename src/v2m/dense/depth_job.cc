#include "v2m/dense/depth_job.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/core/interrupt.h"
#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"
#include "v2m/core/progress.h"
#include "v2m/core/projection.h"
#include "v2m/dense/depth_consistency.h"
#include "v2m/dense/multiview_input.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/ply.h"

namespace v2m::dense {

namespace fs = std::filesystem;
using nlohmann::json;

ConsistencyMode ParseConsistencyMode(const std::string& text) {
  if (text == "off") return ConsistencyMode::kOff;
  if (text == "report") return ConsistencyMode::kReport;
  if (text == "filter") return ConsistencyMode::kFilter;
  throw InvalidArgument("consistency '" + text + "': expected off, report or filter");
}

const char* ToString(ConsistencyMode mode) {
  switch (mode) {
    case ConsistencyMode::kOff: return "off";
    case ConsistencyMode::kReport: return "report";
    case ConsistencyMode::kFilter: return "filter";
  }
  return "?";
}

DepthJobLayout DepthJobLayout::Separate(const fs::path& out, bool points) {
  return {out / "depth", out / "preview", points ? out / "points" : fs::path(), out / "depth.json"};
}

DepthJobLayout DepthJobLayout::Flat(const fs::path& dir) { return {dir, dir, {}, dir / "depth.json"}; }

namespace {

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

void WriteOutputs(const DepthJobLayout& layout, const std::string& stem, const DepthMap& depth, const Mat34d& P,
                  const cv::Mat& image) {
  fs::create_directories(layout.depth_dir);
  io::WriteDepthMap(layout.depth_dir / (stem + ".depth.bin"), depth);
  io::WriteConfidenceMap(layout.depth_dir / (stem + ".conf.bin"), depth);
  fs::create_directories(layout.preview_dir);
  io::WriteDepthPreview(layout.preview_dir / (stem + ".png"), depth);
  if (!layout.points_dir.empty()) {
    fs::create_directories(layout.points_dir);
    io::WritePly(layout.points_dir / (stem + ".ply"), DensePoints(depth, P, image));
  }
}

json FrameJson(const std::string& stem, const MultiViewResult& r, const std::vector<std::string>& stems,
               MultiViewMode mode) {
  json n = json::array();
  for (int k : r.subsequence.neighbours) n.push_back(stems[k]);
  json j = {{"frame", stem},
          {"neighbours", n},
          {"d_min", r.range.d_min},
          {"d_max", r.range.d_max},
          {"range_from_points", r.range.from_points},
          {"sparse_points", r.sparse_points},
          {"labels", r.S + 1},
          {"window", r.window},
          {"p1", r.p1},
          {"p2", r.p2},
          {"triangles", r.triangles},
          {"consistent_triangles", r.consistent_triangles},
          {"corrected_triangles", r.corrected_triangles},
          {"snapped_pixels", r.snapped_pixels},
          {"density", r.depth.Density()},
          {"mode", MultiViewModeName(mode)},
          {"pairwise_maps", r.pairwise_maps},
          {"evaluated_share", r.evaluated_share},
          {"costs", r.recomputed_costs ? "recomputed" : "stored"},
          {"volume_bytes", r.volume_bytes},
          {"peak_bytes", r.peak_bytes},
          {"seconds", {{"sweep", r.seconds_sweep}, {"prior", r.seconds_prior}, {"optimise", r.seconds_optimise},
                       {"total", r.seconds_total}}},
          {"cpu_seconds", {{"sweep", r.cpu_seconds_sweep}, {"prior", r.cpu_seconds_prior},
                           {"optimise", r.cpu_seconds_optimise}, {"total", r.cpu_seconds_total}}},
          {"warnings", r.warnings}};
  if (!r.gains.empty()) j["exposure_gains"] = r.gains;
  return j;
}

// The neighbours' maps of this run that exist (skipped frames have none).
std::vector<NeighbourDepth> NeighbourMaps(const LoadedSequence& seq, const std::vector<DepthMap>& depth,
                                         const std::vector<int>& neighbours) {
  std::vector<NeighbourDepth> n;
  for (int k : neighbours)
    if (!depth[k].empty()) n.push_back({&depth[k], seq.input.frames[k].P});
  return n;
}

// Agreement of every reference frame with its neighbours' depth maps of this
// run; with kFilter, rewrites the maps without the unconfirmed pixels.
void CheckConsistency(const DepthJobOptions& o, const DepthJobLayout& layout, const LoadedSequence& seq,
                      const std::vector<int>& frames, const std::vector<DepthMap>& depth,
                      const std::vector<std::vector<int>>& neighbours, json& summary) {
  long long checks = 0, agreements = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int f = frames[i];
    if (depth[f].empty()) continue;  // skipped
    const std::vector<NeighbourDepth> n = NeighbourMaps(seq, depth, neighbours[f]);
    if (n.empty()) continue;
    std::vector<std::uint8_t> agree, checked;
    const AgreementStats s = NeighbourAgreement(depth[f], seq.input.frames[f].P, n, o.tolerance, &agree, &checked);
    checks += s.pair_checks, agreements += s.pair_agreements;
    summary[i]["agreement"] = {{"tolerance", o.tolerance}, {"pair_checks", s.pair_checks},
                               {"pair_agreements", s.pair_agreements}, {"fraction", s.Fraction()},
                               {"pixels_checked", s.checked}, {"pixels_confirmed", s.agreed}};
    if (o.consistency == ConsistencyMode::kFilter) {
      DepthMap filtered = depth[f];
      summary[i]["agreement"]["removed"] = RemoveUnconfirmed(filtered, agree, checked);
      WriteOutputs(layout, seq.stems[f], filtered, seq.input.frames[f].P, seq.input.images[f]);
    }
  }
  if (checks)
    V2M_LOG_INFO("depth: {:.2f} % of {} (pixel, neighbour) checks agree within {:g} %", 100.0 * agreements / checks,
                 checks, 100 * o.tolerance);
}

// The world planes (world_plane.h) of all frames' planes, then each filled
// map's segments given theirs. A pixel that took a world plane's depth
// leaves `filled`, so the check does not revert it: the plane is the
// agreement of many frames already, while the neighbours that check it share
// the wrong patches (interior, frame 45, with the reverts: 91 % of the wrong
// wall pixels of its largest segment kept their wrong depth).
// Parallel over frames as the fill: each frame changes only its own map.
void FillWorldPlanesOfAll(const DepthJobOptions& o, const LoadedSequence& seq, const std::vector<int>& frames,
                          const std::vector<std::vector<PlaneHypothesis>>& hypotheses, const PlaneFillOptions& fill,
                          std::vector<DepthMap>& depth, std::vector<std::vector<std::uint8_t>>& filled,
                          json& summary) {
  std::vector<PlaneHypothesis> all;  // in frame order: the clustering is deterministic
  for (const auto& h : hypotheses) all.insert(all.end(), h.begin(), h.end());
  const std::vector<WorldPlane> planes = ClusterWorldPlanes(all, o.world_plane_options);
  std::vector<WorldFillStats> stats(frames.size());
  Progress progress("depth: world planes", static_cast<std::int64_t>(frames.size()));  // most of the pass's time
  ParallelFor(0, static_cast<std::int64_t>(frames.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      ThrowIfInterrupted();
      const int f = frames[static_cast<std::size_t>(i)];
      if (!depth[f].empty()) {
        std::vector<std::uint8_t> on_plane(filled[f].size(), 0);
        stats[static_cast<std::size_t>(i)] = ApplyWorldPlanes(seq.input.images[f], seq.input.frames[f].P, planes,
                                                              depth[f], o.world_plane_options, fill, &on_plane);
        for (std::size_t p = 0; p < on_plane.size(); ++p)
          if (on_plane[p]) filled[f][p] = 0;
      }
      progress.Advance();
    }
  });
  progress.Finish();
  long long snapped = 0, replaced = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (depth[frames[i]].empty()) continue;
    const WorldFillStats& s = stats[i];
    summary[i]["plane_fill"]["world"] = {{"assigned_segments", s.assigned_segments}, {"snapped", s.snapped},
                                         {"replaced", s.replaced}};
    snapped += s.snapped, replaced += s.replaced;
  }
  V2M_LOG_INFO("depth: {} world planes from {} frame planes; {} depths snapped onto them, {} flat pixels replaced",
               planes.size(), all.size(), snapped, replaced);
}

// Filled pixels that some neighbour's filled map checks but none confirms
// take their own depth back; returns how many.
long long RevertContradicted(const DepthJobOptions& o, const LoadedSequence& seq, const std::vector<int>& frames,
                             const std::vector<DepthMap>& raw, const std::vector<std::vector<std::uint8_t>>& filled,
                             const std::vector<std::vector<int>>& neighbours, std::vector<DepthMap>& depth,
                             json& summary) {
  // Agreement of the filled maps first (all of them), then the reverts.
  std::vector<std::vector<std::uint8_t>> agree(depth.size()), checked(depth.size());
  ParallelFor(0, static_cast<std::int64_t>(frames.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      ThrowIfInterrupted();
      const int f = frames[static_cast<std::size_t>(i)];
      if (!depth[f].empty())
        NeighbourAgreement(depth[f], seq.input.frames[f].P, NeighbourMaps(seq, depth, neighbours[f]), o.tolerance,
                           &agree[f], &checked[f]);
    }
  });
  long long reverted = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int f = frames[i];
    if (depth[f].empty()) continue;
    long long n = 0;
    for (std::size_t p = 0; p < filled[f].size(); ++p)
      if (filled[f][p] && checked[f][p] > 0 && agree[f][p] == 0) {
        depth[f].depth()[p] = raw[f].depth()[p];
        depth[f].confidence()[p] = raw[f].confidence()[p];
        ++n;
      }
    summary[i]["plane_fill"]["reverted"] = n;
    reverted += n;
  }
  return reverted;
}

// The plane fill of every computed map from the raw maps' confirmations,
// optionally the world planes, then, with the check, the reverts. Frames are
// independent in each pass (each reads only the raw maps, or only its own
// map, or only the filled ones in the check) and the fill seeds its RANSAC
// per segment, so running them in parallel gives the same maps for any
// thread count. Memory per frame, on top of the maps themselves: the raw
// copy, the filled masks, the check's counts and (world planes) the
// hypotheses, 11·W·H + 24·support_samples·planes bytes
// (docs/dense_multiview.md, "World planes").
void FillPlanesOfAll(const DepthJobOptions& o, const LoadedSequence& seq, const std::vector<int>& frames,
                     std::vector<DepthMap>& depth, const std::vector<std::vector<int>>& neighbours, json& summary) {
  const std::vector<DepthMap> raw = depth;
  PlaneFillOptions fill = o.plane_fill_options;
  fill.fill_holes = !(o.multiview.min_contrast > 0);  // textureless pixels declared no data stay empty
  std::vector<std::vector<std::uint8_t>> filled(depth.size());
  std::vector<PlaneFillStats> stats(frames.size());
  std::vector<std::vector<PlaneHypothesis>> hypotheses(frames.size());
  const int samples = o.world_plane_options.support_samples;
  const auto count = static_cast<std::int64_t>(frames.size());
  Progress progress("depth: plane fill", count);
  ParallelFor(0, count, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      ThrowIfInterrupted();  // Ctrl-C stops the pass between frames too
      const auto u = static_cast<std::size_t>(i);
      const int f = frames[u];
      if (!raw[f].empty()) {
        std::vector<std::uint8_t> agree;
        NeighbourAgreement(raw[f], seq.input.frames[f].P, NeighbourMaps(seq, raw, neighbours[f]), o.tolerance,
                           &agree);
        std::vector<std::vector<PixelDepth>> support;
        stats[u] = FillPlanes(seq.input.images[f], agree, depth[f], fill, &filled[f],
                              o.world_planes ? &support : nullptr, samples);
        for (const auto& s : support) {
          PlaneHypothesis h = HypothesisFromSupport(f, seq.input.frames[f].P, s);
          if (!h.points.empty()) hypotheses[u].push_back(std::move(h));
        }
      }
      progress.Advance();
    }
  });
  progress.Finish();
  long long total_filled = 0, reverted = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (raw[frames[i]].empty()) continue;
    const PlaneFillStats& s = stats[i];
    summary[i]["plane_fill"] = {{"segments", s.segments}, {"planar_segments", s.planar_segments},
                                {"planes", s.planes},     {"filled", s.filled},
                                {"overridden", s.overridden}, {"snapped", s.snapped}};
    total_filled += s.filled + s.overridden;
  }
  if (o.world_planes) FillWorldPlanesOfAll(o, seq, frames, hypotheses, fill, depth, filled, summary);
  if (o.plane_fill_check) reverted = RevertContradicted(o, seq, frames, raw, filled, neighbours, depth, summary);
  V2M_LOG_INFO("depth: plane fill: {} pixels filled, {} of them reverted by the neighbours' check", total_filled,
               reverted);
}

}  // namespace

json RunDepthJob(const DepthJobOptions& o, const DepthJobLayout& layout) {
  o.multiview.Check();
  if (!(o.tolerance > 0)) throw InvalidArgument("depth: the consistency tolerance must be > 0");
  if (o.plane_fill) o.plane_fill_options.Check();
  if (o.plane_fill && o.world_planes) o.world_plane_options.Check();
  const LoadedSequence seq = LoadSequence(o.images, o.poses);
  if (o.every < 1) throw InvalidArgument("depth: every must be >= 1");
  std::vector<int> frames;
  const std::vector<int> listed = ParseFrameList(o.frames, seq.stems);
  for (std::size_t i = 0; i < listed.size(); i += static_cast<std::size_t>(o.every)) frames.push_back(listed[i]);
  std::vector<DepthMap> depth(seq.stems.size());
  std::vector<std::vector<int>> neighbours(seq.stems.size());
  json summary = json::array();
  Progress progress("depth", static_cast<std::int64_t>(frames.size()));
  std::string first_failure;
  std::size_t computed = 0;
  for (int f : frames) {
    MultiViewResult r;
    try {
      r = ComputeDepthMap(seq.input, f, o.multiview);
    } catch (const GeometryError& e) {
      // A frame without usable neighbours or depth range: the others still
      // make a model. Only when every frame fails is it the input's fault.
      if (frames.size() == 1) throw;
      V2M_LOG_WARN("depth {}: skipped: {}", seq.stems[f], e.what());
      if (first_failure.empty()) first_failure = e.what();
      summary.push_back({{"frame", seq.stems[f]}, {"skipped", e.what()}});
      progress.Advance();
      continue;
    }
    ++computed;
    for (const std::string& w : r.warnings) V2M_LOG_WARN("{}", w);
    V2M_LOG_INFO("depth {}: {} neighbours, depths [{:.4g}, {:.4g}], {} labels, density {:.1f} %, {:.2f} s",
                 seq.stems[f], r.subsequence.neighbours.size(), r.range.d_min, r.range.d_max, r.S + 1,
                 100 * r.depth.Density(), r.seconds_total);
    // Written as each frame finishes (so a long stage shows its progress on
    // disk), and again after the plane fill when it is on.
    WriteOutputs(layout, seq.stems[f], r.depth, seq.input.frames[f].P, seq.input.images[f]);
    summary.push_back(FrameJson(seq.stems[f], r, seq.stems, o.multiview.mode));
    depth[f] = r.depth;
    neighbours[f] = r.subsequence.neighbours;
    progress.Advance();
    ThrowIfInterrupted();  // core/interrupt.h: Ctrl-C stops between frames
  }
  progress.Finish();
  if (computed == 0)
    throw GeometryError("depth: no reference frame gave a depth map; the first failure: " + first_failure);
  if (o.plane_fill) {
    FillPlanesOfAll(o, seq, frames, depth, neighbours, summary);
    ThrowIfInterrupted();
    for (int f : frames)
      if (!depth[f].empty()) WriteOutputs(layout, seq.stems[f], depth[f], seq.input.frames[f].P, seq.input.images[f]);
  }
  if (o.consistency != ConsistencyMode::kOff) CheckConsistency(o, layout, seq, frames, depth, neighbours, summary);
  const std::string text = summary.dump(1);
  WriteFileAtomically(layout.summary, [&](std::ostream& s) { s << text << '\n'; }, false);
  return summary;
}

}  // namespace v2m::dense
