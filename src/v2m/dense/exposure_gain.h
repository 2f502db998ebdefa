// Per-pair exposure compensation of the SAD cost: frames of a hand-held or
// auto-exposed sequence differ in brightness (the lab's interior: up to 17 %
// between frames 3 apart), which a truncated SAD of ε_max = 10 grey levels
// reads as a mismatch everywhere. Census and ZNCC are invariant to a gain;
// SAD becomes so when the neighbour is scaled by the gain g with
// g · I_k ≈ I_0 before the sweep.
//
// g is measured on the sparse points both frames see: at each point's
// projection the mean grey level over a window in I_0 and in I_k; g = the
// median of their ratios (robust to the points a frame sees occluded or
// specular). Windows touching the border, dark (mean < 8) or saturated
// (> 247) windows are left out.
#pragma once

#include "v2m/core/types.h"

#include <opencv2/core.hpp>

#include <vector>

namespace v2m::dense {

struct ExposureGainOptions {
  int window = 5;          // odd
  int min_points = 20;     // fewer usable points: gain 1
  double min_gain = 0.5, max_gain = 2;  // the measured gain is clamped to this
};

// ref, view: CV_8UC1. ref_px[i] and view_px[i]: the projections of one sparse
// point in I_0 and I_k (pixel (0,0) = centre of the top-left pixel).
// InvalidArgument for images that are not 8-bit grey or lists of other sizes.
double ExposureGain(const cv::Mat& ref, const cv::Mat& view, const std::vector<Vec2d>& ref_px,
                    const std::vector<Vec2d>& view_px, const ExposureGainOptions& options = {});

// grey · gain, rounded and saturated to 8 bits (the image itself when gain = 1).
cv::Mat ApplyGain(const cv::Mat& grey, double gain);

}  // namespace v2m::dense
