// Ray casting of a synthetic scene with Embree 3 (the only file that
// includes Embree is renderer.cc).
//
// Colour: 4 rays per pixel on a rotated grid (offsets (±1/8, ±3/8) and
// (±3/8, ∓1/8) pixel), each shaded with the trilinearly filtered texture
// (mip level from the ray's footprint on the surface), a Lambertian sun with
// ambient light and, optionally, cast shadows; rays that miss see a sky
// gradient. Depth: one ray through the pixel centre, z in the camera frame
// (0 where it sees the sky); the face it hits is reported too.
//
// Scenes with point lights or with glossy, transparent or emissive materials
// (scene.h) are shaded per ray instead: the point lights' direct light with
// soft shadows (each of the four rays sees another point of every bulb), a
// glossy surface mixes in the colour of its mirror ray (Schlick's Fresnel
// term, so it depends on the viewing direction: the photo-consistency of
// several views fails there as on a real polished floor), a pane of glass
// lets the light from behind through, tinted, plus a faint reflection. The
// transparent faces are in a second Embree scene that only colour rays see:
// depth, faces, Intersect, Visible and shadows are those of the opaque
// geometry (the depth maps see through glass).
//
// Every pixel depends only on the scene and the camera, so images are
// identical for any thread count (ParallelFor over rows).
#pragma once

#include "v2m/core/camera.h"
#include "v2m/core/depth_map.h"
#include "v2m/synth/scene.h"

#include <opencv2/core.hpp>

#include <limits>
#include <memory>

namespace v2m::synth {

struct RenderOptions {
  bool antialias = true;   // 4 rotated-grid samples per pixel (else the centre ray)
  bool shadows = true;     // cast shadows from the sun
  double ambient = 0.45;   // fraction of the light that is not direct sun
};

struct RenderOutput {
  cv::Mat rgb;             // CV_32FC3, RGB order, 0..255 (not yet quantised)
  DepthMap depth;          // depth of the centre ray, 0 = sky
  cv::Mat face;            // CV_32SC1, face hit by the centre ray, −1 = sky
  cv::Mat glass;           // CV_8UC1, 255 where the centre ray passes a transparent face first
  std::int64_t sky_pixels = 0;
};

class Renderer {
 public:
  // `scene` must outlive the renderer. Throws std::runtime_error when Embree fails.
  explicit Renderer(const Scene& scene);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const Scene& scene() const;

  // Renders `camera` (its intrinsics give the image size; distortion is
  // ignored). With `odd_rows`, the colour of odd rows comes from that camera
  // instead (an interlaced sensor); depth and faces always from `camera`.
  RenderOutput Render(const Camera& camera, const RenderOptions& options, const Camera* odd_rows = nullptr) const;

  struct Hit {
    bool hit = false;
    double t = 0;       // ray parameter: point = origin + t·direction
    int face = -1;
    float u = 0, v = 0; // barycentric coordinates of the hit in the face
  };
  // Opaque faces only (as the depth).
  Hit Intersect(const Vec3d& origin, const Vec3d& direction, double tnear = 0,
                double tfar = std::numeric_limits<double>::infinity()) const;
  // True when nothing lies on the segment from `from` to `to`, ignoring its
  // last `relative_margin` fraction (so that a point on a surface is visible).
  bool Visible(const Vec3d& from, const Vec3d& to, double relative_margin = 1e-4) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace v2m::synth
