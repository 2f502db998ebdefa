// Scene pixels given as masks (`video2mesh eval --model --scene-masks DIR`):
// for a scene without ground-truth depth, e.g. an object on a black
// background (the Middlebury temple, bench/temple_model.sh), the pixels that
// show the object are marked by an 8-bit image per view, DIR/<stem>.png,
// non-zero = the pixel sees the scene.
#pragma once

#include "v2m/core/depth_map.h"

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>

namespace v2m::eval {

// DIR/<stem of image_name>.png read as one 8-bit channel. Throws IoError when
// the file is missing or unreadable, InvalidArgument when its size is not
// width × height (the message names the file and both sizes).
cv::Mat ReadSceneMask(const std::filesystem::path& dir, const std::string& image_name, int width, int height);

// The mask as a depth map whose depth is 1 on the scene pixels and 0
// elsewhere: the form in which the rendering evaluation takes its scene
// pixels (ground-truth depth > 0, texture/render_evaluation.h).
DepthMap SceneDepthOf(const cv::Mat& mask);

}  // namespace v2m::eval
