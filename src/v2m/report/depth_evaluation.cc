#include "v2m/report/depth_evaluation.h"

#include "v2m/core/interrupt.h"
#include "v2m/core/progress.h"
#include "v2m/eval/depth_aggregate.h"
#include "v2m/eval/depth_metrics.h"
#include "v2m/eval/error_image.h"
#include "v2m/eval/ground_truth_dataset.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"
#include "v2m/report/thumbnail.h"

#include <algorithm>
#include <map>

namespace v2m::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kDepthSuffix = ".depth.bin";

std::string StemOf(const fs::path& depth_file) {
  const std::string name = depth_file.filename().string();
  return name.substr(0, name.size() - std::string(kDepthSuffix).size());
}

double WithinOfTruth(const eval::DepthStats& stats, double tolerance) {
  for (const auto& w : stats.within)
    if (std::abs(w.tolerance - tolerance) < 1e-12) return w.of_truth;
  return 0;
}

// The figures a table row shows; everything else stays in the full record.
json Headline(const eval::DepthEvaluation& e) {
  json weak = nullptr;
  for (const auto& [name, stats] : e.regions)
    if (name == "weak texture") weak = {{"within_1pct", WithinOfTruth(stats, 0.01)}, {"density", stats.density}};
  return {{"within_1pct", WithinOfTruth(e.all, 0.01)},
          {"n_b_permille", e.all.has_label_metrics ? json(e.all.bad_permille) : json(nullptr)},
          {"median_relative_error", e.all.relative_error.median},
          {"density", e.all.density},
          {"weak", weak}};
}

// eval's aggregate over the frames with the report's headline figures.
json Summary(const eval::DepthAggregate& aggregate, int labels) {
  eval::DepthEvaluation total;
  json summary = aggregate.Summary(labels, &total);
  summary["headline"] = Headline(total);
  summary["headline"]["n_b_permille"] = summary["label_metrics"]["bad_permille"];
  return summary;
}

}  // namespace

json EvaluateDepthFrames(const std::vector<fs::path>& estimates, const fs::path& gt, const fs::path& error_dir,
                         const DepthEvaluationOptions& options) {
  std::map<std::string, fs::path> truth_by_stem;
  if (fs::is_directory(gt / "depth"))
    for (const auto& entry : fs::directory_iterator(gt / "depth"))
      if (entry.path().string().ends_with(kDepthSuffix)) truth_by_stem[StemOf(entry.path())] = entry.path();
  std::vector<fs::path> sorted = estimates;
  std::sort(sorted.begin(), sorted.end(),
            [](const fs::path& a, const fs::path& b) { return io::NaturalLess(a.string(), b.string()); });

  json frames = json::array(), without_truth = json::array(), without_estimate = json::array();
  eval::DepthAggregate aggregate;
  Progress progress("report depth", static_cast<std::int64_t>(sorted.size()));
  for (const fs::path& estimate_path : sorted) {
    ThrowIfInterrupted();  // core/interrupt.h: Ctrl-C stops between frames
    const std::string stem = StemOf(estimate_path);
    const auto truth_it = truth_by_stem.find(stem);
    progress.Advance();
    if (truth_it == truth_by_stem.end()) {
      without_truth.push_back(stem);
      continue;
    }
    const DepthMap truth = io::ReadDepthMap(truth_it->second);
    const DepthMap estimate = io::ReadDepthMap(estimate_path);
    truth_by_stem.erase(truth_it);
    eval::DepthEvalOptions eval_options;
    eval_options.labels = eval::LabelsOver(truth, options.labels);
    const auto regions = eval::WeakTextureRegion(gt, stem, truth);
    const eval::DepthEvaluation e = eval::EvaluateDepth(estimate, truth, eval_options, regions);
    const std::string error_image = "error_" + stem + ".png";
    WriteThumbnail(eval::DepthErrorImage(estimate, truth), options.thumbnail_width, error_dir / error_image);
    json frame = eval::ToJson(e);
    frame["frame"] = stem;
    frame["estimate"] = estimate_path.string();
    frame["truth"] = (gt / "depth" / (stem + kDepthSuffix)).string();
    frame["error_image"] = error_image;
    frame["headline"] = Headline(e);
    frames.push_back(std::move(frame));
    aggregate.Add(estimate, truth, e, regions);
  }
  progress.Finish();
  for (const auto& [stem, path] : truth_by_stem) without_estimate.push_back(stem);
  std::sort(without_estimate.begin(), without_estimate.end(), [](const json& a, const json& b) {
    return io::NaturalLess(a.get<std::string>(), b.get<std::string>());
  });
  return {{"frames", frames},
          {"summary", aggregate.empty() ? json(nullptr) : Summary(aggregate, options.labels)},
          {"frames_without_truth", without_truth},
          {"truths_without_estimate", without_estimate}};
}

}  // namespace v2m::report
