#include "v2m/report/mesh_evaluation.h"

#include "v2m/core/error.h"
#include "v2m/eval/ground_truth_dataset.h"
#include "v2m/eval/surface_metrics.h"
#include "v2m/io/ply.h"

#include <algorithm>

namespace v2m::report {

namespace fs = std::filesystem;
using nlohmann::json;

json EvaluateModelMesh(const fs::path& mesh_path, const fs::path& gt, const MeshEvaluationOptions& options) {
  const auto headline = std::find(options.tolerances.begin(), options.tolerances.end(), options.headline_tolerance);
  if (headline == options.tolerances.end())
    throw InvalidArgument("report: the headline tolerance " + std::to_string(options.headline_tolerance) +
                          " is not one of the mesh tolerances");
  const eval::SurfaceTruth truth = eval::LoadSurfaceTruth(gt);
  const double diagonal = truth.scene_diagonal;
  eval::SurfaceEvalOptions surface_options;
  surface_options.tolerances.clear();
  for (double t : options.tolerances) surface_options.tolerances.push_back(t * diagonal);
  const TriangleMesh mesh = io::ReadPly(mesh_path);
  const eval::SurfaceEvaluation e =
      eval::EvaluateSurface(eval::ShapeView::Mesh(mesh), truth.Target(), truth.Measured(), surface_options);

  json j = eval::ToJson(e);
  j["reconstruction"] = mesh_path.string();
  j["truth"] = truth.mesh_path.string();
  j["completeness_from"] = truth.CompletenessFrom().string();
  j["scene_diagonal"] = diagonal;
  j["relative_tolerances"] = options.tolerances;
  const auto& s = e.scores[static_cast<std::size_t>(headline - options.tolerances.begin())];
  j["headline"] = {{"tolerance_relative", options.headline_tolerance}, {"tolerance", s.tolerance},
                   {"precision", s.precision}, {"recall", s.recall}, {"f_score", s.f_score}};
  return j;
}

}  // namespace v2m::report
