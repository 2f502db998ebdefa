// report.html: the depth maps against the ground truth and their pictures
// (report_sections.h).
#include "v2m/report/gallery.h"
#include "v2m/report/html_util.h"
#include "v2m/report/report_html.h"
#include "v2m/report/report_sections.h"
#include "v2m/report/svg_plot.h"

#include <fmt/format.h>

#include <map>

namespace v2m::report::html {

using nlohmann::json;

namespace {

std::string DepthRow(const std::string& name, const json& h) {
  const json& weak = Get(h, "weak");
  return "<tr><td>" + name + "</td>" + NumCell(Percent(Get(h, "within_1pct"))) +
         NumCell(Num(Get(h, "n_b_permille"), "{:.2f}")) + NumCell(Num(Get(h, "median_relative_error"))) +
         NumCell(Percent(Get(h, "density"))) + NumCell(Percent(Get(weak, "within_1pct"))) +
         NumCell(Percent(Get(weak, "density"))) + "</tr>\n";
}

std::string DepthTable(const json& depth) {
  std::string out = "<table id=\"depth-metrics\">\n";
  out += "<tr><th>frame</th><th class=\"num\">within 1 %</th><th class=\"num\">N<sub>B</sub> ‰</th>"
         "<th class=\"num\">median rel. error</th><th class=\"num\">density</th>"
         "<th class=\"num\">weak texture: within 1 %</th><th class=\"num\">weak texture: density</th></tr>\n";
  if (!Get(depth, "summary").is_null()) out += DepthRow("<b>all frames</b>", Get(depth, {"summary", "headline"}));
  for (const json& f : Get(depth, "frames")) out += DepthRow(Text(Get(f, "frame")), Get(f, "headline"));
  return out + "</table>\n";
}

// The figures over all frames in one line, above the plots.
std::string AllFrames(const json& depth) {
  const json& h = Get(depth, {"summary", "headline"});
  if (h.is_null()) return "";
  std::string out = "<p id=\"depth-summary\">All " + std::to_string(Get(depth, "frames").size()) +
                    " frames: <b>" + Percent(Get(h, "within_1pct")) + "</b> within 1 % of the truth, N<sub>B</sub> " +
                    Num(Get(h, "n_b_permille"), "{:.2f}") + " ‰, median relative error " +
                    Num(Get(h, "median_relative_error")) + ", density " + Percent(Get(h, "density"));
  if (Get(h, "weak").is_object())
    out += "; weak texture: " + Percent(Get(h, {"weak", "within_1pct"})) + " within 1 %";
  return out + ".</p>\n";
}

std::string DepthPlots(const json& frames) {
  const std::vector<std::string> x = Labels(frames, "frame");
  const LinePlot accuracy{.id = "plot-depth-accuracy",
                          .title = "accuracy per frame",
                          .x = x,
                          .series = {{"within 1 %", Column(frames, {"headline", "within_1pct"}), kBlue},
                                     {"weak texture: within 1 %", Column(frames, {"headline", "weak", "within_1pct"}), kOrange},
                                     {"density", Column(frames, {"headline", "density"}), kPurple}},
                          .unit = {100, " %", 2},
                          .y_max = 1.0};
  const LinePlot error{.id = "plot-depth-error",
                       .title = "relative depth error per frame (log scale)",
                       .x = x,
                       .series = {{"median", Column(frames, {"all", "relative_error", "median"}), kBlue},
                                  {"90th percentile", Column(frames, {"all", "relative_error", "p90"}), kRed}},
                       .unit = {100, " %", 3},
                       .log_y = true};  // the median is ~100 times below the 90th percentile
  const LinePlot n_b{.id = "plot-depth-nb",
                     .title = "N_B per frame (label error > 1, per mille of the valid pixels)",
                     .x = x,
                     .series = {{"N_B", Column(frames, {"headline", "n_b_permille"}), kRed}},
                     .unit = {1, " ‰", 1},
                     .y_min = 0.0};
  return "<div class=\"plots\">\n" + LinePlotSvg(accuracy) + LinePlotSvg(error) + LinePlotSvg(n_b) + "</div>\n";
}

}  // namespace

std::string DepthAccuracySection(const json& depth) {
  if (!depth.is_object()) return "";
  const json& frames = Get(depth, "frames");
  std::string out = "<h2 id=\"depth-section\">Depth maps against the ground truth</h2>\n" + AllFrames(depth);
  if (frames.is_array() && !frames.empty()) out += DepthPlots(frames);
  out += "<details class=\"table\"><summary>table: every frame</summary>\n" + DepthTable(depth) +
         "<p class=\"note\">Within 1 %: pixels with a relative depth error ≤ 1 % among the pixels with "
         "ground truth; N<sub>B</sub>: label error &gt; 1 per mille of the valid pixels.</p></details>\n";
  const json& without = Get(depth, "truths_without_estimate");
  if (without.is_array() && !without.empty())
    out += fmt::format("<p class=\"note\">{} ground-truth frames have no depth map and are not counted: not "
                       "keyframes, held out of the reconstruction, or not reference frames of the depth stage "
                       "(its <code>every</code>).</p>\n", without.size());
  return out;
}

std::string DepthPicturesSection(const json& report) {
  const json& previews = Get(report, "depth_previews");
  if (!previews.is_array() || previews.empty()) return "";
  std::map<std::string, std::string> errors;
  for (const json& f : Get(report, {"evaluation", "depth", "frames"}))
    if (Get(f, "frame").is_string() && Get(f, "error_image").is_string()) errors[Get(f, "frame")] = Get(f, "error_image");
  std::vector<GalleryTile> tiles;
  for (const json& p : previews) {
    if (!Get(p, "frame").is_string() || !Get(p, "image").is_string()) continue;
    const std::string frame = Get(p, "frame");
    GalleryTile tile{frame, {{Get(p, "image").get<std::string>(), "inverse depth"}}};
    if (errors.count(frame)) tile.pictures.push_back({errors[frame], "relative error"});
    tiles.push_back(std::move(tile));
  }
  std::string out = "<h2 id=\"depth-pictures-section\">Depth maps</h2>\n<p class=\"note\">Inverse depth (near red, far blue)";
  if (!errors.empty()) out += " | relative error (dark blue 0 to dark red ≥ 5 %, black = no ground truth or no depth)";
  out += ". Click a frame to see it larger; ← → step through the frames, Esc closes.</p>\n";
  return out + GalleryGrid("depth-grid", tiles, errors.empty() ? 120 : 200);
}

}  // namespace v2m::report::html
