#include "v2m/report/report_stage.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/io/colmap.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"
#include "v2m/io/obj.h"
#include "v2m/io/ply.h"
#include "v2m/texture/textured_renderer.h"
#include "v2m/report/base64.h"
#include "v2m/report/viewer_bundle.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <regex>

namespace v2m::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using v2m::testing::ReadFileBytes;
using v2m::testing::ScratchDir;
using v2m::testing::WriteFileBytes;

constexpr int kW = 40, kH = 30;

// d(x, y) = 10 + 0.1 x: depths 10 ... 13.9.
DepthMap TruthDepth() {
  DepthMap d(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) d.at(x, y) = 10.f + 0.1f * static_cast<float>(x);
  return d;
}

// A square grid of 2·n² triangles in the plane z = `z` over [0, side_x] × [0, 10].
TriangleMesh Plane(double side_x, double z, int n = 10) {
  TriangleMesh mesh;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      mesh.vertices.emplace_back(static_cast<float>(side_x * i / n), static_cast<float>(10.0 * j / n), static_cast<float>(z));
  const auto v = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      mesh.faces.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  return mesh;
}

// A ground-truth dataset: frames f0, f1, f2, f4 (f4 is not in the run), a
// weak-texture mask for f1 (rows y < 12), the plane z = 0 over [0,10]² as
// the mesh, scene diagonal 100 (tolerances 0.2 and 0.5).
fs::path MakeGroundTruth(const fs::path& gt) {
  for (const char* stem : {"f0", "f1", "f2", "f4"}) io::WriteDepthMap(gt / "depth" / (std::string(stem) + ".depth.bin"), TruthDepth());
  cv::Mat weak(kH, kW, CV_8U, cv::Scalar(0));
  weak.rowRange(0, 12).setTo(255);
  io::WriteImage(gt / "gt" / "weak" / "f1.png", weak);
  io::WritePly(gt / "gt" / "mesh.ply", Plane(10, 0));
  WriteFileBytes(gt / "dataset.json", R"({"generator": "test", "scene_diagonal": 100.0})");
  return gt;
}

// ---- the rendering section's scene: the plane z = 0 over [0,10]², textured
// where x < 5 (faces of the cells i < 5), untextured elsewhere, seen by 40×30
// pinhole cameras (f = 40, principal point (19.5, 14.5)) at z = −10 looking
// along +z. Pixel u of a camera centred over x = c sees x = c − 4.875 + u / 4
// and y in [1.375, 8.625]: no pixel centre lies on a grid line.

TriangleMesh TexturedPlane() {
  TriangleMesh mesh = Plane(10, 0);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    float cx = 0;
    for (int k = 0; k < 3; ++k) {
      const Vec3f& v = mesh.vertices[mesh.faces[f][k]];
      mesh.wedge_uvs.emplace_back(v.x() / 10, v.y() / 10);
      cx += v.x() / 3;
    }
    mesh.face_texture.push_back(cx < 5 ? 0 : -1);
  }
  return mesh;
}

// Smooth colours in 40..200, so that the photos' +10 never saturates.
cv::Mat TexturePage() {
  cv::Mat page(64, 64, CV_8UC3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) page.at<cv::Vec3b>(y, x) = cv::Vec3b(40 + 2 * x, 40 + 2 * y, 120 + x - y);
  return page;
}

Camera PlaneCamera(double centre_x) {
  Camera camera;
  camera.intrinsics.width = kW;
  camera.intrinsics.height = kH;
  camera.intrinsics.fx = camera.intrinsics.fy = 40;
  camera.intrinsics.cx = 19.5;
  camera.intrinsics.cy = 14.5;
  camera.pose = Pose::FromCenter(Mat3d::Identity(), Vec3d(centre_x, 5, -10));
  return camera;
}

// The photos are the model's rendering + 10 grey levels in every channel:
// over the textured pixels the MSE is exactly 100 (PSNR 28.13 dB).
constexpr double kPhotoOffset = 10;
const double kPhotoPsnr = 10 * std::log10(255.0 * 255.0 / (kPhotoOffset * kPhotoOffset));

