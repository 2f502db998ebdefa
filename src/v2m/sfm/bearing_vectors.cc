#include "v2m/sfm/bearing_vectors.h"

#include "v2m/core/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace v2m::sfm {

Vec3d PixelToBearing(const Intrinsics& intrinsics, const Vec2d& pixel) {
  return intrinsics.Unproject(pixel).normalized();
}

double PixelNoiseToAngle(const Intrinsics& intrinsics, double sigma_px) {
  return sigma_px / std::sqrt(intrinsics.fx * intrinsics.fy);
}

double AngleBetween(const Vec3d& a, const Vec3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

Intrinsics InitialIntrinsics(int width, int height, std::optional<double> focal_px) {
  if (width <= 0 || height <= 0)
    throw InvalidArgument("initial camera: image size " + std::to_string(width) + "x" + std::to_string(height) +
                          ": expected positive width and height");
  const double focal = focal_px.value_or(kDefaultFocalFactor * std::max(width, height));
  if (!(focal > 0) || !std::isfinite(focal))
    throw InvalidArgument("initial camera: focal length " + std::to_string(focal) +
                          " px: expected a finite value > 0");
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = focal;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

std::vector<std::vector<Vec3d>> TrackBearings(const TrackSet& tracks, const Intrinsics& intrinsics) {
  std::vector<std::vector<Vec3d>> out(tracks.tracks.size());
  for (std::size_t t = 0; t < tracks.tracks.size(); ++t) {
    const auto& obs = tracks.tracks[t].observations;
    out[t].reserve(obs.size());
    for (const Observation& o : obs) {
      try {
        out[t].push_back(PixelToBearing(intrinsics, o.pixel));
      } catch (const GeometryError& e) {
        throw GeometryError("track " + std::to_string(t) + ", frame " + std::to_string(o.frame) + ": " + e.what());
      }
    }
  }
  return out;
}

}  // namespace v2m::sfm
