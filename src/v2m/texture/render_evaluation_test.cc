// The render evaluation on scenes whose figures are known: a textured plane
// drawn from its own cameras (the photo is the rendering, so coverage 1,
// PSNR +inf, SSIM 1), then with the texture shifted by 4 grey levels (PSNR
// 20·log10(255/4)), half of its faces untextured (textured coverage ½), a
// scene mask from a depth map, and cameras that look past the plane; SSIM
// against its closed forms; and the synthetic urban flight's exact mesh
// textured from its frames and judged against them.
#include "v2m/texture/render_evaluation.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/ply.h"
#include "v2m/testing/testing.h"
#include "v2m/texture/ray_caster.h"
#include "v2m/texture/test_scene.h"
#include "v2m/texture/texturing.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

namespace v2m::texture {
namespace {

namespace fs = std::filesystem;
using testing::AddGrid;
using testing::LookAt;

constexpr double kC1 = (0.01 * 255) * (0.01 * 255);

// A 2×2 plane at z = 0 (x, y in [−1, 1]) of 2·16² triangles, UVs spanning one
// page of smooth random texture with values in [40, 200] (no clipping when
// shifted by a few levels).
struct Plane {
  TriangleMesh mesh;
  std::vector<cv::Mat> pages;
};

Plane TexturedPlane() {
  Plane p;
  AddGrid(p.mesh, -1, -1, 0, 16, 2.0 / 16);
  for (const auto& f : p.mesh.faces)
    for (std::uint32_t v : f)
      p.mesh.wedge_uvs.emplace_back((p.mesh.vertices[v].x() + 1) / 2, (p.mesh.vertices[v].y() + 1) / 2);
  p.mesh.face_texture.assign(p.mesh.faces.size(), 0);
  cv::Mat noise(256, 256, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2);
  cv::normalize(noise, noise, 40, 200, cv::NORM_MINMAX);
  p.pages.push_back(noise);
  return p;
}

// Views looking down at the plane from 1 unit (f = 100 px: 0.01 per pixel,
// a footprint of ±0.8 × ±0.6 inside the plane); the photos are the plane's own renderings.
std::vector<TextureView> OwnViews(const Plane& p) {
  std::vector<TextureView> views;
  const RayCaster caster(p.mesh);
  for (int k = 0; k < 3; ++k) {
    TextureView v;
    v.name = std::string("v").append(std::to_string(k)).append(".png");  // (GCC 12 warns falsely on "v" + string)
    v.camera = LookAt(Vec3d(0.1 * k, -0.05 * k, 1), Vec3d(0.1 * k, -0.05 * k, 0), 160, 120, 100);
    v.image = RenderTextured(caster, p.mesh, p.pages, v.camera).image;
    views.push_back(std::move(v));
  }
  return views;
}

TEST(RenderEvaluation, AModelAgainstItsOwnRenderingsIsPerfect) {
  const Plane plane = TexturedPlane();
  const RenderEvaluation e = EvaluateByRendering(plane.mesh, plane.pages, OwnViews(plane));
  ASSERT_EQ(e.frames.size(), 3u);
  const RenderScores s = ScoresOf(PoolFrames(e));
  EXPECT_EQ(s.coverage, 1.0);
  EXPECT_EQ(s.textured_coverage, 1.0);
  EXPECT_TRUE(std::isinf(s.psnr_db));
  EXPECT_TRUE(std::isinf(s.psnr_all_db));
  EXPECT_NEAR(s.ssim, 1.0, 1e-12);
  EXPECT_EQ(PoolFrames(e).scene_pixels, 3u * 160 * 120);
  EXPECT_EQ(PoolFrames(e).frames_without_depth, 3u);
  // SSIM is taken over the valid region only: 5 px off each border.
  EXPECT_EQ(e.frames[0].sums.ssim_pixels, std::size_t{150 * 110});
}

TEST(RenderEvaluation, AShiftedTextureLosesTheExpectedPsnr) {
  Plane plane = TexturedPlane();
  const std::vector<TextureView> views = OwnViews(plane);
  plane.pages[0] += cv::Scalar::all(4);
  const RenderScores s = ScoresOf(PoolFrames(EvaluateByRendering(plane.mesh, plane.pages, views)));
  EXPECT_NEAR(s.psnr_db, 20 * std::log10(255.0 / 4), 0.02);
  EXPECT_NEAR(s.psnr_all_db, s.psnr_db, 1e-9);  // every scene pixel is textured
  EXPECT_EQ(s.textured_coverage, 1.0);
  // A uniform shift keeps the structure term at 1; the luminance term of
  // window means around 120 is about (2·120·124 + C1) / (120² + 124² + C1).
  EXPECT_LT(s.ssim, 1.0);
  EXPECT_GT(s.ssim, 0.998);
}

TEST(RenderEvaluation, HiddenFacesLowerTexturedCoverageOnly) {
  Plane plane = TexturedPlane();
  const std::vector<TextureView> views = OwnViews(plane);
  for (std::size_t f = 0; f < plane.mesh.faces.size(); ++f) {
    Vec3f c = Vec3f::Zero();
    for (std::uint32_t v : plane.mesh.faces[f]) c += plane.mesh.vertices[v] / 3.0f;
    if (c.x() < 0) plane.mesh.face_texture[f] = -1;  // the faces left of x = 0
  }
  const RenderEvaluation e = EvaluateByRendering(plane.mesh, plane.pages, views);
  // View 0 looks straight down at x = 0: half of its columns see x < 0.
  const RenderScores s0 = e.frames[0].scores;
  EXPECT_EQ(s0.coverage, 1.0);
  EXPECT_NEAR(s0.textured_coverage, 0.5, 1.0 / 160);
  EXPECT_TRUE(std::isinf(s0.psnr_db));  // what is textured is still exact
  EXPECT_TRUE(std::isfinite(s0.psnr_all_db));
  // Views 1 and 2 are moved by +0.1 and +0.2 in x: 10 and 20 more columns of
  // 160 (f = 100 px at 1 unit) see x >= 0.
  EXPECT_NEAR(e.frames[1].scores.textured_coverage, 0.5 + 10.0 / 160, 1.0 / 160);
  EXPECT_NEAR(e.frames[2].scores.textured_coverage, 0.5 + 20.0 / 160, 1.0 / 160);
}

TEST(RenderEvaluation, SceneMaskAndMissesCountAsTheyShould) {
  const Plane plane = TexturedPlane();
  std::vector<TextureView> views = OwnViews(plane);
  views.resize(1);
  // Ground truth sees the scene in the top half of the image only (a depth
  // map of half the resolution: scaled by nearest neighbour).
  views[0].depth = DepthMap(80, 60);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 80; ++x) views[0].depth.at(x, y) = 1;
  const FrameRenderEvaluation masked = EvaluateByRendering(plane.mesh, plane.pages, views).frames[0];
  EXPECT_TRUE(masked.scene_from_depth);
  EXPECT_EQ(masked.sums.scene_pixels, std::size_t{160 * 60});
  EXPECT_EQ(masked.scores.coverage, 1.0);
  // A camera far off to the side sees the plane in part: misses are drawn
  // black, so psnr_all_db is finite while psnr_db stays +inf.
  TextureView side = views[0];
  side.depth = DepthMap();
  side.camera = LookAt(Vec3d(1.3, 0, 1), Vec3d(1.3, 0, 0), 160, 120, 100);
  const RayCaster caster(plane.mesh);
  side.image = RenderTextured(caster, plane.mesh, plane.pages, side.camera).image;
  const FrameRenderEvaluation part = EvaluateByRendering(plane.mesh, plane.pages, {side}).frames[0];
  // Columns with x(world) = 1.3 + (u − 79.5)·0.01 <= 1 hit: u <= 49.5, 50 of 160.
  EXPECT_NEAR(part.scores.coverage, 50.0 / 160, 1.0 / 160);
  EXPECT_EQ(part.scores.coverage, part.scores.textured_coverage);
  EXPECT_TRUE(std::isinf(part.scores.psnr_db));
  // The photo is black where nothing is hit too, so the misses agree.
  EXPECT_TRUE(std::isinf(part.scores.psnr_all_db));
  side.image.setTo(cv::Scalar::all(10));
  const FrameRenderEvaluation grey = EvaluateByRendering(plane.mesh, plane.pages, {side}).frames[0];
  EXPECT_TRUE(std::isfinite(grey.scores.psnr_all_db));
}

TEST(RenderEvaluation, SsimMatchesItsClosedForms) {
  cv::Mat a(40, 50, CV_64F);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(30, 220);
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) a.at<double>(y, x) = u(rng);
  const cv::Mat same = SsimMap(a, a);
  double lo = 1, hi = 1;
  cv::minMaxLoc(same, &lo, &hi);
  EXPECT_NEAR(lo, 1.0, 1e-12);
  EXPECT_NEAR(hi, 1.0, 1e-12);
  // Constants a and b: σ = 0, SSIM = (2ab + C1) / (a² + b² + C1).
  const cv::Mat ssim_const = SsimMap(cv::Mat(20, 20, CV_64F, cv::Scalar(100)), cv::Mat(20, 20, CV_64F, cv::Scalar(140)));
  EXPECT_NEAR(ssim_const.at<double>(10, 10), (2 * 100 * 140 + kC1) / (100 * 100 + 140 * 140 + kC1), 1e-9);
  // A shift by c: the structure term is 1, the luminance term uses the local
  // means μ and μ + c.
  const cv::Mat shifted = SsimMap(a, a + 12);
  cv::Mat mu;
  const cv::Mat k = cv::getGaussianKernel(11, 1.5, CV_64F);
  cv::sepFilter2D(a, mu, CV_64F, k, k, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
  for (int y = 5; y < a.rows - 5; y += 7)
    for (int x = 5; x < a.cols - 5; x += 7) {
      const double m = mu.at<double>(y, x);
      EXPECT_NEAR(shifted.at<double>(y, x), (2 * m * (m + 12) + kC1) / (m * m + (m + 12) * (m + 12) + kC1), 1e-9);
    }
  // Inverted structure: negative correlation gives SSIM < 0.
  EXPECT_LT(cv::mean(SsimMap(a, 250 - a))[0], 0);
  EXPECT_THROW(SsimMap(a, a, {4, 1.5, 64}), InvalidArgument);
}

TEST(RenderEvaluation, ComparisonPictureIsPhotoRenderingError) {
  Plane plane = TexturedPlane();
  std::vector<TextureView> views = OwnViews(plane);
  views.resize(1);
  plane.pages[0] += cv::Scalar::all(32);  // half of the heat map's full scale
  cv::Mat picture;
  EvaluateByRendering(plane.mesh, plane.pages, views, {}, [&](const TextureView& v, const cv::Mat& p) {
    EXPECT_EQ(v.name, "v0.png");
    picture = p;
  });
  ASSERT_EQ(picture.cols, 3 * 160);
  ASSERT_EQ(picture.rows, 120);
  EXPECT_EQ(cv::norm(picture.colRange(0, 160), views[0].image, cv::NORM_INF), 0);
  cv::Mat heat, level(1, 1, CV_8UC1, cv::Scalar(128));
  cv::applyColorMap(level, heat, cv::COLORMAP_TURBO);
  const cv::Vec3b mid = picture.at<cv::Vec3b>(60, 320 + 80);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mid[c], heat.at<cv::Vec3b>(0, 0)[c], 8);
}

