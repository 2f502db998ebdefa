// Test images shared by the sfm tests: a smooth random texture that corner
// detection, KLT and descriptors can lock on to.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>

namespace v2m::sfm::testing {

// Uniform noise blurred by a Gaussian of `sigma` px and stretched to 0..255,
// 8-bit grey; the same image for a given seed.
inline cv::Mat NoiseTexture(int width, int height, std::uint64_t seed, double sigma = 1.5) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U);
  return out;
}

}  // namespace v2m::sfm::testing
