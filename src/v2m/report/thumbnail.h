// The report's pictures: depth previews and error heat maps at most a given
// width, so the page stays light.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>

namespace v2m::report {

// Writes `image` as `out`, scaled down (area interpolation) to `width` when wider.
void WriteThumbnail(const cv::Mat& image, int width, const std::filesystem::path& out);

}  // namespace v2m::report