cv::Mat PhotoFrom(const Camera& camera) {
  const TriangleMesh mesh = TexturedPlane();
  const texture::RayCaster caster(mesh);
  cv::Mat photo = texture::RenderTextured(caster, mesh, {TexturePage()}, camera).image;
  cv::add(photo, cv::Scalar::all(kPhotoOffset), photo);
  return photo;
}

// Input frames f0, f1, f2 centred over x = 5, 5.5, 5.25 (they miss 0, 2, 1
// of 40 columns beyond x = 10; textured are the columns with x < 5: 20, 18,
// 19); held out f4 over x = 4.5 (misses 2 columns below x = 0, 20 textured).
const std::vector<std::pair<std::string, double>> kInputFrames = {{"f0", 5.0}, {"f1", 5.5}, {"f2", 5.25}};
const std::pair<std::string, double> kHeldOutFrame = {"f4", 4.5};

// The COLMAP text model of `views` in `sparse`.
void WritePoses(const std::vector<std::pair<std::string, double>>& views, const fs::path& sparse) {
  SparseModel model;
  model.cameras[1] = {1, CameraModel::kPinhole, PlaneCamera(0).intrinsics};
  std::uint32_t id = 1;
  for (const auto& [stem, x] : views) {
    SparseImage image;
    image.id = id++;
    image.camera_id = 1;
    image.name = stem + ".png";
    image.set_pose(PlaneCamera(x).pose);
    model.images[image.id] = image;
  }
  io::WriteColmapModel(model, sparse, io::ColmapFormat::kText);
}

struct RunSpec {
  bool with_tessellate = true, with_model = true;
  TriangleMesh model = Plane(10, 0);
  std::string glb = std::string("glTF\x02\x00\x00\x00-not-a-real-model-\xff", 27);
  bool with_cameras = false;  // frames and sparse stages with the photos and poses above
  bool held_out = false;      // and the held-out frame f4
  bool textured_obj = false;  // the model stage writes model.obj (+ MTL, page) of TexturedPlane()
};

// The frames and sparse stages of the rendering scene (`held_out`: with f4
// in their holdout/ folders).
void AddCameraStages(pipeline::StageRunner& runner, bool held_out, std::vector<std::string>& present) {
  runner.Add({"frames", {}, {}, {{"held_out", held_out}}, [held_out](const pipeline::StageContext& c) {
                for (const auto& [stem, x] : kInputFrames) io::WriteImage(c.output_dir / (stem + ".png"), PhotoFrom(PlaneCamera(x)));
                if (held_out)
                  io::WriteImage(c.output_dir / "holdout" / (kHeldOutFrame.first + ".png"),
                                 PhotoFrom(PlaneCamera(kHeldOutFrame.second)));
              }});
  runner.Add({"sparse", {}, {"frames"}, json::object(), [held_out](const pipeline::StageContext& c) {
                WritePoses(kInputFrames, c.output_dir);
                if (held_out) WritePoses({kHeldOutFrame}, c.output_dir / "holdout");
              }});
  present.insert(present.end(), {"frames", "sparse"});
}

