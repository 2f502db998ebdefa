// Texturing against synthetic ground truth: a small urban flight rendered
// by `video2mesh synth` (8 frames, 320×240), its exact mesh textured from
// its frames with the exact poses, rendered back from every camera and
// compared with the frames over the covered pixels.
//
// Thresholds from the measurement (build/bench/v2m_texture_eval on the same
// dataset, docs/texture.md): graph + colour adjustment 32.4 dB, best view
// alone 32.9 dB, coverage 0.978, no face textured from a view that does not
// see it. The test asks for 31 dB (1.4 dB below the measurement, 1 dB above
// the 30 dB target for the full flight), coverage 0.95 and zero
// wrong views.
#include "v2m/core/parallel.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/ply.h"
#include "v2m/testing/testing.h"
#include "v2m/texture/texture_evaluation.h"
#include "v2m/texture/texturing.h"

#include <gtest/gtest.h>

namespace v2m::texture {
namespace {

namespace fs = std::filesystem;

class TexturePsnr : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new v2m::testing::ScratchDir;
    std::string out;
    const int rc = v2m::testing::RunCommand(v2m::testing::CliPath().string() +
                                                " --progress none --log-level warn synth --frames 8 --size 320x240"
                                                " --gt-points 1000 --out " + (dir_->path() / "urban").string(),
                                            &out);
    ASSERT_EQ(rc, 0) << out;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path Data() { return dir_->path() / "urban"; }
  static v2m::testing::ScratchDir* dir_;
};
v2m::testing::ScratchDir* TexturePsnr::dir_ = nullptr;

TEST_F(TexturePsnr, GraphWithColourAdjustmentAndBestViewMatchTheFrames) {
  const TriangleMesh mesh = io::ReadPly(Data() / "gt" / "mesh.ply");
  const std::vector<TextureView> views = LoadViews(Data() / "images", "colmap:" + (Data() / "sparse").string());
  ASSERT_EQ(views.size(), 8u);
  std::vector<TextureView> truth = views;
  for (TextureView& v : truth)
    v.depth = io::ReadDepthMap(Data() / "depth" / (fs::path(v.name).stem().string() + ".depth.bin"));
  for (ViewSelectionMethod method : {ViewSelectionMethod::kGraph, ViewSelectionMethod::kBest}) {
    TextureOptions o;
    o.selection.method = method;
    o.color.enabled = method == ViewSelectionMethod::kGraph;
    const TexturedModel model = TextureMesh(mesh, views, o);
    const FrameEvaluation e = EvaluateAgainstFrames(model, views);
    EXPECT_GE(e.pooled.psnr_db, 31.0) << ToString(method);
    EXPECT_GE(e.coverage, 0.95) << ToString(method);
    const ViewCheck check = CheckViewsAgainstDepth(model, truth);
    EXPECT_EQ(check.checked, model.stats.textured_faces);
    EXPECT_EQ(check.wrong, 0u) << ToString(method);
    // Every face has a page: its view's patch, or (no view: face_view −1)
    // the fill page, the last one (UntexturedMode::kFill, the default).
    EXPECT_EQ(model.stats.untextured_faces, 0u);
    for (std::size_t f = 0; f < model.mesh.faces.size(); ++f) {
      ASSERT_GE(model.mesh.face_texture[f], 0) << f;
      if (model.face_view[f] < 0) {
        EXPECT_EQ(model.mesh.face_texture[f] + 1, static_cast<int>(model.pages.size())) << f;
      }
    }
    if (method != ViewSelectionMethod::kGraph) continue;
    // The same model with one thread: identical labels, UVs and pages.
    const int threads = ThreadCount();
    SetThreadCount(1);
    const TexturedModel one = TextureMesh(mesh, views, o);
    SetThreadCount(threads);
    EXPECT_EQ(one.face_view, model.face_view);
    EXPECT_EQ(one.mesh.wedge_uvs, model.mesh.wedge_uvs);
    ASSERT_EQ(one.pages.size(), model.pages.size());
    for (std::size_t p = 0; p < one.pages.size(); ++p) EXPECT_EQ(cv::norm(one.pages[p], model.pages[p], cv::NORM_INF), 0);
  }
}

// The renderer and comparison themselves: a frame against itself is +inf,
// against a frame one grey level off is 20·log10(255) dB.
TEST(TextureComparison, IsExact) {
  TexturedRender r;
  r.image = cv::Mat(10, 10, CV_8UC3, cv::Scalar(100, 100, 100));
  r.coverage = cv::Mat(10, 10, CV_8UC1, cv::Scalar(255));
  EXPECT_TRUE(std::isinf(CompareWithFrame(r, r.image).psnr_db));
  const cv::Mat off(10, 10, CV_8UC3, cv::Scalar(101, 101, 101));
  EXPECT_NEAR(CompareWithFrame(r, off).psnr_db, 20 * std::log10(255.0), 1e-9);
  r.coverage.setTo(0);
  EXPECT_EQ(CompareWithFrame(r, off).covered_pixels, 0u);
}

}  // namespace
}  // namespace v2m::texture
