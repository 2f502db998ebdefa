// Judging a textured model by rendering it (issue 12): the model is drawn
// from each posed frame's camera (textured_renderer.h) and compared with the
// photo, over the pixels that see the scene.
//
// Scene pixels: with a ground-truth depth map for the view, the pixels whose
// ground-truth depth is > 0 (sky and background have none); without, every
// pixel. Over them, per frame and pooled over the pixels of all frames:
//   coverage           scene pixels hit by the model / scene pixels
//   textured_coverage  scene pixels hit on a textured face / scene pixels
//   psnr_db            PSNR (8-bit, all three channels) over the scene pixels
//                      hit on a textured face
//   psnr_all_db        PSNR over all scene pixels, with what the renderer draws
//                      there: vertex colours (or grey) on untextured faces,
//                      black where nothing is hit
//   ssim               mean SSIM (grey = 0.299 R + 0.587 G + 0.114 B, Gaussian
//                      window 11×11, σ = 1.5, C1 = (0.01·255)², C2 = (0.03·255)²,
//                      Wang et al. 2004) over the windows centred on the scene
//                      pixels hit on a textured face whose window lies inside
//                      the image (the standard "valid" region)
// Every sum runs in a fixed order, so the figures do not depend on the
// thread count.
#pragma once

#include "v2m/core/depth_map.h"
#include "v2m/core/triangle_mesh.h"
#include "v2m/texture/textured_renderer.h"
#include "v2m/texture/texture_view.h"

#include <opencv2/core.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace v2m::texture {

struct RenderEvalOptions {
  int ssim_window = 11;     // odd, ≥ 3
  double ssim_sigma = 1.5;
  // Heat map of the comparison picture: the mean absolute difference over
  // the channels, from 0 (dark blue) to this many grey levels (dark red).
  double error_full_scale = 64;
};

// Sums that pool over frames (pixels of several frames add up).
struct RenderSums {
  std::size_t pixels = 0;           // all pixels of the frames
  std::size_t scene_pixels = 0;
  std::size_t hit_pixels = 0;       // scene pixels hit by the model
  std::size_t textured_pixels = 0;  // scene pixels hit on a textured face
  std::size_t ssim_pixels = 0;      // textured pixels whose SSIM window is inside the image
  double textured_sse = 0;          // squared 8-bit differences, 3 channels, over textured pixels
  double scene_sse = 0;             // the same over all scene pixels
  double ssim_sum = 0;              // SSIM summed over the ssim pixels
  std::size_t frames = 0;
  std::size_t frames_without_depth = 0;  // frames whose scene is every pixel

  void Add(const RenderSums& other);
};

struct RenderScores {
  double coverage = 0, textured_coverage = 0;
  double psnr_db = 0, psnr_all_db = 0;  // +inf when equal, NaN without pixels
  double ssim = 0;                      // NaN without pixels
};

RenderScores ScoresOf(const RenderSums& sums);

// PSNR of 8-bit values from a sum of squared errors over `samples` values.
double PsnrDb(double sse, double samples);

struct FrameRenderEvaluation {
  std::string name;
  bool scene_from_depth = false;  // scene pixels from ground-truth depth (else every pixel)
  RenderSums sums;
  RenderScores scores;
};

// Scores one rendering against its photo (CV_8UC3 of the render's size).
// `scene` is CV_8UC1 of the same size (non-zero = sees the scene) or empty
// for every pixel. When `comparison` is given it receives the picture
// photo | rendering | error heat map (CV_8UC3, three times as wide; pixels
// outside the scene are black in the heat map). InvalidArgument for sizes
// or types that do not match.
FrameRenderEvaluation CompareRendering(const TexturedRender& render, const cv::Mat& photo, const cv::Mat& scene,
                                       const RenderEvalOptions& options = {}, cv::Mat* comparison = nullptr);

// The SSIM map of two grey CV_64F images of one size (Gaussian window of
// `options`, reflected borders); only its "valid" region, the pixels at least
// ssim_window / 2 from the border, follows the standard definition.
cv::Mat SsimMap(const cv::Mat& a, const cv::Mat& b, const RenderEvalOptions& options = {});

// Grey CV_64F of an 8-bit BGR image (0.299 R + 0.587 G + 0.114 B).
cv::Mat GreyOf(const cv::Mat& bgr);

// The scene pixels of a view (CV_8UC1 of its image's size): ground-truth
// depth > 0, the depth map scaled to the image by nearest neighbour; empty
// when the view has no depth map.
cv::Mat SceneMask(const TextureView& view);

struct RenderEvaluation {
  std::vector<FrameRenderEvaluation> frames;  // in view order
};

// Called per frame, in view order, with its comparison picture.
using ComparisonSink = std::function<void(const TextureView& view, const cv::Mat& comparison)>;

// Renders `mesh` (wedge UVs and face_texture indexing `pages`; faces without
// a page are drawn as the renderer does) from every view and scores it
// against the view's image, the view's depth map giving its scene pixels.
// InvalidArgument for bad views or a face whose page does not exist,
// GeometryError for a mesh without faces.
RenderEvaluation EvaluateByRendering(const TriangleMesh& mesh, const std::vector<cv::Mat>& pages,
                                     const std::vector<TextureView>& views, const RenderEvalOptions& options = {},
                                     const ComparisonSink& comparisons = {});

// The pooled sums of the frames whose index is selected (all when empty).
RenderSums PoolFrames(const RenderEvaluation& evaluation, const std::vector<bool>& selected = {});

}  // namespace v2m::texture
