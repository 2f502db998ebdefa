#include "v2m/dense/multiview.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/dense/border_fill.h"
#include "v2m/dense/depth_range_sweep.h"
#include "v2m/dense/disparity_filters.h"
#include "v2m/dense/exposure_gain.h"
#include "v2m/dense/peak_confidence.h"
#include "v2m/dense/sgm.h"
#include "v2m/dense/sweep_cost_source.h"
#include "v2m/dense/volume_optimiser.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

namespace v2m::dense {

MultiViewMethod ParseMultiViewMethod(const std::string& name) {
  if (name == "local") return MultiViewMethod::kLocal;
  if (name == "dp") return MultiViewMethod::kDp;
  if (name == "sgm") return MultiViewMethod::kSgm;
  throw InvalidArgument("unknown method '" + name + "' (expected local, dp or sgm)");
}

const char* MultiViewMethodName(MultiViewMethod method) {
  switch (method) {
    case MultiViewMethod::kLocal: return "local";
    case MultiViewMethod::kDp: return "dp";
    case MultiViewMethod::kSgm: return "sgm";
  }
  return "?";
}

MultiViewMode ParseMultiViewMode(const std::string& name) {
  if (name == "volume") return MultiViewMode::kVolume;
  if (name == "median" || name == "pairwise_median") return MultiViewMode::kPairwiseMedian;
  throw InvalidArgument("unknown multi-view mode '" + name + "' (expected volume or median)");
}

const char* MultiViewModeName(MultiViewMode mode) {
  return mode == MultiViewMode::kVolume ? "volume" : "median";
}

CostStorage ParseCostStorage(const std::string& name) {
  if (name == "stored") return CostStorage::kStored;
  if (name == "recomputed") return CostStorage::kRecomputed;
  if (name == "auto") return CostStorage::kAuto;
  throw InvalidArgument("unknown cost storage '" + name + "' (expected stored, recomputed or auto)");
}

const char* CostStorageName(CostStorage storage) {
  switch (storage) {
    case CostStorage::kStored: return "stored";
    case CostStorage::kRecomputed: return "recomputed";
    case CostStorage::kAuto: return "auto";
  }
  return "?";
}

bool RecomputesCosts(const MultiViewOptions& o, int width, int height, int labels) {
  if (o.method != MultiViewMethod::kSgm) return false;
  if (o.cost_storage != CostStorage::kAuto) return o.cost_storage == CostStorage::kRecomputed;
  const double mib = static_cast<double>(width) * height * PaddedLabels(labels) * 2 / (1024.0 * 1024.0);
  return mib > o.recompute_above_mib;
}

void MultiViewOptions::Check() const {
  subsequence.Check();
  range.Check();
  sweep.Check();
  prior_options.Check();
  fusion.Check();
  if (depth_range && !(depth_range->first > 0 && depth_range->second > depth_range->first &&
                       std::isfinite(depth_range->second)))
    throw InvalidArgument("depth range: need 0 < d_min < d_max");
  if (labels < 0 || labels > 4095) throw InvalidArgument("labels must be in 0 … 4095 (0 = automatic)");
  if (max_labels < 2 || max_labels > 4095) throw InvalidArgument("max_labels must be in 2 … 4095");
  if (!(label_oversampling > 0)) throw InvalidArgument("label_oversampling must be > 0");
  if (paths != 8 && paths != 16) throw InvalidArgument("paths must be 8 or 16");
  if (p1 < 0 || p2 < 0 || p1 > kMaxPenalty || p2 > kMaxPenalty || (p2 && p1 > p2))
    throw InvalidArgument("penalties: need 0 ≤ p1 ≤ p2 ≤ 2047");
  if (label_window < 0 || label_window > 4095) throw InvalidArgument("label_window must be in 0 … 4095 (0 = off)");
  if (!(label_window_max_share > 0 && label_window_max_share <= 1))
    throw InvalidArgument("label_window_max_share must be in (0, 1]");
  if (few_views_window != 0 && (few_views_window < 1 || few_views_window > 9 || few_views_window % 2 == 0))
    throw InvalidArgument("few_views_window must be 0 (off) or odd, 1 … 9");
  if (few_views < 0 || !(few_views_lambda_factor >= 0))
    throw InvalidArgument("few_views must be ≥ 0 and few_views_lambda_factor ≥ 0 (0 = lambda_factor)");
  if (single_view_neighbours < 0) throw InvalidArgument("single_view_neighbours must be ≥ 0 (0 = never)");
  if (!(min_contrast >= 0)) throw InvalidArgument("min_contrast must be ≥ 0");
  if (!(recompute_above_mib >= 0)) throw InvalidArgument("recompute_above_mib must be ≥ 0");
  if (!(lambda_factor > 0 && lambda_quantile > 0 && lambda_quantile <= 1 && lambda_ratio >= 1))
    throw InvalidArgument("automatic penalties: need factor > 0, 0 < quantile ≤ 1, ratio ≥ 1");
  if (prior && prior_options.amplitude > sweep.offset && sweep.offset != 0)
    throw InvalidArgument("the sweep offset must be ≥ the prior amplitude A");
}

PlaneSweepOptions DefaultMultiViewSweep() {
  PlaneSweepOptions o;
  o.sad_truncation = 10;
  return o;
}

namespace {

using Clock = std::chrono::steady_clock;
// Wall and process CPU time (all threads) of a stage.
struct Stopwatch {
  Clock::time_point wall = Clock::now();
  std::clock_t cpu = std::clock();
  void AddTo(double* wall_s, double* cpu_s) const {
    *wall_s += std::chrono::duration<double>(Clock::now() - wall).count();
    *cpu_s += static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
  }
};

// Image positions and depths of the sparse points of frame `ref`: the points
// its track names when visibility is known, else every point that projects
// into the image in front of it.
void ReferencePoints(const MultiViewInput& in, int ref, const Mat34d& P, std::vector<Vec2d>* pixels,
                     std::vector<double>* depths) {
  const FrameView& f = in.frames[ref];
  auto add = [&](const Vec3d& X) {
    const Vec3d p = P * X.homogeneous();
    if (!(p.z() > 0)) return;
    const Vec2d x = p.head<2>() / p.z();
    if (x.x() < 0 || x.y() < 0 || x.x() > f.width - 1 || x.y() > f.height - 1) return;
    pixels->push_back(x);
    depths->push_back(p.z());
  };
  if (!f.point_ids.empty()) {
    for (std::uint64_t id : f.point_ids) {
      const auto it = std::lower_bound(in.point_ids.begin(), in.point_ids.end(), id);
      if (it != in.point_ids.end() && *it == id) add(in.points[static_cast<std::size_t>(it - in.point_ids.begin())]);
    }
  } else {
    for (const Vec3d& X : in.points) add(X);
  }
}

// The projections into frames a and b of the sparse points both observe (all
// points when the frames have no visibility lists), in front of both cameras.
void SharedProjections(const MultiViewInput& in, int a, int b, std::vector<Vec2d>* pa, std::vector<Vec2d>* pb) {
  const Mat34d Pa = NormalizeCamera(in.frames[a].P), Pb = NormalizeCamera(in.frames[b].P);
  auto add = [&](const Vec3d& X) {
    const Vec3d xa = Pa * X.homogeneous(), xb = Pb * X.homogeneous();
    if (!(xa.z() > 0 && xb.z() > 0)) return;
    pa->push_back(xa.head<2>() / xa.z());
    pb->push_back(xb.head<2>() / xb.z());
  };
  const std::vector<std::uint64_t>& ia = in.frames[a].point_ids;
  const std::vector<std::uint64_t>& ib = in.frames[b].point_ids;
  if (ia.empty() || ib.empty()) {
    for (const Vec3d& X : in.points) add(X);
    return;
  }
  std::vector<std::uint64_t> shared;
  std::set_intersection(ia.begin(), ia.end(), ib.begin(), ib.end(), std::back_inserter(shared));
  for (std::uint64_t id : shared) {
    const auto it = std::lower_bound(in.point_ids.begin(), in.point_ids.end(), id);
    if (it != in.point_ids.end() && *it == id) add(in.points[static_cast<std::size_t>(it - in.point_ids.begin())]);
  }
}

cv::Mat Grey(const cv::Mat& image) {
  cv::Mat g;
  if (image.channels() == 1) g = image;
  else cv::cvtColor(image, g, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

void CheckInput(const MultiViewInput& in, int reference) {
  if (in.frames.size() < 2) throw InvalidArgument("multi-view depth needs at least 2 frames");
  if (in.images.size() != in.frames.size()) throw InvalidArgument("multi-view depth: one image per frame needed");
  if (reference < 0 || reference >= static_cast<int>(in.frames.size())) throw InvalidArgument("reference out of range");
  if (in.points.size() != in.point_ids.size()) throw InvalidArgument("multi-view depth: point ids and points differ");
  const cv::Mat& r = in.images[reference];
  for (std::size_t k = 0; k < in.images.size(); ++k) {
    const cv::Mat& m = in.images[k];
    if (m.empty() || m.depth() != CV_8U) throw InvalidArgument(in.frames[k].name + ": not an 8-bit image");
    if (m.size() != r.size())
      throw InvalidArgument(fmt::format("{}: image size {}×{} differs from the reference {}'s {}×{}", in.frames[k].name,
                                        m.cols, m.rows, in.frames[reference].name, r.cols, r.rows));
    if (in.frames[k].width != m.cols || in.frames[k].height != m.rows)
      throw InvalidArgument(fmt::format("{}: camera size {}×{} differs from the image's {}×{}", in.frames[k].name,
                                        in.frames[k].width, in.frames[k].height, m.cols, m.rows));
  }
}


// λ1's factor for a volume aggregated over K views (MultiViewOptions::few_views).
double PenaltyFactor(const MultiViewOptions& o, int K) {
  const bool few = o.mode == MultiViewMode::kVolume && o.few_views_lambda_factor > 0 && K <= o.few_views;
  return few ? o.few_views_lambda_factor : o.lambda_factor;
}

// The confidence of a pairwise map of the median mode: C_0 (4.19) of the
// costs (with E_T) at the chosen label (peak_confidence.h).
std::vector<float> PairConfidence(const CostSource& costs, const std::vector<std::int16_t>& label,
                                  const PlaneSweepOptions& sweep, const MultiViewOptions& options) {
  return PeakConfidenceMap(costs, label, options.fusion.confidence_sigma * sweep.cost_scale);
}

// Depth and confidence of the reference from the data costs of `views` (all
// K neighbours, or one in the pairwise mode): steps 2–5 of the file comment
// of multiview.h. Adds its times, bytes and prior counts to `res`.
struct ViewsDepth {
  std::vector<float> depth, confidence;
  int p1 = 0, p2 = 0;
};

// The automatic penalties come from every kPenaltySampleEvery-th band of rows,
// whichever the cost storage (sweep_cost_source.h): a full pass would cost
// the recomputing storage a third sweep.
constexpr int kPenaltySampleEvery = 4;

// λ1, λ2 of the options, or automatic (Sec. 4.5.4) from the winner-takes-all
// labels of `costs` when the options leave them 0; K: the views aggregated.
std::pair<int, int> Penalties(const StoredCosts& costs, const MultiViewOptions& options, int K) {
  int p1 = options.p1, p2 = options.p2;
  if (p1 == 0) {
    const VolumePenalties auto_p = AutoVolumePenalties(costs, WinnerTakesAll(costs, false), PenaltyFactor(options, K),
                                                       options.lambda_quantile, options.lambda_ratio);
    p1 = auto_p.p1;
    if (p2 == 0) p2 = auto_p.p2;
  }
  if (p2 == 0) p2 = std::min(kMaxPenalty, static_cast<int>(std::lround(options.lambda_ratio * p1)));
  return {p1, p2};
}

// Steps 2–4 on a stored volume (full, or banded with label ranges). `full`
// keeps the full volume for the caller (the local method's ratio test).
LabelMap StoredCostsLabels(const cv::Mat& ref_grey, const std::vector<SweepView>& views,
                           const InverseDepthLabels& labels, const PlaneSweepOptions& sweep, const Triangulation* tri,
                           const LabelRanges* ranges, const MultiViewOptions& options, MultiViewResult& res,
                           ViewsDepth& out, std::optional<CostVolume>& full) {
  Stopwatch t;
  // With label ranges the global optimisers get a banded volume (only the
  // ranges stored: the memory option); the local method keeps a full one
  // for the triangle ratio test.
  const bool banded = ranges && options.store_ranges_only && options.method != MultiViewMethod::kLocal;
  std::optional<BandedCostVolume> band;
  if (banded) {
    band.emplace(PlaneSweepBanded(ref_grey, views, labels, sweep, *ranges));
    res.volume_bytes = band->bytes();
  } else {
    full.emplace(PlaneSweep(ref_grey, views, labels, sweep, ranges));
    res.volume_bytes = full->bytes();
  }
  t.AddTo(&res.seconds_sweep, &res.cpu_seconds_sweep);

  t = Stopwatch();
  if (tri) {
    if (band) AddPriorTerm(*tri, options.prior_options, labels, *band);
    else AddPriorTerm(*tri, options.prior_options, labels, *full);
  }
  t.AddTo(&res.seconds_prior, &res.cpu_seconds_prior);

  t = Stopwatch();
  std::optional<FullVolumeCosts> full_costs;
  if (full) full_costs.emplace(*full);
  const StoredCosts& volume = band ? static_cast<const StoredCosts&>(*band) : *full_costs;
  LabelMap m;
  if (options.method == MultiViewMethod::kLocal) {
    m = WinnerTakesAll(volume, options.subpixel);
  } else {
    const auto [p1, p2] = Penalties(SampledBands(volume, kPenaltySampleEvery), options, static_cast<int>(views.size()));
    res.p1 = out.p1 = p1, res.p2 = out.p2 = p2;
    m = options.method == MultiViewMethod::kDp ? OptimiseDp(volume, p1, p2, options.subpixel)
                                               : OptimiseSgm(volume, options.paths, p1, p2, options.subpixel,
                                                             options.subpixel_from_data);
  }
  if (options.mode == MultiViewMode::kPairwiseMedian && options.fusion.peak_confidence)
    m.confidence = PairConfidence(volume, m.label, sweep, options);
  t.AddTo(&res.seconds_optimise, &res.cpu_seconds_optimise);
  return m;
}

// Steps 2–4 with SGM on costs recomputed band by band (CostStorage::kRecomputed).
LabelMap RecomputedSgm(const cv::Mat& ref_grey, const std::vector<SweepView>& views, const InverseDepthLabels& labels,
                       const PlaneSweepOptions& sweep, const Triangulation* tri, const LabelRanges* ranges,
                       const MultiViewOptions& options, MultiViewResult& res, ViewsDepth& out) {
  Stopwatch t;
  const PlaneSweepBands bands(ref_grey, views, labels, sweep, ranges);
  const SweepCostSource source(bands, labels, tri, options.prior_options);
  int p1 = options.p1, p2 = options.p2;
  if (p1 == 0 || p2 == 0) {
    const CostVolume sample = SampleBands(source, kPenaltySampleEvery);
    std::tie(p1, p2) = Penalties(FullVolumeCosts(sample), options, static_cast<int>(views.size()));
    res.volume_bytes = sample.bytes();
  }
  res.volume_bytes = std::max(res.volume_bytes, 2 * source.ReaderBytes());
  t.AddTo(&res.seconds_sweep, &res.cpu_seconds_sweep);
  t = Stopwatch();
  res.p1 = out.p1 = p1, res.p2 = out.p2 = p2;
  LabelMap m = OptimiseSgm(source, options.paths, p1, p2, options.subpixel, options.subpixel_from_data);
  // C_0 needs each pixel's whole cost curve again: one more recomputed pass.
  if (options.mode == MultiViewMode::kPairwiseMedian && options.fusion.peak_confidence)
    m.confidence = PairConfidence(source, m.label, sweep, options);
  // The sweeps recompute the costs inside SGM: their time is the optimiser's.
  t.AddTo(&res.seconds_optimise, &res.cpu_seconds_optimise);
  return m;
}

ViewsDepth DepthFromViews(const cv::Mat& ref_grey, const cv::Mat& colour, const std::vector<SweepView>& views,
                          const InverseDepthLabels& labels, const Triangulation* tri, const LabelRanges* ranges,
                          const MultiViewOptions& options, MultiViewResult& res) {
  PlaneSweepOptions sweep = options.sweep;
  // (4.20) with K0 = 1 needs two agreeing views; with a single neighbour one
  // view must do, and with many (options.single_view_neighbours) one may.
  const int K = static_cast<int>(views.size());
  if (K <= 1 || (options.single_view_neighbours > 0 && K >= options.single_view_neighbours)) sweep.aggregation.k0 = 0;
  if (tri) sweep.offset = std::max(sweep.offset, static_cast<int>(std::ceil(options.prior_options.amplitude)));
  ViewsDepth out;
  LabelMap m;
  std::optional<CostVolume> full;  // kept for the local method's triangle ratio test
  if (RecomputesCosts(options, ref_grey.cols, ref_grey.rows, labels.count())) {
    res.recomputed_costs = true;
    m = RecomputedSgm(ref_grey, views, labels, sweep, tri, ranges, options, res, out);
  } else {
    m = StoredCostsLabels(ref_grey, views, labels, sweep, tri, ranges, options, res, out, full);
  }
  Stopwatch t;  // the refinement (the steps above time themselves)
  const int W = ref_grey.cols, H = ref_grey.rows, S = labels.count() - 1;
  if (options.median) {
    std::vector<std::uint8_t> valid(m.label.size());
    for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = m.label[i] >= 0;
    MedianFilter3x3(m.fractional.data(), valid.data(), W, H);
  }
  out.depth.assign(static_cast<std::size_t>(W) * H, 0.f);
  for (std::size_t i = 0; i < out.depth.size(); ++i)
    if (m.label[i] >= 0) out.depth[i] = static_cast<float>(labels.Depth(std::clamp<double>(m.fractional[i], 0, S)));
  if (tri && !tri->triangles.empty()) {
    const ConsistencyResult c = ApplyTriangleConsistency(
        *tri, options.prior_options, m.label, options.method == MultiViewMethod::kLocal ? &*full : nullptr, labels,
        colour, out.depth);
    res.consistent_triangles += c.consistent_triangles;
    res.corrected_triangles += c.corrected_triangles;
    res.snapped_pixels += c.snapped_pixels;
  }
  out.confidence = std::move(m.confidence);
  for (std::size_t i = 0; i < out.depth.size(); ++i)
    if (!(out.depth[i] > 0)) out.confidence[i] = 0;
  t.AddTo(&res.seconds_optimise, &res.cpu_seconds_optimise);
  return out;
}


// Sec. 4.5.2: one depth map per neighbour alone, fused by the clustered
// median (median_fusion.h), d_T as an extra observation when the prior is on.
ViewsDepth PairwiseMedianDepth(const cv::Mat& ref_grey, const cv::Mat& colour, const std::vector<SweepView>& views,
                               const InverseDepthLabels& labels, const Triangulation* tri, const LabelRanges* ranges,
                               const MultiViewOptions& options, MultiViewResult& res) {
  std::vector<std::vector<float>> pair_depth, pair_confidence;
  long long p1_sum = 0, p2_sum = 0;
  for (const SweepView& v : views) {
    ViewsDepth p = DepthFromViews(ref_grey, colour, {v}, labels, tri, ranges, options, res);
    p1_sum += p.p1, p2_sum += p.p2;
    pair_depth.push_back(std::move(p.depth));
    pair_confidence.push_back(std::move(p.confidence));
  }
  Stopwatch t;
  std::vector<float> prior;
  if (tri && !tri->triangles.empty()) {
    prior.assign(tri->depth.size(), 0.f);
    for (std::size_t i = 0; i < prior.size(); ++i)
      if (tri->label[i] >= 0) prior[i] = tri->depth[i];
  }
  FusedDepth fused = FuseMedian(pair_depth, pair_confidence, prior, options.fusion);
  ViewsDepth d;
  d.depth = std::move(fused.depth);
  d.confidence = std::move(fused.confidence);
  res.pairwise_maps = static_cast<int>(views.size());
  res.p1 = d.p1 = static_cast<int>(p1_sum / static_cast<long long>(views.size()));
  res.p2 = d.p2 = static_cast<int>(p2_sum / static_cast<long long>(views.size()));
  t.AddTo(&res.seconds_optimise, &res.cpu_seconds_optimise);
  return d;
}

}  // namespace

MultiViewResult ComputeDepthMap(const MultiViewInput& in, int reference, const MultiViewOptions& given) {
  given.Check();
  MultiViewOptions options = given;  // the window may change with the number of neighbours
  CheckInput(in, reference);
  const auto t_start = Stopwatch();
  MultiViewResult res;
  const FrameView& f0 = in.frames[reference];
  const Mat34d P0 = NormalizeCamera(f0.P);
  const int W = f0.width, H = f0.height;

  std::vector<Vec2d> pixels;
  std::vector<double> depths;
  ReferencePoints(in, reference, P0, &pixels, &depths);
  res.sparse_points = static_cast<int>(pixels.size());

  // Depth range and subsequence (the fallback needs the neighbours' axes).
  bool from_points = false;
  if (options.depth_range) {
    res.range.d_min = options.depth_range->first, res.range.d_max = options.depth_range->second;
    res.range.median = std::sqrt(res.range.d_min * res.range.d_max);
  } else if (static_cast<int>(depths.size()) >= options.range.min_points) {
    res.range = DepthRangeFromDepths(depths, options.range, f0.name);
    from_points = true;
  } else {
    std::vector<Mat34d> all;
    for (std::size_t k = 0; k < in.frames.size(); ++k)
      if (static_cast<int>(k) != reference) all.push_back(in.frames[k].P);
    res.range = DepthRangeFromAxes(P0, all, options.range, f0.name);
  }
  res.subsequence = ChooseSubsequence(in.frames, reference, res.range.median, options.subsequence);
  const int K = static_cast<int>(res.subsequence.neighbours.size());
  if (options.mode == MultiViewMode::kVolume && options.few_views_window > 0 && K <= options.few_views)
    options.sweep.window = options.few_views_window;
  res.window = options.sweep.window;
  std::vector<Mat34d> Pn;
  std::vector<Vec2d> sizes;
  for (int k : res.subsequence.neighbours) Pn.push_back(in.frames[k].P), sizes.emplace_back(in.frames[k].width, in.frames[k].height);
  if (!options.depth_range && !from_points) {
    res.range = DepthRangeFromAxes(P0, Pn, options.range, f0.name);
    std::string how = "from where the neighbours' optical axes meet the reference's";
    if (options.range_from_sweep) {
      const DepthRange axes = res.range;
      std::vector<cv::Mat> greys;
      for (int k : res.subsequence.neighbours) greys.push_back(Grey(in.images[k]));
      res.range = DepthRangeFromSweep(Grey(in.images[reference]), P0, greys, Pn, axes, options.sweep);
      how = fmt::format("narrowed by a coarse sweep from [{:.4g}, {:.4g}] ({})", axes.d_min, axes.d_max, how);
    }
    res.warnings.push_back(fmt::format("{}: {} sparse points visible (< {}); depth range [{:.4g}, {:.4g}] {}", f0.name,
                                       depths.size(), options.range.min_points, res.range.d_min, res.range.d_max, how));
  }
  int S = options.labels;
  if (S == 0) {
    S = EpipolarLabelCount(P0, W, H, Pn, sizes, res.range, options.label_oversampling, f0.name);
    if (S > options.max_labels) {
      res.warnings.push_back(fmt::format("{}: {} labels along the longest epipolar segment, clamped to {}", f0.name, S,
                                         options.max_labels));
      S = options.max_labels;
    }
    S = std::max(S, 2);
  }
  res.S = S;
  const InverseDepthLabels labels(res.range.d_min, res.range.d_max, S);

  const ReferenceView ref(P0);
  std::vector<SweepView> views;
  const cv::Mat ref_grey = Grey(in.images[reference]);
  for (int k : res.subsequence.neighbours) {
    cv::Mat grey = Grey(in.images[k]);
    if (options.exposure_gain && options.sweep.cost == SweepCost::kSad) {
      std::vector<Vec2d> p0, pk;
      SharedProjections(in, reference, k, &p0, &pk);
      const double gain = ExposureGain(ref_grey, grey, p0, pk);
      res.gains.push_back(gain);
      grey = ApplyGain(grey, gain);
    }
    views.push_back({grey, ViewTransfer::Between(ref, NormalizeCamera(in.frames[k].P))});
  }
  const cv::Mat colour = in.images[reference].channels() == 3 ? in.images[reference] : cv::Mat();
  const bool use_prior = options.prior && options.prior_options.amplitude > 0;
  Stopwatch t;
  Triangulation tri;
  if (use_prior || options.label_window > 0) {
    tri = TriangulateInImage(pixels, depths, W, H, options.prior_options.inverse_depth);
    res.triangles = static_cast<int>(tri.triangles.size());
  }
  std::optional<LabelRanges> ranges;
  if (options.label_window > 0 && !tri.triangles.empty()) {
    ranges = PriorLabelRanges(tri, labels, options.label_window, options.label_window_max_share);
    res.evaluated_share = ranges->EvaluatedShare(labels.count());
  }
  const LabelRanges* rp = ranges ? &*ranges : nullptr;
  t.AddTo(&res.seconds_prior, &res.cpu_seconds_prior);

  ViewsDepth d;
  if (options.mode == MultiViewMode::kVolume) {
    d = DepthFromViews(ref_grey, colour, views, labels, use_prior ? &tri : nullptr, rp, options, res);
  } else {
    d = PairwiseMedianDepth(ref_grey, colour, views, labels, use_prior ? &tri : nullptr, rp, options, res);
  }
  t = Stopwatch();
  if (options.fill_border) FillWindowBorder(d.depth, d.confidence, W, H, options.sweep.window / 2);
  res.depth = DepthMap(W, H);
  std::vector<float>& depth = res.depth.depth();
  depth = std::move(d.depth);
  if (options.min_contrast > 0) {
    cv::Mat grey, mean, sq;
    ref_grey.convertTo(grey, CV_32F);
    cv::boxFilter(grey, mean, CV_32F, cv::Size(5, 5));
    cv::boxFilter(grey.mul(grey), sq, CV_32F, cv::Size(5, 5));
    const float limit = static_cast<float>(options.min_contrast * options.min_contrast);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float mu = mean.at<float>(y, x);
        if (sq.at<float>(y, x) - mu * mu < limit) depth[static_cast<std::size_t>(y) * W + x] = 0;
      }
  }
  res.depth.confidence() = std::move(d.confidence);
  for (std::size_t i = 0; i < depth.size(); ++i)
    if (!(depth[i] > 0)) res.depth.confidence()[i] = 0;
  t.AddTo(&res.seconds_optimise, &res.cpu_seconds_optimise);
  res.peak_bytes = MultiViewPeakBytes(W, H, S, static_cast<int>(views.size()), options, res.evaluated_share);
  t_start.AddTo(&res.seconds_total, &res.cpu_seconds_total);
  return res;
}

std::size_t MultiViewPeakBytes(int width, int height, int S, int K, const MultiViewOptions& options,
                               double stored_share) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  std::size_t volume = n * PaddedLabels(S + 1) * 2;
  if (RecomputesCosts(options, width, height, S + 1)) {
    // No stored volume: one band buffer per SGM sweep. (The penalties' band
    // sample, a quarter of a volume, is freed before SGM allocates its own.)
    volume = 2 * static_cast<std::size_t>(std::min(kRowBand, height)) * width * PaddedLabels(S + 1) * 2;
    if (options.label_window > 0) volume += n * 4;  // the ranges
  } else if (options.label_window > 0) {
    volume += n * 4;  // the ranges
    if (options.store_ranges_only && options.method != MultiViewMethod::kLocal)
      // Stored costs, per-pixel offsets and the volume's copy of the ranges.
      volume = static_cast<std::size_t>(stored_share * static_cast<double>(n) * (S + 1) * 2) + n * (8 + 4 + 4);
  }
  // Grey copies of the K + 1 images, float copies (+ census codes) of the
  // neighbours one sweep holds (all K, or one in the pairwise mode) and of
  // the reference's census codes.
  const bool pairwise = options.mode == MultiViewMode::kPairwiseMedian;
  const std::size_t per_view = 4 + (options.sweep.cost == SweepCost::kCensus ? 4 : 0);
  std::size_t images = (K + 1) * n + (pairwise ? 1 : K) * n * per_view;
  if (options.sweep.cost == SweepCost::kCensus) images += n * 4;
  // Pairwise mode: K depth + confidence maps and the fusion's output.
  if (pairwise) images += static_cast<std::size_t>(K) * n * 8 + n * 9;
  // Label map, fractional labels, confidence, depth, prior rasters.
  const std::size_t maps = n * (2 + 4 + 4 + 4 + (options.prior ? 12 : 0));
  std::size_t optimiser = 0;
  if (options.method == MultiViewMethod::kSgm) {
    SgmOptions o;
    o.paths = options.paths;
    optimiser = SgmBytes(width, height, S + 1, o);
  } else if (options.method == MultiViewMethod::kDp) {
    optimiser = n * 2 + static_cast<std::size_t>(width) * PaddedLabels(S + 1) * 2;
  }
  return volume + images + maps + optimiser;
}

}  // namespace v2m::dense
