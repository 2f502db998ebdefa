#include "v2m/sfm/seeded_ransac.h"

#include "v2m/core/error.h"

#include <string>

namespace v2m::sfm {

void RansacOptions::Check() const {
  if (!(noise_angle_rad > 0) || !std::isfinite(noise_angle_rad))
    throw InvalidArgument("RANSAC noise angle " + std::to_string(noise_angle_rad) + " rad: expected a finite value > 0");
  if (!(inlier_sigmas > 0) || !std::isfinite(inlier_sigmas))
    throw InvalidArgument("RANSAC inlier threshold " + std::to_string(inlier_sigmas) + " sigma: expected > 0");
  if (!(probability > 0 && probability < 1))
    throw InvalidArgument("RANSAC probability " + std::to_string(probability) + ": expected a value in (0, 1)");
  if (max_iterations < 1)
    throw InvalidArgument("RANSAC iterations " + std::to_string(max_iterations) + ": expected at least 1");
}

}  // namespace v2m::sfm
