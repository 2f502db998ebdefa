#include "eval_pose_sources.h"

#include "v2m/core/error.h"
#include "v2m/eval/pose_alignment.h"
#include "v2m/io/pose_source.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <map>

namespace v2m::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

SparseModel Load(const std::string& text, const fs::path& images) {
  const io::PoseSource source = io::PoseSource::Parse(text);
  fs::path dir = images;
  if (dir.empty() && source.kind == io::PoseSource::Kind::kPar) dir = source.path.parent_path();
  return io::LoadPoses(source, dir);
}

// Mean focal length (fx + fy) / 2 of the model's cameras, weighted by images.
double MeanFocal(const SparseModel& m) {
  double sum = 0;
  for (const auto& [id, image] : m.images) {
    const Intrinsics& k = m.cameras.at(image.camera_id).intrinsics;
    sum += 0.5 * (k.fx + k.fy);
  }
  return m.images.empty() ? 0 : sum / static_cast<double>(m.images.size());
}

// Reference image name → its pose, looked up by the estimate's name or stem.
struct ReferenceIndex {
  std::map<std::string, Pose> by_name, by_stem;
  explicit ReferenceIndex(const SparseModel& m) {
    for (const auto& [id, image] : m.images) {
      by_name[image.name] = image.pose();
      by_stem[fs::path(image.name).stem().string()] = image.pose();
    }
  }
  const Pose* Find(const std::string& name) const {
    if (auto it = by_name.find(name); it != by_name.end()) return &it->second;
    if (auto it = by_stem.find(fs::path(name).stem().string()); it != by_stem.end()) return &it->second;
    return nullptr;
  }
};

}  // namespace

json EvaluatePoseSources(const std::string& estimate_text, const std::string& reference_text,
                         const fs::path& images) {
  const SparseModel estimate = Load(estimate_text, images);
  const SparseModel reference = Load(reference_text, images);
  const ReferenceIndex index(reference);
  std::vector<Pose> est, truth;
  for (const auto& [id, image] : estimate.images)
    if (const Pose* p = index.Find(image.name)) {
      est.push_back(image.pose());
      truth.push_back(*p);
    }
  if (est.size() < 3)
    throw InvalidArgument(fmt::format("eval --reference-poses: {} images of {} have a pose in {}; the alignment "
                                      "needs 3", est.size(), estimate_text, reference_text));
  eval::PoseEvalOptions options;
  options.robust = true;  // as `sfm --reference` (sfm_job.cc)
  const eval::PoseEvaluation e = eval::EvaluatePoses(est, truth, options);
  const double f = MeanFocal(estimate), f_ref = MeanFocal(reference);
  json j = eval::ToJson(e);
  j["estimate"] = estimate_text;
  j["reference"] = reference_text;
  j["reference_frames"] = reference.images.size();
  j["registered"] = est.size();
  j["focal"] = f;
  j["focal_reference"] = f_ref;
  j["focal_error"] = f / f_ref - 1;
  j["points"] = estimate.points.size();
  j["reprojection_error_mean_px"] = estimate.points.empty() ? json(nullptr) : json(estimate.MeanReprojectionError());
  std::printf("poses (%s vs %s, robust similarity of the centres)\n", estimate_text.c_str(), reference_text.c_str());
  std::printf("  %-34s %zu of %zu\n", "frames registered", est.size(), reference.images.size());
  std::printf("  %-34s %.4f / %.4f\n", "rotation error median / max (deg)", e.rotation_deg.median, e.rotation_deg.max);
  std::printf("  %-34s %.4f %% / %.4f %%\n", "centre error median / max (% traj.)", e.centre_percent.median,
              e.centre_percent.max);
  std::printf("  %-34s %.2f (reference %.2f, %+.3f %%)\n", "focal length (px)", f, f_ref, 100 * (f / f_ref - 1));
  if (!estimate.points.empty())
    std::printf("  %-34s %.3f px over %zu points\n", "mean reprojection error", estimate.MeanReprojectionError(),
                estimate.points.size());
  return j;
}

}  // namespace v2m::cli
