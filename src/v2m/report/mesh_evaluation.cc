#include "v2m/report/mesh_evaluation.h"

#include "v2m/core/error.h"
#include "v2m/eval/ground_truth_dataset.h"
#include "v2m/eval/surface_metrics.h"
#include "v2m/io/ply.h"

#include <algorithm>
#include <optional>

namespace v2m::report {

namespace fs = std::filesystem;
using nlohmann::json;

json EvaluateModelMesh(const fs::path& mesh_path, const fs::path& gt, const MeshEvaluationOptions& options) {
  const auto headline = std::find(options.tolerances.begin(), options.tolerances.end(), options.headline_tolerance);
  if (headline == options.tolerances.end())
    throw InvalidArgument("report: the headline tolerance " + std::to_string(options.headline_tolerance) +
                          " is not one of the mesh tolerances");
  const fs::path truth_path = gt / "gt" / "mesh.ply";
  TriangleMesh truth = io::ReadPly(truth_path);
  eval::DropHiddenFaces(gt, &truth);
  if (truth.faces.empty()) throw GeometryError(truth_path.string() + ": the ground-truth mesh has no faces");
  const double diagonal = eval::SceneDiagonal(gt, truth);
  eval::SurfaceEvalOptions surface_options;
  surface_options.tolerances.clear();
  for (double t : options.tolerances) surface_options.tolerances.push_back(t * diagonal);

  const fs::path seen_path = gt / "gt" / "points.ply";
  std::optional<PointCloud> seen;
  if (fs::exists(seen_path)) seen = io::ReadPlyPointCloud(seen_path);
  const TriangleMesh mesh = io::ReadPly(mesh_path);
  const eval::ShapeView truth_target = eval::ShapeView::Mesh(truth);
  const eval::ShapeView truth_measured = seen ? eval::ShapeView::Points(*seen) : truth_target;
  const eval::SurfaceEvaluation e =
      eval::EvaluateSurface(eval::ShapeView::Mesh(mesh), truth_target, truth_measured, surface_options);

  json j = eval::ToJson(e);
  j["reconstruction"] = mesh_path.string();
  j["truth"] = truth_path.string();
  j["completeness_from"] = seen ? seen_path.string() : truth_path.string();
  j["scene_diagonal"] = diagonal;
  j["relative_tolerances"] = options.tolerances;
  const auto& s = e.scores[static_cast<std::size_t>(headline - options.tolerances.begin())];
  j["headline"] = {{"tolerance_relative", options.headline_tolerance}, {"tolerance", s.tolerance},
                   {"precision", s.precision}, {"recall", s.recall}, {"f_score", s.f_score}};
  return j;
}

}  // namespace v2m::report
