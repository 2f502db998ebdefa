// report.html from hand-made report.json content: the page's layout (viewer
// first, plots, folded tables, thumbnail grids) and the optional "rendering"
// section, which another stage adds to report.json.
#include "v2m/report/report_html.h"
#include "v2m/report/svg_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>

namespace v2m::report {
namespace {

using nlohmann::json;

// A report with two depth frames (f1 skipped by the depth stage's own
// summary), a model with its viewer and ground truth, no rendering section.
json HandMadeReport() {
  return json::parse(R"({
    "workspace": "/work/run",
    "inputs": {"images": "/data/frames"}, "options": {"preset": "test"},
    "headline": {"f_score": 0.95, "f_score_tolerance_relative": 0.005, "depth_within_1pct": 0.9, "total_wall_s": 12.5},
    "stages": [
      {"name": "depth", "status": "complete", "wall_s": 10.0, "peak_rss_mb": 500.0, "peak_rss_scope": "stage",
       "summary_file": "depth/depth.json",
       "summary": [{"frame": "f0", "density": 0.9, "seconds": {"total": 1.5, "sweep": 1.0, "optimise": 0.5},
                    "agreement": {"fraction": 0.8}},
                   {"frame": "f1", "skipped": "no neighbours"}]},
      {"name": "model", "status": "complete", "wall_s": 2.5, "peak_rss_mb": 300.0, "peak_rss_scope": "stage",
       "summary_file": "model/texture.json", "summary": {"faces": {"output": 134685, "textured": 101013}}}],
    "stages_missing": ["tessellate"],
    "depth_previews": [{"frame": "f0", "image": "depth_f0.png"}, {"frame": "f<1>", "image": "depth_f1.png"}],
    "model": {"glb": "model/model.glb", "ply": "model/model.ply"},
    "viewer": {"built": true, "note": "test bundle", "script": "viewer.js", "model_script": "model.js"},
    "evaluation": {"dataset": "/gt", "mesh": null, "depth": {
      "frames": [{"frame": "f0", "error_image": "error_f0.png",
                  "headline": {"within_1pct": 0.9, "n_b_permille": 12.0, "median_relative_error": 0.001,
                               "density": 0.95, "weak": null},
                  "all": {"relative_error": {"median": 0.001, "p90": 0.02}}}],
      "summary": {"headline": {"within_1pct": 0.9, "n_b_permille": 12.0, "median_relative_error": 0.001,
                               "density": 0.95, "weak": null}},
      "truths_without_estimate": []}}
  })");
}

// The section of the rendering stage: f0, f1 input views, f2 held out (f1 without a comparison picture).
json RenderingSection(bool held_out) {
  json r = json::parse(R"({
    "overall": {"frames": 3, "coverage": 0.99, "textured_coverage": 0.97, "psnr_db": 29.5, "psnr_all_db": 27.0, "ssim": 0.91},
    "input_views": {"frames": 2, "coverage": 0.995, "textured_coverage": 0.985, "psnr_db": 30.123, "psnr_all_db": 28.0, "ssim": 0.93},
    "held_out": {"frames": 1, "coverage": 0.98, "textured_coverage": 0.95, "psnr_db": 28.4, "psnr_all_db": 25.0, "ssim": 0.88},
    "frames": [
      {"name": "f0", "held_out": false, "coverage": 0.99, "textured_coverage": 0.98, "psnr_db": 30.5,
       "psnr_all_db": 28.1, "ssim": 0.93, "comparison": "rendering/compare_f0.jpg"},
      {"name": "f1", "held_out": false, "coverage": 1.0, "textured_coverage": 0.99, "psnr_db": 29.7,
       "psnr_all_db": 27.9, "ssim": 0.92},
      {"name": "f2", "held_out": true, "coverage": 0.98, "textured_coverage": 0.95, "psnr_db": 28.4,
       "psnr_all_db": 25.0, "ssim": 0.88, "comparison": "rendering/compare_f2.jpg"}]
  })");
  if (!held_out) {
    r.erase("held_out");
    r.erase("input_views");
    for (json& f : r["frames"]) f["held_out"] = false;
  }
  return r;
}

