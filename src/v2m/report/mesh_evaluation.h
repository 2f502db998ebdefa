// The report's mesh figures: the textured model's mesh against the dataset's
// ground-truth mesh (eval::EvaluateSurface), exactly as `video2mesh eval
// --mesh` measures it: hidden faces left out of the truth, accuracy against
// the exact mesh, completeness from gt/points.ply (the samples the frames
// see) when the dataset has it, tolerances as fractions of the scene diagonal.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

namespace v2m::report {

struct MeshEvaluationOptions {
  std::vector<double> tolerances = {0.002, 0.005};  // × the scene diagonal (eval's default)
  double headline_tolerance = 0.005;                // the F-score the report heads with
};

// eval::ToJson(SurfaceEvaluation) + "reconstruction", "truth",
// "completeness_from", "scene_diagonal", "relative_tolerances" and "headline"
// {"tolerance_relative", "tolerance", "precision", "recall", "f_score"}.
// InvalidArgument when headline_tolerance is not one of the tolerances;
// GeometryError when the truth has no faces left.
nlohmann::json EvaluateModelMesh(const std::filesystem::path& mesh, const std::filesystem::path& gt,
                                 const MeshEvaluationOptions& options = {});

}  // namespace v2m::report
