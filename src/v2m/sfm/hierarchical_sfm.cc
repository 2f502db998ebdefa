#include "v2m/sfm/hierarchical_sfm.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <set>

namespace v2m::sfm {
namespace {

std::set<int> Frames(const Reconstruction& r) {
  std::set<int> f;
  for (const auto& [frame, pose] : r.poses) f.insert(frame);
  return f;
}

// The frames of every BA the run will do (merges level by level, then two
// over everything), from the parts' frame sets: the progress weights.
std::vector<double> PlannedWork(const std::vector<Reconstruction>& parts) {
  std::vector<std::set<int>> level;
  for (const Reconstruction& p : parts) level.push_back(Frames(p));
  std::vector<double> work;
  while (level.size() > 1) {
    std::vector<std::set<int>> next;
    for (std::size_t i = 0; i < level.size(); i += 2) {
      if (i + 1 == level.size()) {
        next.push_back(level[i]);
        continue;
      }
      std::set<int> u = level[i];
      u.insert(level[i + 1].begin(), level[i + 1].end());
      work.push_back(static_cast<double>(u.size()));
      next.push_back(std::move(u));
    }
    level = std::move(next);
  }
  const double all = static_cast<double>(level.front().size());
  work.push_back(all);  // step 3
  work.push_back(all);  // step 4
  return work;
}

void CheckNeighboursOverlap(const std::vector<Reconstruction>& parts) {
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::set<int> a = Frames(parts[i]);
    bool shared = false;
    for (const auto& [f, pose] : parts[i + 1].poses) shared |= a.count(f) > 0;
    if (!shared)
      throw GeometryError(fmt::format("hierarchical SfM: sub-reconstructions {} and {} share no frame (consecutive "
                                      "sub-sequences must overlap by at least one frame)",
                                      i, i + 1));
  }
}

SelfCalibration Calibration(const BundleAdjustmentSummary& ba, const Reconstruction& rec,
                            const HierarchicalSfmOptions& o) {
  SelfCalibration c;
  c.names = ba.intrinsic_names;
  c.values = ba.intrinsic_values;
  c.stddev = ba.intrinsic_stddev;
  c.focal = rec.intrinsics.fx;
  const int fi = MakeCameraModel(o.ba.camera_model)->focal_param();
  if (!o.refine_intrinsics) {
    c.note = "intrinsics not refined (given camera kept)";
    return c;
  }
  if (!ba.covariance_error.empty() || c.stddev.empty()) {
    c.note = "focal length not determined: " + (ba.covariance_error.empty() ? "no covariance" : ba.covariance_error);
    return c;
  }
  c.focal_stddev = c.stddev[fi];
  const bool held = std::count(o.constant_intrinsics.begin(), o.constant_intrinsics.end(), c.names[fi]) > 0;
  if (held) {
    c.note = "focal length held constant";
    return c;
  }
  c.focal_well_determined = 3 * c.focal_stddev <= o.focal_accuracy * c.focal;
  c.note = fmt::format("focal length {:.2f} px ± {:.2f} (1σ, {:.3f} %): {}", c.focal, c.focal_stddev,
                       100 * c.focal_stddev / c.focal,
                       c.focal_well_determined
                           ? "well determined"
                           : fmt::format("poorly determined (3σ above {:.2f} %): too little rotation or depth "
                                         "variation; give --focal",
                                         100 * o.focal_accuracy));
  return c;
}

// The merge BA of a and b: budget, window, a few iterations; the intrinsics
// from merge_refine_focal_frames frames on.
MergeOptions MergeOptionsFor(const HierarchicalSfmOptions& o, const Reconstruction& a, const Reconstruction& b,
                             std::uint64_t seed) {
  MergeOptions mo;
  mo.window = o.merge_window;
  mo.ba = o.ba;
  mo.ba.max_iterations = o.merge_max_iterations;
  mo.ba.function_tolerance = o.merge_function_tolerance;
  mo.ba.filter_rounds = o.merge_filter_rounds;
  mo.ba.num_threads = 1;  // the merges of a level run in parallel instead
  std::set<int> frames = Frames(a);
  for (const auto& [f, pose] : b.poses) frames.insert(f);
  mo.ba.refine_intrinsics = o.refine_intrinsics && o.merge_refine_focal_frames > 0 &&
                            static_cast<int>(frames.size()) >= o.merge_refine_focal_frames;
  mo.ba.constant_intrinsics = o.constant_intrinsics;
  mo.ba.compute_intrinsics_covariance = false;
  mo.ba.feature_budget = o.feature_budget;
  mo.ba.budget_seed = seed;
  return mo;
}

}  // namespace

std::string HierarchicalSfmSummary::ToString() const {
  std::string s = fmt::format("hierarchical SfM: {} parts, {} levels, {} merges, {:.2f} s\n", parts, levels,
                              merges.size(), time_s);
  for (const MergeRecord& m : merges)
    s += fmt::format("  level {} merge → {} frames, {} common frames, {} common points: {}\n", m.level, m.frames,
                     m.merge.similarity.common_frames, m.merge.common_points, m.merge.ba.ToString());
  s += "  step 3 (intrinsics, budget): " + refine_with_budget.ToString() + "\n";
  s += "  step 4 (intrinsics, all points): " + refine_all.ToString() + "\n";
  s += "  self-calibration: " + calibration.note;
  return s;
}