// The text of the element with `id` (up to its first tag), or nullopt.
std::optional<std::string> TextOf(const std::string& html, const std::string& id) {
  std::smatch m;
  if (!std::regex_search(html, m, std::regex("id=\"" + id + "\"[^>]*>([^<]*)<"))) return std::nullopt;
  return m[1].str();
}

std::size_t PositionOf(const std::string& html, const std::string& id) {
  const std::size_t at = html.find("id=\"" + id + "\"");
  EXPECT_NE(at, std::string::npos) << id;
  return at;
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// The element with `id` is inside a <details> (folded), not before or after it.
bool InsideDetails(const std::string& html, const std::string& id) {
  const std::size_t at = html.find("id=\"" + id + "\"");
  const std::size_t open = html.rfind("<details", at), close = html.rfind("</details>", at);
  return at != std::string::npos && open != std::string::npos && (close == std::string::npos || close < open);
}

TEST(ReportHtml, TheViewerComesRightAfterTheHeadlineAndTheDetailAfterIt) {
  const std::string html = RenderReportHtml(HandMadeReport());
  const std::size_t headline = PositionOf(html, "headline"), viewer = PositionOf(html, "viewer");
  EXPECT_LT(headline, viewer);
  EXPECT_EQ(html.find("<h2", headline), html.find("<h2", viewer)) << "a section between the headline and the viewer";
  EXPECT_LT(viewer, PositionOf(html, "depth-section"));
  EXPECT_LT(PositionOf(html, "depth-section"), PositionOf(html, "depth-grid"));
  EXPECT_LT(PositionOf(html, "depth-grid"), PositionOf(html, "stages-section"));
  EXPECT_LT(PositionOf(html, "stages-section"), PositionOf(html, "inputs"));
  EXPECT_EQ(TextOf(html, "f-score"), "0.9500");
  EXPECT_EQ(TextOf(html, "depth-within-1pct"), "90.00 %");
  EXPECT_EQ(TextOf(html, "model-faces"), "134\u202f685");  // model/texture.json's faces
  EXPECT_EQ(TextOf(html, "textured-faces"), "75.00 % textured");
  EXPECT_LT(PositionOf(html, "textured-faces"), viewer);
}

TEST(ReportHtml, PerFrameFiguresArePlotsAndTheTablesAreFolded) {
  const std::string html = RenderReportHtml(HandMadeReport());
  for (const char* plot : {"plot-depth-accuracy", "plot-depth-error", "plot-depth-nb", "plot-stage-time",
                           "plot-stage-memory", "plot-depth-time", "plot-depth-agreement"})
    EXPECT_NE(html.find(std::string("<svg id=\"") + plot + "\""), std::string::npos) << plot;
  EXPECT_TRUE(InsideDetails(html, "depth-metrics"));
  EXPECT_TRUE(InsideDetails(html, "stages"));
  EXPECT_FALSE(InsideDetails(html, "plot-depth-accuracy"));
  EXPECT_NE(html.find("Not in this run: tessellate"), std::string::npos);
  // The plots are inline SVG without a namespace address: nothing that looks like a URL.
  EXPECT_EQ(html.find("http"), std::string::npos);
}

TEST(ReportHtml, DepthMapsAreAGridOfPairsWithOneLightbox) {
  const std::string html = RenderReportHtml(HandMadeReport());
  const std::size_t grid = PositionOf(html, "depth-grid");
  const std::string tiles = html.substr(grid, html.find("</div>\n", html.find("f&lt;1&gt;", grid)) - grid);
  EXPECT_EQ(Count(tiles, "class=\"tile"), 2u);
  EXPECT_NE(tiles.find("<img src=\"depth_f0.png\""), std::string::npos);
  EXPECT_NE(tiles.find("<img src=\"error_f0.png\""), std::string::npos);  // f0's pair
  EXPECT_NE(tiles.find("<img src=\"depth_f1.png\""), std::string::npos);  // f<1> alone: no ground truth
  EXPECT_EQ(tiles.find("f<1>"), std::string::npos);                       // escaped
  EXPECT_EQ(Count(html, "id=\"lightbox\""), 1u);
  EXPECT_NE(html.find("<script>"), std::string::npos);
}

TEST(ReportHtml, RenderingSectionFillsTheHeadlineAndAGridOfComparisons) {
  json report = HandMadeReport();
  report["rendering"] = RenderingSection(true);
  const std::string html = RenderReportHtml(report);
  EXPECT_EQ(TextOf(html, "textured-coverage"), "98.50 %");  // the input views'
  EXPECT_EQ(TextOf(html, "psnr"), "30.12 dB");
  EXPECT_EQ(TextOf(html, "novel-view-psnr"), "28.40 dB");
  EXPECT_LT(PositionOf(html, "novel-view-psnr"), PositionOf(html, "viewer"));
  EXPECT_LT(PositionOf(html, "viewer"), PositionOf(html, "rendering-overall"));
  const std::size_t overall = PositionOf(html, "rendering-overall");
  const std::string table = html.substr(overall, html.find("</table>", overall) - overall);
  EXPECT_EQ(Count(table, "<tr><td>"), 3u);  // all frames, input views, held out
  for (const char* plot : {"plot-rendering-psnr", "plot-rendering-coverage", "plot-rendering-ssim"})
    EXPECT_NE(html.find(std::string("<svg id=\"") + plot + "\""), std::string::npos) << plot;
  const std::size_t psnr = PositionOf(html, "plot-rendering-psnr");
  EXPECT_EQ(Count(html.substr(psnr, html.find("</svg>", psnr) - psnr), "class=\"band\""), 1u);  // f2 held out
  const std::size_t grid = PositionOf(html, "rendering-grid");
  const std::string tiles = html.substr(grid, html.find("</div>\n", grid) - grid);
  EXPECT_EQ(Count(tiles, "class=\"tile"), 2u);  // f1 has no comparison picture
  EXPECT_NE(tiles.find("<img src=\"rendering/compare_f0.jpg\""), std::string::npos);
  EXPECT_NE(tiles.find("class=\"tile marked\" tabindex=\"0\" data-caption=\"f2 · 28.40 dB · held out\""),
            std::string::npos);
  EXPECT_TRUE(InsideDetails(html, "rendering-frames"));
  EXPECT_NE(TextOf(html, "rendering-grid-note")->find("Held-out frames"), std::string::npos);
}

TEST(ReportHtml, RenderingSaysWhatWasRenderedOverWhichPixels) {
  json report = HandMadeReport();
  report["rendering"] = RenderingSection(true);
  EXPECT_EQ(RenderReportHtml(report).find("id=\"rendering-source\""), std::string::npos);  // no "model", "views"
  report["rendering"].update(json::parse(R"({"model": "model/model.obj", "every": 2, "wall_s": 3.25,
      "views": {"input": 4, "input_rendered": 2, "held_out": 1}, "scene_pixels": "ground-truth depth > 0"})"));
  EXPECT_EQ(TextOf(RenderReportHtml(report), "rendering-source"),
            "model/model.obj rendered from 2 of the 4 input cameras (one in 2) and 1 held-out camera; the pixels "
            "that see the scene: ground-truth depth &gt; 0, in 3.2 s.");
}

TEST(ReportHtml, RenderingWithoutHeldOutFramesHasNoNovelViewFigure) {
  json report = HandMadeReport();
  report["rendering"] = RenderingSection(false);
  const std::string html = RenderReportHtml(report);
  EXPECT_EQ(TextOf(html, "textured-coverage"), "97.00 %");  // overall: every frame was an input
  EXPECT_EQ(TextOf(html, "psnr"), "29.50 dB");
  EXPECT_EQ(html.find("id=\"novel-view-psnr\""), std::string::npos);
  EXPECT_EQ(html.find("class=\"band\""), std::string::npos);
  EXPECT_EQ(TextOf(html, "rendering-grid-note")->find("Held-out"), std::string::npos);  // none to outline
}

TEST(ReportHtml, WithoutTheRenderingSectionNothingOfItIsShown) {
  const std::string html = RenderReportHtml(HandMadeReport());
  for (const char* id : {"textured-coverage", "psnr", "novel-view-psnr", "rendering-section", "rendering-overall",
                         "rendering-grid", "rendering-frames", "plot-rendering-psnr"})
    EXPECT_EQ(html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
}

// The sparse stage's sfm.json (no poses given): the figures a user checks
// first, the per-frame plot and the trajectory; absent with given poses.
TEST(ReportHtml, StructureFromMotionSectionShowsRegistrationCameraAndTrajectory) {
  json report = HandMadeReport();
  EXPECT_EQ(RenderReportHtml(report).find("sfm-section"), std::string::npos);
  report["sfm"] = json::parse(R"({
    "frames": 3, "registered": 2, "points": 120, "tracks": {"count": 150, "mean_length": 2.5},
    "reprojection_error": {"mean_px": 0.25, "median_px": 0.2, "p95_px": 0.6},
    "initial_intrinsics": {"f": 768}, "intrinsics": {"f": 555.9, "k1": 0.001, "k2": 0},
    "self_calibration": {"parameters": {"f": {"value": 555.9, "stddev": 0.13}},
                         "note": "focal length 555.90 px ± 0.13 (1σ, 0.023 %): well determined"},
    "scale": "arbitrary", "reference": {"rotation_deg": {"median": 0.058, "max": 0.2},
                                        "centre_percent": {"median": 0.021}},
    "segments": [{}], "seconds": {"total": 9, "tracking": 4, "bundle_adjustment": 3},
    "per_frame": [{"name": "a", "points": 60, "tracks": {"alive": 80}, "centre": [0, 0, 0]},
                  {"name": "b", "points": 0, "tracks": {"alive": 70}, "reason": "too few correspondences"},
                  {"name": "c", "points": 60, "tracks": {"alive": 75}, "centre": [1, 0, 0]}]})");
  const std::string html = RenderReportHtml(report);
  EXPECT_NE(html.find("sfm-section"), std::string::npos);
  EXPECT_NE(html.find("2 of 3"), std::string::npos);
  EXPECT_NE(html.find("555.90 px ± 0.13"), std::string::npos);
  EXPECT_NE(html.find("rotation error median 0.0580°"), std::string::npos);
  EXPECT_NE(html.find("id=\"sfm-points\""), std::string::npos);
  EXPECT_NE(html.find("id=\"sfm-trajectory\""), std::string::npos);
  EXPECT_LT(html.find("sfm-section"), html.find("stages-section"));
}

TEST(ReportHtml, AnEmptyReportGivesAPageWithoutSections) {
  const std::string html = RenderReportHtml(json::object());
  EXPECT_NE(html.find("id=\"total-time\">– s<"), std::string::npos);
  EXPECT_EQ(html.find("<svg"), std::string::npos);
  EXPECT_EQ(html.find("id=\"viewer"), std::string::npos);
}

TEST(SvgPlot, GapsBreakTheLineAndEveryValueHasADot) {
  LinePlot plot{.id = "p", .x = {"a", "b", "c", "d"},
                .series = {{"s", {1.0, NAN, 2.0, 3.0}, "#000"}, {"nothing", {NAN, NAN, NAN, NAN}, "#111"}}};
  const std::string svg = LinePlotSvg(plot);
  EXPECT_EQ(svg.find("nothing"), std::string::npos);  // no legend entry for a series without values
  plot.series.pop_back();
  EXPECT_EQ(Count(svg, "<circle"), 3u);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("<path d=\"([^\"]*)\"")));
  EXPECT_EQ(Count(m[1].str(), "M"), 2u);  // a, then c–d
  EXPECT_EQ(Count(m[1].str(), "L"), 1u);
  EXPECT_NE(svg.find("<title>c: s 2.000</title>"), std::string::npos);
  plot.series[0].values = {NAN, NAN, NAN, NAN};
  EXPECT_EQ(LinePlotSvg(plot), "");
}

