// report.html: the textured model rendered from the cameras against the
// photos, report.json's optional "rendering" section (report_sections.h):
//   {"overall" | "input_views" | "held_out": {frames, coverage, textured_coverage,
//                                             psnr_db, psnr_all_db, ssim},
//    "frames": [{name, held_out, coverage, textured_coverage, psnr_db,
//                psnr_all_db, ssim, comparison}]}
// "held_out" (and any figure) may be missing; "comparison" is a picture of
// photo | rendering | error, relative to the report folder.
#include "v2m/report/gallery.h"
#include "v2m/report/html_util.h"
#include "v2m/report/report_html.h"
#include "v2m/report/report_sections.h"
#include "v2m/report/svg_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <utility>

namespace v2m::report::html {

using nlohmann::json;

namespace {

// The figures scored from the cameras the model was made from: "input_views"
// when the run held frames out, else "overall" (then every frame was an input).
const json& InputViews(const json& rendering) {
  const json& input = Get(rendering, "input_views");
  return input.is_object() ? input : Get(rendering, "overall");
}

std::string Db(const json& value) { return value.is_number() ? Num(value, "{:.2f}") + " dB" : "–"; }

std::string FiguresRow(const std::string& name, const json& f) {
  return "<tr><td>" + name + "</td>" + NumCell(Num(Get(f, "frames"), "{:.0f}")) +
         NumCell(Percent(Get(f, "coverage"))) + NumCell(Percent(Get(f, "textured_coverage"))) +
         NumCell(Db(Get(f, "psnr_db"))) + NumCell(Db(Get(f, "psnr_all_db"))) + NumCell(Num(Get(f, "ssim"), "{:.4f}")) +
         "</tr>\n";
}

const char* kFiguresHeader =
    "<th class=\"num\">coverage</th><th class=\"num\">textured coverage</th><th class=\"num\">PSNR</th>"
    "<th class=\"num\">PSNR, all pixels</th><th class=\"num\">SSIM</th>";

// What was rendered and over which pixels, from the keys the report stage
// writes (each optional): "model", "views", "every", "scene_pixels", "wall_s".
std::string SourceNote(const json& rendering) {
  const json& views = Get(rendering, "views");
  if (!Get(rendering, "model").is_string() || !Get(views, "input").is_number()) return "";
  std::string out = "<p class=\"note\" id=\"rendering-source\">" + Text(Get(rendering, "model")) + " rendered from " +
                    Num(Get(views, "input_rendered"), "{:.0f}") + " of the " + Num(Get(views, "input"), "{:.0f}") +
                    " input cameras";
  if (Get(rendering, "every").is_number() && Get(rendering, "every").get<double>() > 1)
    out += " (one in " + Num(Get(rendering, "every"), "{:.0f}") + ")";
  const json& held = Get(views, "held_out");
  if (held.is_number() && held.get<double>() > 0)
    out += " and " + Num(held, "{:.0f}") + (held.get<double>() == 1 ? " held-out camera" : " held-out cameras");
  if (Get(rendering, "scene_pixels").is_string())
    out += "; the pixels that see the scene: " + Text(Get(rendering, "scene_pixels"));
  if (Get(rendering, "wall_s").is_number()) out += ", in " + Num(Get(rendering, "wall_s"), "{:.1f}") + " s";
  return out + ".</p>\n";
}

std::string OverallTable(const json& rendering) {
  std::string out = "<table id=\"rendering-overall\">\n<tr><th>views</th><th class=\"num\">frames</th>" +
                    std::string(kFiguresHeader) + "</tr>\n";
  constexpr std::pair<const char*, const char*> kRows[] = {
      {"overall", "all frames"}, {"input_views", "input views"}, {"held_out", "held out (novel views)"}};
  for (const auto& [key, name] : kRows)
    if (Get(rendering, key).is_object()) out += FiguresRow(name, Get(rendering, key));
  return out + "</table>\n";
}

std::string FramesTable(const json& frames) {
  std::string out = "<table id=\"rendering-frames\">\n<tr><th>frame</th><th>held out</th>" +
                    std::string(kFiguresHeader) + "</tr>\n";
  for (const json& f : frames)
    out += "<tr><td>" + Text(Get(f, "name")) + "</td><td>" + (Get(f, "held_out") == true ? "yes" : "") + "</td>" +
           NumCell(Percent(Get(f, "coverage"))) + NumCell(Percent(Get(f, "textured_coverage"))) +
           NumCell(Db(Get(f, "psnr_db"))) + NumCell(Db(Get(f, "psnr_all_db"))) +
           NumCell(Num(Get(f, "ssim"), "{:.4f}")) + "</tr>\n";
  return out + "</table>\n";
}

std::string FramePlots(const json& frames) {
  const std::vector<std::string> x = Labels(frames, "name");
  std::vector<bool> held_out;
  for (const json& f : frames) held_out.push_back(Get(f, "held_out") == true);
  const LinePlot psnr{.id = "plot-rendering-psnr",
                      .title = "PSNR of the rendering against the photo per frame",
                      .x = x,
                      .series = {{"PSNR", Column(frames, {"psnr_db"}), kBlue},
                                 {"PSNR, all pixels", Column(frames, {"psnr_all_db"}), kOrange}},
                      .marked = held_out,
                      .marked_label = "held out",
                      .unit = {1, " dB", 2}};
  const LinePlot coverage{.id = "plot-rendering-coverage",
                          .title = "coverage per frame (of the pixels that see the scene)",
                          .x = x,
                          .series = {{"hit by the model", Column(frames, {"coverage"}), kPurple},
                                     {"hit on a textured face", Column(frames, {"textured_coverage"}), kGreen}},
                          .marked = held_out,
                          .marked_label = "held out",
                          .unit = {100, " %", 2},
                          .y_max = 1.0};
  const LinePlot ssim{.id = "plot-rendering-ssim",
                      .title = "SSIM per frame",
                      .x = x,
                      .series = {{"SSIM", Column(frames, {"ssim"}), kRed}},
                      .marked = held_out,
                      .marked_label = "held out",
                      .unit = {1, "", 4},
                      .y_max = 1.0};
  return "<div class=\"plots\">\n" + LinePlotSvg(psnr) + LinePlotSvg(coverage) + LinePlotSvg(ssim) + "</div>\n";
}

std::string Comparisons(const json& frames) {
  std::vector<GalleryTile> tiles;
  for (const json& f : frames) {
    if (!Get(f, "comparison").is_string()) continue;
    const bool held_out = Get(f, "held_out") == true;
    const json& name = Get(f, "name");  // GalleryGrid escapes the caption
    const std::string caption = (name.is_string() ? name.get<std::string>() : name.dump()) + " · " +
                                Db(Get(f, "psnr_db")) + (held_out ? " · held out" : "");
    tiles.push_back({caption, {{Get(f, "comparison").get<std::string>(), "photo | rendering | error"}}, held_out});
  }
  if (tiles.empty()) return "";
  const bool any_held_out = std::any_of(tiles.begin(), tiles.end(), [](const GalleryTile& t) { return t.marked; });
  return std::string("<p class=\"note\" id=\"rendering-grid-note\">Per frame: photo | rendering of the model | "
                     "error.") +
         (any_held_out ? " Held-out frames (novel views, not used to make the model) are outlined." : "") +
         " Click one to see it larger; ← → step, Esc closes.</p>\n" + GalleryGrid("rendering-grid", tiles, 320);
}

}  // namespace

std::string RenderingHeadline(const json& rendering) {
  if (!rendering.is_object()) return "";
  const json& input = InputViews(rendering);
  std::string out = "<div title=\"pixels of the photos that see the scene and are drawn from a textured face of the "
                    "model\">textured coverage<span class=\"value\" id=\"textured-coverage\">" +
                    Percent(Get(input, "textured_coverage")) + "</span></div>\n";
  out += "<div title=\"the model rendered from the input cameras against their photos\">PSNR, input views"
         "<span class=\"value\" id=\"psnr\">" + Db(Get(input, "psnr_db")) + "</span></div>\n";
  if (Get(rendering, "held_out").is_object())
    out += "<div title=\"the model rendered from the cameras of the frames left out of the reconstruction\">"
           "PSNR, novel views<span class=\"value\" id=\"novel-view-psnr\">" +
           Db(Get(rendering, {"held_out", "psnr_db"})) + "</span></div>\n";
  return out;
}

std::string RenderingSection(const json& rendering) {
  if (!rendering.is_object()) return "";
  const json& frames = Get(rendering, "frames");
  std::string out = "<h2 id=\"rendering-section\">The model rendered against the photos</h2>\n" +
                    SourceNote(rendering) + OverallTable(rendering);
  if (frames.is_array() && !frames.empty()) {
    out += FramePlots(frames) + Comparisons(frames);
    out += "<details class=\"table\"><summary>table: every frame</summary>\n" + FramesTable(frames) + "</details>\n";
  }
  return out;
}

}  // namespace v2m::report::html
