#include "v2m/eval/scene_mask.h"

#include "v2m/core/error.h"
#include "v2m/io/image_io.h"

#include <fmt/format.h>

namespace v2m::eval {

namespace fs = std::filesystem;

cv::Mat ReadSceneMask(const fs::path& dir, const std::string& image_name, int width, int height) {
  const fs::path path = dir / (fs::path(image_name).stem().string() + ".png");
  if (!fs::is_regular_file(path)) throw IoError(path.string() + ": no scene mask for " + image_name);
  const cv::Mat mask = io::ReadImage(path, cv::IMREAD_GRAYSCALE);
  if (mask.cols != width || mask.rows != height)
    throw InvalidArgument(fmt::format("{}: scene mask of {}×{} for an image of {}×{}", path.string(), mask.cols,
                                      mask.rows, width, height));
  return mask;
}

DepthMap SceneDepthOf(const cv::Mat& mask) {
  if (mask.empty() || mask.type() != CV_8UC1) throw InvalidArgument("SceneDepthOf: expected a non-empty 8-bit mask");
  DepthMap d(mask.cols, mask.rows);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) d.at(x, y) = mask.at<std::uint8_t>(y, x) != 0 ? 1.f : 0.f;
  return d;
}

}  // namespace v2m::eval
