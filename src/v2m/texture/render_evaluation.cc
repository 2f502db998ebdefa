#include "v2m/texture/render_evaluation.h"

#include "v2m/core/error.h"
#include "v2m/texture/ray_caster.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace v2m::texture {

void RenderSums::Add(const RenderSums& o) {
  pixels += o.pixels;
  scene_pixels += o.scene_pixels;
  hit_pixels += o.hit_pixels;
  textured_pixels += o.textured_pixels;
  ssim_pixels += o.ssim_pixels;
  textured_sse += o.textured_sse;
  scene_sse += o.scene_sse;
  ssim_sum += o.ssim_sum;
  frames += o.frames;
  frames_without_depth += o.frames_without_depth;
}

double PsnrDb(double sse, double samples) {
  if (samples <= 0) return std::numeric_limits<double>::quiet_NaN();
  if (sse <= 0) return std::numeric_limits<double>::infinity();
  return 10 * std::log10(255.0 * 255.0 * samples / sse);
}

RenderScores ScoresOf(const RenderSums& s) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto ratio = [&](std::size_t a, std::size_t b) { return b ? static_cast<double>(a) / static_cast<double>(b) : nan; };
  RenderScores r;
  r.coverage = ratio(s.hit_pixels, s.scene_pixels);
  r.textured_coverage = ratio(s.textured_pixels, s.scene_pixels);
  r.psnr_db = PsnrDb(s.textured_sse, 3.0 * static_cast<double>(s.textured_pixels));
  r.psnr_all_db = PsnrDb(s.scene_sse, 3.0 * static_cast<double>(s.scene_pixels));
  r.ssim = s.ssim_pixels ? s.ssim_sum / static_cast<double>(s.ssim_pixels) : nan;
  return r;
}

cv::Mat GreyOf(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw InvalidArgument("GreyOf: expected an 8-bit BGR image");
  cv::Mat grey(bgr.size(), CV_64F);
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* p = bgr.ptr<cv::Vec3b>(y);
    auto* g = grey.ptr<double>(y);
    for (int x = 0; x < bgr.cols; ++x) g[x] = 0.114 * p[x][0] + 0.587 * p[x][1] + 0.299 * p[x][2];
  }
  return grey;
}

cv::Mat SsimMap(const cv::Mat& a, const cv::Mat& b, const RenderEvalOptions& o) {
  if (a.type() != CV_64F || b.type() != CV_64F || a.size() != b.size())
    throw InvalidArgument("SsimMap: expected two grey CV_64F images of one size");
  if (o.ssim_window < 3 || o.ssim_window % 2 == 0 || !(o.ssim_sigma > 0))
    throw InvalidArgument("SSIM: the window must be odd and >= 3, sigma > 0; got " + std::to_string(o.ssim_window) +
                          ", " + std::to_string(o.ssim_sigma));
  const cv::Mat k = cv::getGaussianKernel(o.ssim_window, o.ssim_sigma, CV_64F);
  // Each output pixel is a fixed weighted sum of its window, whatever the
  // thread split of OpenCV's filter.
  const auto blur = [&](const cv::Mat& m) {
    cv::Mat out;
    cv::sepFilter2D(m, out, CV_64F, k, k, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    return out;
  };
  const cv::Mat mu_a = blur(a), mu_b = blur(b);
  const cv::Mat aa = blur(a.mul(a)), bb = blur(b.mul(b)), ab = blur(a.mul(b));
  constexpr double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
  cv::Mat ssim(a.size(), CV_64F);
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const double ma = mu_a.at<double>(y, x), mb = mu_b.at<double>(y, x);
      const double va = aa.at<double>(y, x) - ma * ma, vb = bb.at<double>(y, x) - mb * mb;
      const double cov = ab.at<double>(y, x) - ma * mb;
      ssim.at<double>(y, x) = ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
    }
  return ssim;
}

cv::Mat SceneMask(const TextureView& view) {
  if (view.depth.empty()) return {};
  const DepthMap& d = view.depth;
  cv::Mat mask(d.height(), d.width(), CV_8UC1);
  for (int y = 0; y < d.height(); ++y)
    for (int x = 0; x < d.width(); ++x) mask.at<std::uint8_t>(y, x) = d.at(x, y) > 0 ? 255 : 0;
  const cv::Size size(view.camera.intrinsics.width, view.camera.intrinsics.height);
  if (mask.size() != size) cv::resize(mask, mask, size, 0, 0, cv::INTER_NEAREST);
  return mask;
}