TEST(SvgPlot, HigherValuesAreDrawnHigher) {
  LinePlot plot{"p", "t", {"a", "b"}, {{"s", {0.2, 0.8}, "#000"}}, {}, "", {100, " %", 1}, 0.0, 1.0};
  const std::string svg = LinePlotSvg(plot);
  std::vector<double> ys;
  const std::regex cy("cy=\"([0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), cy);
       it != std::sregex_iterator(); ++it)
    ys.push_back(std::stod((*it)[1].str()));
  ASSERT_EQ(ys.size(), 2u);
  EXPECT_GT(ys[0], ys[1]);  // SVG's y grows downwards
  EXPECT_NE(svg.find(">100 %<"), std::string::npos);  // the fixed top of the axis
  EXPECT_NE(svg.find(">0 %<"), std::string::npos);
}

TEST(SvgPlot, ALogAxisHasOneTickPerDecadeAndLeavesOutZero) {
  LinePlot plot{.id = "p", .x = {"a", "b", "c"}, .series = {{"s", {0.0005, 0.2, 0.0}, "#000"}},
                .unit = {100, " %", 3}, .log_y = true};
  const std::string svg = LinePlotSvg(plot);
  for (const char* tick : {">0.01 %<", ">0.1 %<", ">1 %<", ">10 %<", ">100 %<"})
    EXPECT_NE(svg.find(tick), std::string::npos) << tick;
  EXPECT_EQ(svg.find(">0.001 %<"), std::string::npos);
  EXPECT_EQ(Count(svg, "<circle"), 2u);  // 0 has no place on a log axis
  std::vector<double> ys;
  const std::regex cy("cy=\"([0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), cy); it != std::sregex_iterator(); ++it)
    ys.push_back(std::stod((*it)[1].str()));
  ASSERT_EQ(ys.size(), 2u);
  // The axis spans 10^-4 … 10^0; 0.05 % = 10^-3.3 sits 3.3 of its 4 decades below the top
  // (the plot area runs from y = 30 to 220 − 34).
  EXPECT_NEAR(ys[0], 30 + 156 * -std::log10(0.0005) / 4, 0.1);
  plot.series[0].values = {0.0, -1.0, NAN};
  EXPECT_EQ(LinePlotSvg(plot), "");
}

TEST(SvgPlot, BarsAreProportionalToTheirValues) {
  const std::string svg = BarChartSvg({"b", "t", {"x", "y"}, {10.0, 5.0}, "#000", {1, " s", 1}});
  std::vector<double> widths;
  const std::regex bar("width=\"([0-9.]+)\" height=\"15\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), bar);
       it != std::sregex_iterator(); ++it)
    widths.push_back(std::stod((*it)[1].str()));
  ASSERT_EQ(widths.size(), 2u);
  EXPECT_NEAR(widths[1] / widths[0], 0.5, 0.01);
  EXPECT_NE(svg.find(">10.0 s<"), std::string::npos);
}

TEST(SvgPlot, NiceTicks) {
  const std::vector<double> unit = NiceTicks(0, 1, 5);
  ASSERT_EQ(unit.size(), 6u);
  for (std::size_t i = 0; i < unit.size(); ++i) EXPECT_NEAR(unit[i], 0.2 * static_cast<double>(i), 1e-12);
  const std::vector<double> t = NiceTicks(12.3, 31.7, 5);
  ASSERT_FALSE(t.empty());
  EXPECT_DOUBLE_EQ(t.front(), 15);
  EXPECT_DOUBLE_EQ(t.back(), 30);
  EXPECT_EQ(NiceTicks(3, 3, 5), std::vector<double>{3});
}

}  // namespace
}  // namespace v2m::report
