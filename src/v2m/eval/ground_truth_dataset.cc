#include "v2m/eval/ground_truth_dataset.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/io/image_io.h"
#include "v2m/io/ply.h"
#include "v2m/io/read_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <set>
#include <sstream>

namespace v2m::eval {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// dataset.json, or null when the dataset has none or it is not an object.
json ReadDataset(const fs::path& gt) {
  const fs::path path = gt / "dataset.json";
  if (!fs::exists(path)) return nullptr;
  json j = json::parse(io::ReadWholeFile(path, "dataset description"), nullptr, false);
  return j.is_object() ? j : json(nullptr);
}

}  // namespace

std::vector<DepthRegion> WeakTextureRegion(const fs::path& gt, const std::string& stem, const DepthMap& truth) {
  const fs::path mask_path = gt / "gt" / "weak" / (stem + ".png");
  if (!fs::exists(mask_path)) return {};
  const cv::Mat mask = io::ReadImage(mask_path, cv::IMREAD_GRAYSCALE);
  if (mask.cols != truth.width() || mask.rows != truth.height())
    throw FormatError(mask_path.string() + ": mask size differs from the depth map's");
  DepthRegion region{"weak texture", std::vector<std::uint8_t>(mask.total())};
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      region.mask[static_cast<std::size_t>(y) * mask.cols + x] = mask.at<std::uint8_t>(y, x) != 0;
  return {region};
}

std::optional<InverseDepthLabels> LabelsOver(const DepthMap& truth, int S) {
  float lo = 0, hi = 0;
  for (float d : truth.depth())
    if (d > 0) lo = lo > 0 ? std::min(lo, d) : d, hi = std::max(hi, d);
  if (!(lo > 0) || !(hi > lo)) return std::nullopt;
  return InverseDepthLabels(lo, hi, S);
}

double SceneDiagonal(const fs::path& gt, const TriangleMesh& truth) {
  const json dataset = ReadDataset(gt);
  if (dataset.is_object() && dataset.contains("scene_diagonal") && dataset["scene_diagonal"].is_number())
    return dataset["scene_diagonal"].get<double>();
  return BoundsOf(truth.vertices).Diagonal().norm();
}

void DropHiddenFaces(const fs::path& gt, TriangleMesh* mesh) {
  const fs::path labels_path = gt / "gt" / "labels.txt";
  const json dataset = ReadDataset(gt);
  if (!dataset.is_object() || !dataset.contains("materials") || !fs::exists(labels_path)) return;
  std::set<int> hidden;
  for (const auto& m : dataset["materials"])
    if (m.value("hidden", false)) hidden.insert(m.value("id", -1));
  if (hidden.empty()) return;
  std::istringstream labels(io::ReadWholeFile(labels_path, "face labels"));
  std::vector<TriangleMesh::Face> kept;
  int label = 0;
  std::size_t face = 0;
  while (labels >> label) {
    if (face >= mesh->faces.size()) throw FormatError(labels_path.string() + ": more labels than faces");
    if (!hidden.count(label)) kept.push_back(mesh->faces[face]);
    ++face;
  }
  if (face != mesh->faces.size())
    throw FormatError(labels_path.string() + ": " + std::to_string(face) + " labels for " +
                      std::to_string(mesh->faces.size()) + " faces");
  V2M_LOG_DEBUG("eval: {} hidden faces left out of the ground truth", mesh->faces.size() - kept.size());
  mesh->faces = std::move(kept);
  mesh->wedge_uvs.clear();
  mesh->face_texture.clear();
}

SurfaceTruth LoadSurfaceTruth(const fs::path& gt) {
  SurfaceTruth truth;
  truth.mesh_path = gt / "gt" / "mesh.ply";
  truth.mesh = io::ReadPly(truth.mesh_path);
  DropHiddenFaces(gt, &truth.mesh);
  if (truth.mesh.faces.empty())
    throw GeometryError(truth.mesh_path.string() + ": the ground-truth mesh has no faces");
  truth.scene_diagonal = SceneDiagonal(gt, truth.mesh);
  const fs::path points_path = gt / "gt" / "points.ply";
  if (fs::exists(points_path)) {
    truth.points_path = points_path;
    truth.points = io::ReadPlyPointCloud(points_path);
  }
  return truth;
}

}  // namespace v2m::eval