namespace {

void CheckSizes(const TexturedRender& render, const cv::Mat& photo, const cv::Mat& scene) {
  if (photo.type() != CV_8UC3 || photo.size() != render.image.size() || render.coverage.size() != photo.size())
    throw InvalidArgument("CompareRendering: the photo must be 8-bit BGR of the rendering's size");
  if (!scene.empty() && (scene.type() != CV_8UC1 || scene.size() != photo.size()))
    throw InvalidArgument("CompareRendering: the scene mask must be 8-bit of the photo's size");
}

double SquaredError(const cv::Vec3b& a, const cv::Vec3b& b) {
  double e = 0;
  for (int c = 0; c < 3; ++c) {
    const double d = static_cast<double>(a[c]) - b[c];
    e += d * d;
  }
  return e;
}

// Pixel counts and squared errors, row by row in a fixed order.
void CountAndCompare(const TexturedRender& render, const cv::Mat& photo, const cv::Mat& scene, RenderSums& s) {
  for (int y = 0; y < photo.rows; ++y) {
    const auto* r = render.image.ptr<cv::Vec3b>(y);
    const auto* p = photo.ptr<cv::Vec3b>(y);
    const auto* cov = render.coverage.ptr<std::uint8_t>(y);
    const auto* m = scene.empty() ? nullptr : scene.ptr<std::uint8_t>(y);
    for (int x = 0; x < photo.cols; ++x) {
      if (m && !m[x]) continue;
      ++s.scene_pixels;
      const double e = SquaredError(r[x], p[x]);
      s.scene_sse += e;
      if (cov[x] == 0) continue;
      ++s.hit_pixels;
      if (cov[x] != 255) continue;
      ++s.textured_pixels;
      s.textured_sse += e;
    }
  }
}

// SSIM summed over the textured scene pixels of the valid region.
void AddSsim(const TexturedRender& render, const cv::Mat& photo, const cv::Mat& scene, const RenderEvalOptions& o,
             RenderSums& s) {
  if (s.textured_pixels == 0) return;
  const cv::Mat ssim = SsimMap(GreyOf(render.image), GreyOf(photo), o);
  const int r = o.ssim_window / 2;
  for (int y = r; y < photo.rows - r; ++y) {
    const auto* cov = render.coverage.ptr<std::uint8_t>(y);
    const auto* m = scene.empty() ? nullptr : scene.ptr<std::uint8_t>(y);
    const auto* v = ssim.ptr<double>(y);
    for (int x = r; x < photo.cols - r; ++x) {
      if (cov[x] != 255 || (m && !m[x])) continue;
      ++s.ssim_pixels;
      s.ssim_sum += v[x];
    }
  }
}

// photo | rendering | heat map of the mean absolute difference.
cv::Mat ComparisonPicture(const TexturedRender& render, const cv::Mat& photo, const cv::Mat& scene,
                          const RenderEvalOptions& o) {
  cv::Mat level(photo.size(), CV_8UC1);
  for (int y = 0; y < photo.rows; ++y)
    for (int x = 0; x < photo.cols; ++x) {
      const cv::Vec3b& a = render.image.at<cv::Vec3b>(y, x);
      const cv::Vec3b& b = photo.at<cv::Vec3b>(y, x);
      const double e = (std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2])) / 3.0;
      level.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(255 * std::min(1.0, e / o.error_full_scale));
    }
  cv::Mat heat;
  cv::applyColorMap(level, heat, cv::COLORMAP_TURBO);
  if (!scene.empty()) heat.setTo(cv::Scalar(0, 0, 0), scene == 0);
  cv::Mat picture;
  cv::hconcat(std::vector<cv::Mat>{photo, render.image, heat}, picture);
  return picture;
}

}  // namespace

FrameRenderEvaluation CompareRendering(const TexturedRender& render, const cv::Mat& photo, const cv::Mat& scene,
                                       const RenderEvalOptions& options, cv::Mat* comparison) {
  CheckSizes(render, photo, scene);
  FrameRenderEvaluation f;
  f.scene_from_depth = !scene.empty();
  RenderSums& s = f.sums;
  s.frames = 1;
  s.frames_without_depth = scene.empty() ? 1 : 0;
  s.pixels = photo.total();
  CountAndCompare(render, photo, scene, s);
  AddSsim(render, photo, scene, options, s);
  f.scores = ScoresOf(s);
  if (comparison) *comparison = ComparisonPicture(render, photo, scene, options);
  return f;
}

RenderEvaluation EvaluateByRendering(const TriangleMesh& mesh, const std::vector<cv::Mat>& pages,
                                     const std::vector<TextureView>& views, const RenderEvalOptions& options,
                                     const ComparisonSink& comparisons) {
  CheckViews(views);
  for (std::size_t f = 0; f < mesh.face_texture.size(); ++f)
    if (mesh.face_texture[f] >= static_cast<std::int32_t>(pages.size()) || (mesh.face_texture[f] >= 0 && !mesh.has_uvs()))
      throw InvalidArgument("render evaluation: face " + std::to_string(f) + " uses texture page " +
                            std::to_string(mesh.face_texture[f]) + " of " + std::to_string(pages.size()) +
                            (mesh.has_uvs() ? "" : " (and the mesh has no UVs)"));
  const RayCaster caster(mesh);
  RenderEvaluation out;
  // Frame after frame: the renderer is parallel inside a frame, and the sums
  // of a frame are taken in row order, so nothing depends on the threads.
  for (const TextureView& v : views) {
    const TexturedRender render = RenderTextured(caster, mesh, pages, v.camera);
    cv::Mat picture;
    out.frames.push_back(CompareRendering(render, v.image, SceneMask(v), options, comparisons ? &picture : nullptr));
    out.frames.back().name = v.name;
    if (comparisons) comparisons(v, picture);
  }
  return out;
}

RenderSums PoolFrames(const RenderEvaluation& e, const std::vector<bool>& selected) {
  if (!selected.empty() && selected.size() != e.frames.size())
    throw InvalidArgument("PoolFrames: the selection has " + std::to_string(selected.size()) + " entries for " +
                          std::to_string(e.frames.size()) + " frames");
  RenderSums total;
  for (std::size_t i = 0; i < e.frames.size(); ++i)
    if (selected.empty() || selected[i]) total.Add(e.frames[i].sums);
  return total;
}

}  // namespace v2m::texture
