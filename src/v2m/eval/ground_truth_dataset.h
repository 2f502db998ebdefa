// Reading a ground-truth dataset folder as `video2mesh synth` writes it (see
// docs/formats.md): G/depth/<stem>.depth.bin, G/gt/mesh.ply with
// G/gt/labels.txt, G/gt/points.ply, G/gt/weak/<stem>.png, G/dataset.json.
//
// `video2mesh eval` and the run's report both read the dataset through these,
// so their figures agree on the same files (the report's end-to-end test
// compares the two).
#pragma once

#include "v2m/core/depth_map.h"
#include "v2m/core/point_cloud.h"
#include "v2m/core/projection.h"
#include "v2m/core/triangle_mesh.h"
#include "v2m/eval/depth_metrics.h"
#include "v2m/eval/surface_metrics.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace v2m::eval {

// The "weak texture" region of frame `stem` from G/gt/weak/<stem>.png (non-zero
// = in the region); empty when the dataset has no mask for it. FormatError
// naming the mask when its size differs from `truth`'s.
std::vector<DepthRegion> WeakTextureRegion(const std::filesystem::path& gt, const std::string& stem,
                                                 const DepthMap& truth);

// S depth labels over the ground truth's depth range, for N_B; none when the
// map has fewer than two distinct positive depths.
std::optional<InverseDepthLabels> LabelsOver(const DepthMap& truth, int S);

// G/dataset.json's "scene_diagonal", else the diagonal of the mesh's bounding box.
double SceneDiagonal(const std::filesystem::path& gt, const TriangleMesh& truth);

// Drops the faces whose material dataset.json marks "hidden" (no camera can see
// them: the ground under the buildings), per G/gt/labels.txt. FormatError
// naming labels.txt when its count differs from the mesh's faces.
void DropHiddenFaces(const std::filesystem::path& gt, TriangleMesh* mesh);

// The surface to score a reconstruction against: G/gt/mesh.ply without its
// hidden faces (accuracy is measured against it) and, when the dataset has
// it, G/gt/points.ply — the samples the frames see, since the scene mesh
// extends beyond them (the ground runs to the horizon) — for completeness.
struct SurfaceTruth {
  std::filesystem::path mesh_path, points_path;  // points_path empty: no gt/points.ply
  TriangleMesh mesh;
  std::optional<PointCloud> points;
  double scene_diagonal = 0;

  ShapeView Target() const { return ShapeView::Mesh(mesh); }
  ShapeView Measured() const { return points ? ShapeView::Points(*points) : Target(); }
  const std::filesystem::path& CompletenessFrom() const { return points ? points_path : mesh_path; }
};

// GeometryError naming the mesh when no face is left.
SurfaceTruth LoadSurfaceTruth(const std::filesystem::path& gt);

}  // namespace v2m::eval