void RefineWholeSequence(Reconstruction& rec, const HierarchicalSfmOptions& o, std::uint64_t seed,
                         HierarchicalSfmSummary& s, const std::function<void()>& advance) {
  BundleAdjustmentOptions refine = o.ba;
  refine.refine_intrinsics = o.refine_intrinsics;
  refine.constant_intrinsics = o.constant_intrinsics;
  refine.feature_budget = o.feature_budget;
  refine.budget_seed = seed;
  refine.compute_intrinsics_covariance = false;
  s.refine_with_budget = BundleAdjust(rec, refine);
  if (advance) advance();
  refine.feature_budget = 0;
  refine.compute_intrinsics_covariance = o.refine_intrinsics;
  s.refine_all = BundleAdjust(rec, refine);
  if (advance) advance();
  s.calibration = Calibration(s.refine_all, rec, o);
}

Reconstruction HierarchicalSfm(std::vector<Reconstruction> parts, const HierarchicalSfmOptions& o,
                               HierarchicalSfmSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  if (parts.empty()) throw InvalidArgument("hierarchical SfM: no sub-reconstructions given");
  if (o.feature_budget < 0)
    throw InvalidArgument(fmt::format("hierarchical SfM: feature_budget = {} must be >= 0", o.feature_budget));
  if (o.merge_window < 0)
    throw InvalidArgument(fmt::format("hierarchical SfM: merge_window = {} must be >= 0", o.merge_window));
  if (o.merge_max_iterations < 0)
    throw InvalidArgument(
        fmt::format("hierarchical SfM: merge_max_iterations = {} must be >= 0", o.merge_max_iterations));
  if (!(o.merge_function_tolerance > 0))
    throw InvalidArgument(
        fmt::format("hierarchical SfM: merge_function_tolerance = {} must be > 0", o.merge_function_tolerance));
  if (o.merge_filter_rounds < 1)
    throw InvalidArgument(fmt::format("hierarchical SfM: merge_filter_rounds = {} must be >= 1", o.merge_filter_rounds));
  if (o.merge_refine_focal_frames < 0)
    throw InvalidArgument(fmt::format("hierarchical SfM: merge_refine_focal_frames = {} must be >= 0",
                                      o.merge_refine_focal_frames));
  o.ba.Check();
  CheckNeighboursOverlap(parts);
  HierarchicalSfmSummary local;
  HierarchicalSfmSummary& s = summary ? *summary : local;
  s = HierarchicalSfmSummary{};
  s.parts = static_cast<int>(parts.size());

  const std::vector<double> work = PlannedWork(parts);
  double total = 0, done = 0;
  for (double w : work) total += w;
  std::size_t step = 0;
  const auto advance = [&] {
    done += work[step++];
    if (o.progress) o.progress(done / total);
  };
  std::uint64_t stream = 0;

  // Step 2: pairs, then pairs of pairs; the merges of a level in parallel.
  while (parts.size() > 1) {
    const std::size_t pairs = parts.size() / 2;
    std::vector<Reconstruction> next(pairs + parts.size() % 2);
    std::vector<MergeRecord> records(pairs);
    std::vector<std::exception_ptr> failures(pairs);
    ParallelFor(0, static_cast<std::int64_t>(pairs), [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t k = b; k < e; ++k) {
        const Reconstruction& a = parts[2 * k];
        const Reconstruction& c = parts[2 * k + 1];
        V2M_LOG_DEBUG("hierarchical SfM: level {} merge of frames {}–{} ({} points) and {}–{} ({} points)",
                      s.levels, a.poses.begin()->first, a.poses.rbegin()->first, a.points.size(),
                      c.poses.begin()->first, c.poses.rbegin()->first, c.points.size());
        try {
          const MergeOptions mo = MergeOptionsFor(o, a, c, o.seed + stream + static_cast<std::uint64_t>(k));
          records[k].level = s.levels;
          next[k] = MergeReconstructions(a, c, mo, &records[k].merge);
          records[k].frames = static_cast<int>(next[k].poses.size());
        } catch (...) {
          failures[k] = std::current_exception();
        }
      }
    });
    for (const std::exception_ptr& f : failures)  // the first failure in sequence order
      if (f) std::rethrow_exception(f);
    if (parts.size() % 2) next.back() = std::move(parts.back());
    stream += pairs;
    for (MergeRecord& r : records) {
      s.merges.push_back(std::move(r));
      advance();
    }
    parts = std::move(next);
    ++s.levels;
  }
  Reconstruction rec = std::move(parts.front());

  // Steps 3 and 4: the intrinsics with everything, with and without the budget.
  RefineWholeSequence(rec, o, o.seed + stream, s, advance);
  s.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  V2M_LOG_DEBUG("{}", s.ToString());
  return rec;
}

}  // namespace v2m::sfm