TEST(RenderEvaluation, BadInputIsRefused) {
  Plane plane = TexturedPlane();
  const std::vector<TextureView> views = OwnViews(plane);
  plane.mesh.face_texture[3] = 1;  // no page 1
  EXPECT_THROW(EvaluateByRendering(plane.mesh, plane.pages, views), InvalidArgument);
  plane.mesh.face_texture[3] = 0;
  EXPECT_THROW(EvaluateByRendering(plane.mesh, plane.pages, {}), InvalidArgument);
  TexturedRender r;
  r.image = cv::Mat(10, 10, CV_8UC3);
  r.coverage = cv::Mat(10, 10, CV_8UC1);
  EXPECT_THROW(CompareRendering(r, cv::Mat(10, 11, CV_8UC3), {}), InvalidArgument);
  EXPECT_THROW(CompareRendering(r, cv::Mat(10, 10, CV_8UC3), cv::Mat(9, 10, CV_8UC1)), InvalidArgument);
}

// The exact mesh of a small synthetic flight, textured from its frames: the
// scene pixels are all hit, nearly all on textured faces, at the PSNR of
// texture_psnr_test (same dataset); and one thread gives the same sums.
TEST(RenderEvaluation, SyntheticFlightTexturedFromItsFramesScoresHigh) {
  v2m::testing::ScratchDir dir;
  std::string out;
  const fs::path data = dir.path() / "urban";
  ASSERT_EQ(v2m::testing::RunCommand(v2m::testing::CliPath().string() +
                                         " --progress none --log-level warn synth --frames 8 --size 320x240"
                                         " --gt-points 1000 --out " + data.string(),
                                     &out),
            0)
      << out;
  const std::vector<TextureView> views =
      LoadViews(data / "images", "colmap:" + (data / "sparse").string(), data / "depth");
  const TexturedModel model = TextureMesh(io::ReadPly(data / "gt" / "mesh.ply"), views, TextureOptions{});
  const RenderEvaluation e = EvaluateByRendering(model.mesh, model.pages, views);
  const RenderSums sums = PoolFrames(e);
  const RenderScores s = ScoresOf(sums);
  EXPECT_EQ(sums.frames_without_depth, 0u);
  EXPECT_GT(sums.scene_pixels, 0u);  // (the urban flight sees ground up to every image border)
  EXPECT_GE(s.coverage, 0.999);
  EXPECT_GE(s.textured_coverage, 0.95);
  EXPECT_GE(s.psnr_db, 31.0);
  EXPECT_LT(s.psnr_all_db, s.psnr_db + 1e-9);
  EXPECT_GE(s.ssim, 0.8);
  const int threads = ThreadCount();
  SetThreadCount(1);
  const RenderSums one = PoolFrames(EvaluateByRendering(model.mesh, model.pages, views));
  SetThreadCount(threads);
  EXPECT_EQ(one.textured_pixels, sums.textured_pixels);
  EXPECT_EQ(one.textured_sse, sums.textured_sse);
  EXPECT_EQ(one.ssim_sum, sums.ssim_sum);
  EXPECT_EQ(one.scene_sse, sums.scene_sse);
}

}  // namespace
}  // namespace v2m::texture