// A real StageRunner with depth, tessellate and model stages writing known
// files, then the report stage; returns the report folder.
fs::path RunPipeline(const fs::path& work, const ReportOptions& options, const RunSpec& spec = {}) {
  pipeline::StageRunner runner(pipeline::Workspace::Open(work), {{"images", "/data/frames"}}, {{"preset", "test"}});
  std::vector<std::string> present;
  if (spec.with_cameras) AddCameraStages(runner, spec.held_out, present);
  present.push_back("depth");
  runner.Add({"depth", {}, {}, {{"method", "test"}}, [](const pipeline::StageContext& c) {
                const DepthMap truth = TruthDepth();
                io::WriteDepthMap(c.output_dir / "f0.depth.bin", truth);
                DepthMap f1 = truth;  // rows y < 6 (20 %) 3 % too far
                for (int y = 0; y < 6; ++y)
                  for (int x = 0; x < kW; ++x) f1.at(x, y) *= 1.03f;
                io::WriteDepthMap(c.output_dir / "f1.depth.bin", f1);
                DepthMap f2 = truth;  // columns x < 10 (25 %) without depth
                for (int y = 0; y < kH; ++y)
                  for (int x = 0; x < 10; ++x) f2.at(x, y) = 0;
                io::WriteDepthMap(c.output_dir / "f2.depth.bin", f2);
                io::WriteDepthMap(c.output_dir / "f3.depth.bin", truth);  // no ground truth
                for (const char* stem : {"f0", "f1", "f2", "f3"})
                  io::WriteDepthPreview(c.output_dir / (std::string(stem) + ".png"), truth);
                WriteFileBytes(c.output_dir / "depth.json", R"({"frames": 4, "note": "depth summary"})");
              }});
  if (spec.with_tessellate) {
    present.push_back("tessellate");
    runner.Add({"tessellate", {}, {"depth"}, json::object(), [](const pipeline::StageContext& c) {
                  WriteFileBytes(c.output_dir / "summary.json", R"({"fusion": "lift", "triangles": 200})");
                }});
  }
  if (spec.with_model) {
    present.push_back("model");
    runner.Add({"model", {}, {"depth"}, json::object(), [&spec](const pipeline::StageContext& c) {
                  io::WritePly(c.output_dir / "model.ply", spec.model);
                  WriteFileBytes(c.output_dir / "model.glb", spec.glb);
                  WriteFileBytes(c.output_dir / "texture.json", R"({"pages": 1})");
                  if (spec.textured_obj) io::WriteObj(c.output_dir / "model.obj", TexturedPlane(), {TexturePage()});
                }});
  }
  runner.Add(MakeReportStage(options, present));
  runner.Run();
  return work / "report";
}

json ReadJson(const fs::path& path) { return json::parse(ReadFileBytes(path)); }

const json& StageNamed(const json& report, const std::string& name) {
  for (const auto& s : report["stages"])
    if (s["name"] == name) return s;
  throw std::runtime_error("no stage " + name);
}

const json& FrameNamed(const json& depth, const std::string& name) {
  for (const auto& f : depth["frames"])
    if (f["frame"] == name) return f;
  throw std::runtime_error("no frame " + name);
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override { options_.gt = MakeGroundTruth(dir_ / "gt"); }
  ScratchDir dir_;
  ReportOptions options_;
};

