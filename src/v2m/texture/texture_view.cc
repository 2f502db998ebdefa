#include "v2m/texture/texture_view.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"
#include "v2m/io/pose_source.h"

#include <algorithm>

namespace v2m::texture {

namespace fs = std::filesystem;

void CheckViews(const std::vector<TextureView>& views) {
  if (views.empty()) throw InvalidArgument("texturing needs at least one view (camera + image)");
  for (const TextureView& v : views) {
    const std::string what = "view '" + v.name + "'";
    v.camera.intrinsics.Validate(what);
    ValidatePose(v.camera.pose, what);
    if (v.image.empty()) throw InvalidArgument(what + ": the image is empty");
    if (v.image.type() != CV_8UC3) throw InvalidArgument(what + ": the image must be 8-bit with 3 channels");
    if (v.image.cols != v.camera.intrinsics.width || v.image.rows != v.camera.intrinsics.height)
      throw InvalidArgument(what + ": the image is " + std::to_string(v.image.cols) + "x" +
                            std::to_string(v.image.rows) + " but its camera is " +
                            std::to_string(v.camera.intrinsics.width) + "x" +
                            std::to_string(v.camera.intrinsics.height));
  }
}

std::vector<TextureView> LoadViews(const fs::path& image_dir, const std::string& pose_source,
                                   const fs::path& depth_dir) {
  if (!fs::is_directory(image_dir)) throw IoError(image_dir.string() + ": not a folder of images");
  if (!depth_dir.empty() && !fs::is_directory(depth_dir)) throw IoError(depth_dir.string() + ": not a folder of depth maps");
  const SparseModel model = io::LoadPoses(io::PoseSource::Parse(pose_source), image_dir);
  if (model.images.empty()) throw InvalidArgument(pose_source + ": no posed image");
  std::vector<TextureView> views;
  std::vector<fs::path> paths;
  for (const auto& [id, image] : model.images) {
    TextureView v;
    v.name = image.name;
    v.camera = model.CameraOf(id);
    views.push_back(std::move(v));
    paths.push_back(image_dir / image.name);
  }
  for (const fs::path& p : paths)
    if (!fs::exists(p)) throw IoError(p.string() + ": image named by the poses does not exist");
  std::vector<std::string> missing_depth(views.size());
  ParallelFor(0, static_cast<std::int64_t>(views.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      TextureView& v = views[static_cast<std::size_t>(i)];
      v.image = io::ReadImage(paths[static_cast<std::size_t>(i)], cv::IMREAD_COLOR);
      if (depth_dir.empty()) continue;
      const std::string stem = fs::path(v.name).stem().string();
      const fs::path d = io::FindDepthMap(depth_dir, stem);
      if (d.empty()) missing_depth[static_cast<std::size_t>(i)] = v.name;
      else v.depth = io::ReadDepthMap(d);
    }
  });
  const auto n_missing = std::count_if(missing_depth.begin(), missing_depth.end(), [](auto& s) { return !s.empty(); });
  if (n_missing > 0) {
    const auto first = std::find_if(missing_depth.begin(), missing_depth.end(), [](auto& s) { return !s.empty(); });
    V2M_LOG_WARN("texture: {} of {} views have no depth map in {} (first: {}); they use ray casting only", n_missing,
                 views.size(), depth_dir.string(), *first);
  }
  CheckViews(views);
  return views;
}

std::size_t ViewBytes(const std::vector<TextureView>& views) {
  std::size_t bytes = 0;
  for (const TextureView& v : views)
    bytes += v.image.total() * v.image.elemSize() + v.depth.depth().size() * sizeof(float) +
             v.depth.confidence().size() * sizeof(float);
  return bytes;
}

}  // namespace v2m::texture
