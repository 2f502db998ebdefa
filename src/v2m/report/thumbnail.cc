#include "v2m/report/thumbnail.h"

#include "v2m/io/image_io.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace v2m::report {

void WriteThumbnail(const cv::Mat& image, int width, const std::filesystem::path& out) {
  if (image.cols <= width) return io::WriteImage(out, image);
  cv::Mat small;
  const int height = std::max(1, static_cast<int>(std::lround(double(image.rows) * width / image.cols)));
  cv::resize(image, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  io::WriteImage(out, small);
}

}  // namespace v2m::report