TEST_F(ReportTest, DepthFiguresPerFrameAndOverAllFrames) {
  const json r = ReadJson(RunPipeline(dir_ / "work", options_) / "report.json");
  const json& depth = r["evaluation"]["depth"];
  ASSERT_EQ(depth["frames"].size(), 3u);
  const json& f0 = FrameNamed(depth, "f0")["headline"];
  EXPECT_DOUBLE_EQ(f0["within_1pct"].get<double>(), 1.0);  // equal to the truth
  EXPECT_DOUBLE_EQ(f0["density"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(f0["median_relative_error"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(f0["n_b_permille"].get<double>(), 0.0);
  EXPECT_TRUE(f0["weak"].is_null());  // no mask for f0
  const json& f1 = FrameNamed(depth, "f1")["headline"];
  EXPECT_NEAR(f1["within_1pct"].get<double>(), 0.8, 1e-12);  // 6 of 30 rows 3 % off
  EXPECT_NEAR(f1["n_b_permille"].get<double>(), 200.0, 1e-9);  // 3 % ≥ 13 labels of 128 over 10..13.9
  EXPECT_NEAR(f1["weak"]["within_1pct"].get<double>(), 0.5, 1e-12);  // 6 of the 12 weak rows
  EXPECT_DOUBLE_EQ(f1["weak"]["density"].get<double>(), 1.0);
  const json& f2 = FrameNamed(depth, "f2")["headline"];
  EXPECT_NEAR(f2["density"].get<double>(), 0.75, 1e-12);
  EXPECT_NEAR(f2["within_1pct"].get<double>(), 0.75, 1e-12);  // missing pixels count as outside

  const json& all = depth["summary"]["headline"];
  EXPECT_NEAR(all["within_1pct"].get<double>(), (1200 + 960 + 900) / 3600.0, 1e-12);
  EXPECT_NEAR(all["density"].get<double>(), 3300 / 3600.0, 1e-12);
  EXPECT_NEAR(all["n_b_permille"].get<double>(), 1000.0 * 240 / 3300, 1e-9);
  EXPECT_NEAR(all["weak"]["within_1pct"].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(depth["frames_without_truth"], json::array({"f3"}));
  EXPECT_EQ(depth["truths_without_estimate"], json::array({"f4"}));
  EXPECT_NEAR(r["headline"]["depth_within_1pct"].get<double>(), 3060 / 3600.0, 1e-12);
}

TEST_F(ReportTest, ErrorImagesShowThePerturbedRows) {
  const fs::path report = RunPipeline(dir_ / "work", options_);
  const cv::Mat f1 = io::ReadImage(report / "error_f1.png");
  ASSERT_EQ(f1.cols, kW);
  ASSERT_EQ(f1.rows, kH);
  EXPECT_NE(f1.at<cv::Vec3b>(2, 20), f1.at<cv::Vec3b>(20, 20));  // 3 % error vs none
  EXPECT_EQ(f1.at<cv::Vec3b>(20, 20), io::ReadImage(report / "error_f0.png").at<cv::Vec3b>(20, 20));
  EXPECT_TRUE(fs::exists(report / "depth_f3.png"));  // previews of every depth map, truth or not
  EXPECT_FALSE(fs::exists(report / "error_f3.png"));
}

TEST_F(ReportTest, MeshEqualToTheTruthScoresOne) {
  const json r = ReadJson(RunPipeline(dir_ / "work", options_) / "report.json");
  const json& mesh = r["evaluation"]["mesh"];
  ASSERT_EQ(mesh["scores"].size(), 2u);
  EXPECT_NEAR(mesh["scores"][0]["tolerance"].get<double>(), 0.2, 1e-12);  // 0.2 % of the diagonal 100
  for (const auto& s : mesh["scores"]) EXPECT_DOUBLE_EQ(s["f_score"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(r["headline"]["f_score"].get<double>(), 1.0);
  EXPECT_NEAR(mesh["hausdorff"].get<double>(), 0.0, 1e-6);
}

TEST_F(ReportTest, ShiftedMeshScoresByTolerance) {
  RunSpec spec;
  spec.model = Plane(10, 0.3);  // every distance is 0.3: within τ = 0.5, beyond τ = 0.2
  const json r = ReadJson(RunPipeline(dir_ / "work", options_, spec) / "report.json");
  const json& scores = r["evaluation"]["mesh"]["scores"];
  EXPECT_DOUBLE_EQ(scores[0]["f_score"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(scores[1]["f_score"].get<double>(), 1.0);
  EXPECT_NEAR(r["evaluation"]["mesh"]["accuracy"]["distances"]["median"].get<double>(), 0.3, 1e-6);
}

TEST_F(ReportTest, HalfMeshHasHalfTheRecall) {
  RunSpec spec;
  spec.model = Plane(5, 0);  // truth within τ of x ≤ 5: (5 + τ) / 10 of its area
  const json r = ReadJson(RunPipeline(dir_ / "work", options_, spec) / "report.json");
  const json& s = r["evaluation"]["mesh"]["scores"][1];
  EXPECT_DOUBLE_EQ(s["precision"].get<double>(), 1.0);
  EXPECT_NEAR(s["recall"].get<double>(), 0.55, 0.01);
  EXPECT_NEAR(s["f_score"].get<double>(), 2 * 0.55 / 1.55, 0.01);
}

TEST_F(ReportTest, StagesCarryTheManifestsFiguresAndSummariesVerbatim) {
  const fs::path report = RunPipeline(dir_ / "work", options_);
  const json r = ReadJson(report / "report.json");
  const json manifest = ReadJson(dir_ / "work" / "manifest.json");
  EXPECT_EQ(r["inputs"], manifest["inputs"]);
  EXPECT_EQ(r["options"], manifest["options"]);
  double total = 0;
  for (const auto& record : manifest["stages"]) {
    if (record["name"] == "report") continue;
    const json& s = StageNamed(r, record["name"]);
    EXPECT_EQ(s["status"], "complete");
    EXPECT_EQ(s["wall_s"], record["wall_s"]);
    EXPECT_EQ(s["peak_rss_mb"], record["peak_rss_mb"]);
    total += record["wall_s"].get<double>();
  }
  EXPECT_EQ(r["stages"].size(), 3u);
  EXPECT_DOUBLE_EQ(r["total_wall_s"].get<double>(), total);
  EXPECT_EQ(StageNamed(r, "depth")["summary"], json::parse(R"({"frames": 4, "note": "depth summary"})"));
  EXPECT_EQ(StageNamed(r, "tessellate")["summary"], json::parse(R"({"fusion": "lift", "triangles": 200})"));
  EXPECT_EQ(StageNamed(r, "model")["summary"], json::parse(R"({"pages": 1})"));
  EXPECT_TRUE(r["stages_missing"].empty());
}

TEST_F(ReportTest, ModelScriptCarriesTheGlbAndTheViewerIsTheBundle) {
  RunSpec spec;
  const fs::path report = RunPipeline(dir_ / "work", options_, spec);
  const std::string html = ReadFileBytes(report / "report.html");
  if (ViewerBundle().empty()) {
    EXPECT_FALSE(fs::exists(report / "viewer.js"));
    EXPECT_NE(html.find("id=\"viewer-missing\""), std::string::npos);
    GTEST_SKIP() << "built without the viewer (no npm, or V2M_REPORT_VIEWER=OFF)";
  }
  EXPECT_EQ(ReadFileBytes(report / "viewer.js"), std::string(ViewerBundle()));
  const std::string model = ReadFileBytes(report / "model.js");
  EXPECT_NE(model.find("window.V2M_MODEL_GLB_BASE64 = \"" + Base64Encode(spec.glb) + "\";"), std::string::npos);
  EXPECT_NE(html.find("<canvas id=\"viewer-canvas\">"), std::string::npos);
  EXPECT_LT(html.find("<script src=\"model.js\">"), html.find("<script src=\"viewer.js\">"));
}

TEST_F(ReportTest, HtmlLoadsNothingFromTheNetworkAndShowsTheFScore) {
  RunSpec spec;
  spec.model = Plane(5, 0);
  const fs::path report = RunPipeline(dir_ / "work", options_, spec);
  const std::string html = ReadFileBytes(report / "report.html");
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_FALSE(std::regex_search(html, std::regex(R"((src|href)\s*=\s*"(//|[a-z]+:))")));
  // Every local file the page names is in the report folder.
  const std::regex local(R"re((src|href)="([^"]+)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), local); it != std::sregex_iterator(); ++it)
    EXPECT_TRUE(fs::exists(report / (*it)[2].str())) << (*it)[2].str();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, std::regex(R"re(id="f-score">([0-9.]+)<)re")));
  const double f = ReadJson(report / "report.json")["headline"]["f_score"].get<double>();
  EXPECT_GT(f, 0.5);
  EXPECT_LT(f, 0.9);
  EXPECT_EQ(m[1].str(), fmt::format("{:.4f}", f));
}

// The layout of issue 12 on a real run's report: the model right under the
// headline, per-frame figures as plots with their tables folded, the depth
// maps as a grid of depth | error tiles.
TEST_F(ReportTest, PageShowsTheModelFirstThenPlotsWithFoldedTables) {
  const std::string html = ReadFileBytes(RunPipeline(dir_ / "work", options_) / "report.html");
  const std::size_t headline = html.find("id=\"headline\""), depth = html.find("id=\"depth-section\"");
  const std::size_t viewer = html.find(ViewerBundle().empty() ? "id=\"viewer-missing\"" : "id=\"viewer\"");
  ASSERT_NE(headline, std::string::npos);
  ASSERT_NE(viewer, std::string::npos);
  EXPECT_LT(headline, viewer);
  EXPECT_EQ(html.find("<h2", headline), html.find("<h2", viewer));  // nothing between them
  EXPECT_LT(viewer, depth);
  EXPECT_LT(html.find("id=\"mesh-metrics\""), depth);
  for (const char* plot : {"plot-depth-accuracy", "plot-depth-error", "plot-stage-time"})
    EXPECT_NE(html.find(std::string("<svg id=\"") + plot + "\""), std::string::npos) << plot;
  // Three frames with ground truth: three dots per series of the accuracy plot.
  const std::size_t accuracy = html.find("<svg id=\"plot-depth-accuracy\"");
  const std::string svg = html.substr(accuracy, html.find("</svg>", accuracy) - accuracy);
  EXPECT_NE(svg.find("<title>f1: within 1 % 80.00 %</title>"), std::string::npos);
  const std::size_t table = html.find("id=\"depth-metrics\"");
  const std::size_t open = html.rfind("<details", table), close = html.rfind("</details>", table);
  ASSERT_NE(open, std::string::npos);  // the table is folded in a <details>
  EXPECT_TRUE(close == std::string::npos || close < open);
  const std::size_t grid = html.find("id=\"depth-grid\"");
  ASSERT_NE(grid, std::string::npos);
  const std::string tiles = html.substr(grid, html.find("</div>\n", grid) - grid);
  std::size_t n = 0;
  for (std::size_t at = tiles.find("class=\"tile"); at != std::string::npos; at = tiles.find("class=\"tile", at + 1)) ++n;
  EXPECT_EQ(n, 4u);  // f0 … f3, f3 without an error picture (no ground truth)
  EXPECT_NE(tiles.find("<img src=\"depth_f1.png\" alt=\"inverse depth f1\" data-label=\"inverse depth\"><img "
                       "src=\"error_f1.png\""), std::string::npos);
}

TEST_F(ReportTest, AbsentStagesAreLeftOut) {
  RunSpec spec;
  spec.with_tessellate = false;
  spec.with_model = false;
  const fs::path report = RunPipeline(dir_ / "work", options_, spec);
  const json r = ReadJson(report / "report.json");
  EXPECT_EQ(r["stages_missing"], json::array({"tessellate", "model"}));
  EXPECT_TRUE(r["model"].is_null());
  EXPECT_TRUE(r["evaluation"]["mesh"].is_null());
  EXPECT_TRUE(r["headline"]["f_score"].is_null());
  EXPECT_FALSE(r["evaluation"]["depth"].is_null());
  const std::string html = ReadFileBytes(report / "report.html");
  EXPECT_EQ(html.find("id=\"viewer"), std::string::npos);  // neither the viewer nor a note about it
  EXPECT_EQ(html.find("id=\"f-score\""), std::string::npos);
  EXPECT_FALSE(fs::exists(report / "model.js"));
}

TEST_F(ReportTest, WithoutGroundTruthThereIsNoEvaluation) {
  const json r = ReadJson(RunPipeline(dir_ / "work", ReportOptions{}) / "report.json");
  EXPECT_TRUE(r["evaluation"].is_null());
  EXPECT_EQ(r["depth_previews"].size(), 4u);
  EXPECT_FALSE(fs::exists(dir_ / "work" / "report" / "error_f0.png"));
}

// ---- the rendering section

RunSpec RenderingSpec(bool held_out) {
  RunSpec spec;
  spec.with_cameras = true;
  spec.held_out = held_out;
  spec.textured_obj = true;
  return spec;
}

const json& RenderedFrame(const json& rendering, const std::string& name) {
  for (const auto& f : rendering["frames"])
    if (f["name"] == name) return f;
  throw std::runtime_error("no rendered frame " + name);
}

TEST_F(ReportTest, RenderingScoresTheModelFromTheInputAndHeldOutCameras) {
  options_.thumbnail_width = 20;  // the 40-px panels are halved
  const fs::path report = RunPipeline(dir_ / "work", options_, RenderingSpec(true));
  const json r = ReadJson(report / "report.json");
  const json& rendering = r["rendering"];
  ASSERT_TRUE(rendering.is_object());
  EXPECT_EQ(rendering["model"], "model/model.obj");
  EXPECT_EQ(rendering["scene_pixels"], "ground-truth depth > 0");
  ASSERT_EQ(rendering["frames"].size(), 4u);
  std::vector<std::string> order;
  for (const auto& f : rendering["frames"]) order.push_back(f["name"]);
  EXPECT_EQ(order, (std::vector<std::string>{"f0.png", "f1.png", "f2.png", "f4.png"}));  // held out among them
  // Per frame: coverage and textured coverage by the columns, PSNR of the +10 offset.
  const std::map<std::string, std::pair<double, double>> columns = {
      {"f0.png", {40, 20}}, {"f1.png", {38, 18}}, {"f2.png", {39, 19}}, {"f4.png", {38, 20}}};
  for (const auto& [name, hit] : columns) {
    const json& f = RenderedFrame(rendering, name);
    EXPECT_EQ(f["held_out"], name == "f4.png") << name;
    EXPECT_NEAR(f["coverage"].get<double>(), hit.first / kW, 1e-12) << name;
    EXPECT_NEAR(f["textured_coverage"].get<double>(), hit.second / kW, 1e-12) << name;
    EXPECT_NEAR(f["psnr_db"].get<double>(), kPhotoPsnr, 1e-9) << name;
    // Over all scene pixels too: the photo is the rendering + 10 everywhere, grey and black included.
    EXPECT_NEAR(f["psnr_all_db"].get<double>(), kPhotoPsnr, 1e-9) << name;
    EXPECT_GT(f["ssim"].get<double>(), 0.5) << name;
    EXPECT_LE(f["ssim"].get<double>(), 1.0) << name;
  }
  const json& input = rendering["input_views"];
  EXPECT_EQ(input["frames"], 3);
  EXPECT_NEAR(input["coverage"].get<double>(), 117.0 / 120, 1e-12);
  EXPECT_NEAR(input["textured_coverage"].get<double>(), 57.0 / 120, 1e-12);
  EXPECT_EQ(rendering["held_out"]["frames"], 1);
  EXPECT_NEAR(rendering["held_out"]["textured_coverage"].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(rendering["overall"]["frames"], 4);
  EXPECT_EQ(r["headline"]["textured_coverage"], input["textured_coverage"]);
  EXPECT_NEAR(r["headline"]["psnr_db"].get<double>(), kPhotoPsnr, 1e-9);
  EXPECT_NEAR(r["headline"]["novel_view_psnr_db"].get<double>(), kPhotoPsnr, 1e-9);
}

// The tests below go without ground truth: its mesh evaluation is the slow part.
TEST_F(ReportTest, RenderingPicturesAreSmallJpegsInsideTheReportFolder) {
  ReportOptions options;
  options.thumbnail_width = 20;
  const fs::path report = RunPipeline(dir_ / "work", options, RenderingSpec(true));
  const json r = ReadJson(report / "report.json");
  const std::string html = ReadFileBytes(report / "report.html");
  std::size_t bytes = 0;
  for (const auto& f : r["rendering"]["frames"]) {
    const fs::path picture = f["comparison"].get<std::string>();
    EXPECT_TRUE(picture.is_relative()) << picture;
    EXPECT_EQ(picture.lexically_normal().string().rfind("..", 0), std::string::npos) << picture;
    const cv::Mat image = cv::imread((report / picture).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << picture;
    EXPECT_EQ(image.cols, 3 * 20);  // photo | rendering | error, each halved
    EXPECT_EQ(image.rows, 15);
    EXPECT_EQ(ReadFileBytes(report / picture).substr(0, 2), "\xff\xd8");  // JPEG
    EXPECT_NE(html.find("<img src=\"" + picture.generic_string() + "\""), std::string::npos) << picture;
    bytes += fs::file_size(report / picture);
  }
  EXPECT_EQ(r["rendering"]["pictures_bytes"], bytes);
  const std::regex local(R"re((src|href)="([^"]+)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), local); it != std::sregex_iterator(); ++it)
    EXPECT_TRUE(fs::exists(report / (*it)[2].str())) << (*it)[2].str();
  EXPECT_NE(html.find("id=\"novel-view-psnr\""), std::string::npos);
}

TEST_F(ReportTest, WithoutHeldOutFramesThereAreNoNovelViewFigures) {
  const fs::path report = RunPipeline(dir_ / "work", options_, RenderingSpec(false));
  const json r = ReadJson(report / "report.json");
  const json& rendering = r["rendering"];
  ASSERT_TRUE(rendering.is_object());
  EXPECT_EQ(rendering["frames"].size(), 3u);
  EXPECT_FALSE(rendering.contains("held_out"));
  EXPECT_FALSE(rendering.contains("input_views"));  // every frame is an input: "overall"
  for (const auto& f : rendering["frames"]) EXPECT_EQ(f["held_out"], false);
  EXPECT_NEAR(r["headline"]["textured_coverage"].get<double>(), 57.0 / 120, 1e-12);
  EXPECT_TRUE(r["headline"]["novel_view_psnr_db"].is_null());
  const std::string html = ReadFileBytes(report / "report.html");
  EXPECT_NE(html.find("id=\"psnr\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"novel-view-psnr\""), std::string::npos);
}

TEST_F(ReportTest, RenderingEveryKthInputFrameAndEveryHeldOutOne) {
  ReportOptions options;
  options.rendering_every = 2;
  const json r = ReadJson(RunPipeline(dir_ / "work", options, RenderingSpec(true)) / "report.json");
  std::vector<std::string> order;
  for (const auto& f : r["rendering"]["frames"]) order.push_back(f["name"]);
  EXPECT_EQ(order, (std::vector<std::string>{"f0.png", "f2.png", "f4.png"}));
  EXPECT_EQ(r["rendering"]["views"], json::parse(R"({"input": 3, "input_rendered": 2, "held_out": 1})"));
  EXPECT_FALSE(fs::exists(dir_ / "work" / "report" / "rendering" / "f1.jpg"));
}

TEST_F(ReportTest, RenderingDoesNotDependOnTheThreadCount) {
  const int threads = ThreadCount();
  SetThreadCount(1);
  json one = ReadJson(RunPipeline(dir_ / "one", {}, RenderingSpec(true)) / "report.json")["rendering"];
  SetThreadCount(threads);
  json all = ReadJson(RunPipeline(dir_ / "all", {}, RenderingSpec(true)) / "report.json")["rendering"];
  for (json* j : {&one, &all}) j->erase("wall_s"), j->erase("model_load_s");
  EXPECT_EQ(one.dump(), all.dump());
}

TEST_F(ReportTest, NoRenderingWithoutATexturedObjOrWithoutCameras) {
  RunSpec no_obj = RenderingSpec(true);
  no_obj.textured_obj = false;
  EXPECT_TRUE(ReadJson(RunPipeline(dir_ / "a", {}, no_obj) / "report.json")["rendering"].is_null());
  RunSpec no_cameras = RenderingSpec(false);
  no_cameras.with_cameras = false;
  const json r = ReadJson(RunPipeline(dir_ / "b", {}, no_cameras) / "report.json");
  EXPECT_TRUE(r["rendering"].is_null());
  EXPECT_TRUE(r["headline"]["psnr_db"].is_null());
  EXPECT_FALSE(fs::exists(dir_ / "b" / "report" / "rendering"));
}

TEST_F(ReportTest, RenderingWithoutGroundTruthScoresEveryPixel) {
  const json r = ReadJson(RunPipeline(dir_ / "work", ReportOptions{}, RenderingSpec(false)) / "report.json");
  EXPECT_EQ(r["rendering"]["scene_pixels"], "every pixel (no ground-truth depth)");
  EXPECT_EQ(r["rendering"]["overall"]["frames_without_depth"], 3);
  EXPECT_NEAR(r["rendering"]["overall"]["psnr_db"].get<double>(), kPhotoPsnr, 1e-9);
}

TEST(ReportStage, ReadsOnlyThePresentStages) {
  EXPECT_EQ(MakeReportStage({}).reads, (std::vector<std::string>{"frames", "sparse", "depth", "tessellate", "model"}));
  EXPECT_EQ(MakeReportStage({}, {"frames", "model", "depth"}).reads,
            (std::vector<std::string>{"frames", "depth", "model"}));
  // Without the model there is nothing to render: the photos are not read.
  EXPECT_EQ(MakeReportStage({}, {"frames", "sparse", "depth"}).reads, (std::vector<std::string>{"depth"}));
  EXPECT_EQ(MakeReportStage({}).name, "report");
}

TEST(ReportStage, BadOptionsAreRefused) {
  ReportOptions o;
  o.headline_tolerance = 0.01;  // not a mesh tolerance
  EXPECT_THROW(MakeReportStage(o), InvalidArgument);
  o = {};
  o.depth_labels = 0;
  EXPECT_THROW(MakeReportStage(o), InvalidArgument);
  o = {};
  o.gt = "/nonexistent/ground-truth";
  EXPECT_THROW(MakeReportStage(o), IoError);
  o = {};
  o.rendering_every = 0;
  EXPECT_THROW(MakeReportStage(o), InvalidArgument);
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64Encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64Encode(std::string("\xff\xfe\x00", 3)), "//4A");
}

}  // namespace
}  // namespace v2m::report
