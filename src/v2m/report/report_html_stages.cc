// report.html: the stages' time and memory (report_sections.h).
#include "v2m/report/html_util.h"
#include "v2m/report/report_html.h"
#include "v2m/report/report_sections.h"
#include "v2m/report/svg_plot.h"

#include <fmt/format.h>

#include <algorithm>

namespace v2m::report::html {

using nlohmann::json;

namespace {

std::string Bar(double value, double max, bool memory) {
  const double percent = max > 0 ? std::clamp(100 * value / max, 0.0, 100.0) : 0;
  return fmt::format("<div class=\"bar{}\" style=\"width:{:.1f}%\"></div>", memory ? " mem" : "", percent);
}

// The full table, as before the plots: for the exact figures and the RSS scope.
std::string StagesTable(const json& stages) {
  double max_s = 0, max_mb = 0;
  for (const json& s : stages) {
    max_s = std::max(max_s, Get(s, "wall_s").is_number() ? Get(s, "wall_s").get<double>() : 0.0);
    max_mb = std::max(max_mb, Get(s, "peak_rss_mb").is_number() ? Get(s, "peak_rss_mb").get<double>() : 0.0);
  }
  std::string out = "<table id=\"stages\">\n";
  out += "<tr><th>stage</th><th>status</th><th class=\"num\">wall s</th><th class=\"barcell\"></th>"
         "<th class=\"num\">peak RSS MB</th><th class=\"barcell\"></th><th>RSS scope</th></tr>\n";
  for (const json& s : stages) {
    const double wall = Get(s, "wall_s").is_number() ? Get(s, "wall_s").get<double>() : 0.0;
    const double rss = Get(s, "peak_rss_mb").is_number() ? Get(s, "peak_rss_mb").get<double>() : 0.0;
    out += "<tr><td>" + Text(Get(s, "name")) + "</td><td>" + Text(Get(s, "status")) + "</td>" +
           NumCell(Num(Get(s, "wall_s"), "{:.2f}")) + "<td class=\"barcell\">" + Bar(wall, max_s, false) + "</td>" +
           NumCell(Num(Get(s, "peak_rss_mb"), "{:.1f}")) + "<td class=\"barcell\">" + Bar(rss, max_mb, true) +
           "</td><td>" + Text(Get(s, "peak_rss_scope")) + "</td></tr>\n";
  }
  return out + "</table>\n";
}

std::string StageBars(const json& stages) {
  const BarChart time{.id = "plot-stage-time",
                      .title = "wall time per stage",
                      .labels = Labels(stages, "name"),
                      .values = Column(stages, {"wall_s"}),
                      .colour = kBlue,
                      .unit = {1, " s", 1}};
  const BarChart memory{.id = "plot-stage-memory",
                        .title = "peak memory (RSS) per stage",
                        .labels = Labels(stages, "name"),
                        .values = Column(stages, {"peak_rss_mb"}),
                        .colour = kOrange,
                        .unit = {1, " MB", 0}};
  return BarChartSvg(time) + BarChartSvg(memory);
}

// The per-frame records of a stage's summary: depth/depth.json is an array
// of them, tessellate/summary.json has them under "frames". Skipped frames
// have no figures and leave gaps in the plots.
const json& StageFrames(const json& stages, const char* stage) {
  static const json none = json::array();
  for (const json& s : stages)
    if (Get(s, "name") == stage) {
      const json& summary = Get(s, "summary");
      if (summary.is_array()) return summary;
      if (Get(summary, "frames").is_array()) return Get(summary, "frames");
    }
  return none;
}

std::string DepthStagePlots(const json& frames) {
  if (frames.empty()) return "";
  const std::vector<std::string> x = Labels(frames, "frame");
  const LinePlot time{.id = "plot-depth-time",
                      .title = "depth stage: time per frame",
                      .x = x,
                      .series = {{"total", Column(frames, {"seconds", "total"}), kBlue},
                                 {"sweep", Column(frames, {"seconds", "sweep"}), kOrange},
                                 {"optimise", Column(frames, {"seconds", "optimise"}), kGreen}},
                      .unit = {1, " s", 2},
                      .y_min = 0.0};
  const LinePlot agreement{.id = "plot-depth-agreement",
                           .title = "depth stage: density and agreement with the neighbours per frame",
                           .x = x,
                           .series = {{"density", Column(frames, {"density"}), kPurple},
                                      {"agreement", Column(frames, {"agreement", "fraction"}), kGreen}},
                           .unit = {100, " %", 1},
                           .y_max = 1.0};
  return LinePlotSvg(time) + LinePlotSvg(agreement);
}

// What LIFT did with each reference frame's triangles, and its time per frame.
std::string TessellateStagePlots(const json& frames) {
  if (frames.empty()) return "";
  const std::vector<std::string> x = Labels(frames, "name");
  const LinePlot fate{.id = "plot-tessellate-triangles",
                      .title = "tessellate: triangles per reference frame",
                      .x = x,
                      .series = {{"made", Column(frames, {"triangles"}), kBlue},
                                 {"kept", Column(frames, {"kept"}), kGreen},
                                 {"redundant", Column(frames, {"redundant"}), kOrange},
                                 {"occluded", Column(frames, {"occluded"}), kRed}},
                      .unit = {1, "", 0},
                      .y_min = 0.0};
  const LinePlot time{.id = "plot-tessellate-time",
                      .title = "tessellate: time per reference frame",
                      .x = x,
                      .series = {{"triangulation (RTDQT)", Column(frames, {"rtdqt_s"}), kBlue},
                                 {"fusion", Column(frames, {"fusion_s"}), kOrange}},
                      .unit = {1, " s", 3},
                      .y_min = 0.0};
  return LinePlotSvg(fate) + LinePlotSvg(time);
}

}  // namespace

std::string StagesSection(const json& report) {
  const json& stages = Get(report, "stages");
  if (!stages.is_array()) return "";
  std::string out = "<h2 id=\"stages-section\">Time and memory</h2>\n<div class=\"plots\">\n" + StageBars(stages) +
                    DepthStagePlots(StageFrames(stages, "depth")) +
                    TessellateStagePlots(StageFrames(stages, "tessellate")) + "</div>\n";
  const json& missing = Get(report, "stages_missing");
  if (missing.is_array() && !missing.empty()) {
    std::string names;
    for (const json& n : missing) names += (names.empty() ? "" : ", ") + Text(n);
    out += "<p class=\"note\">Not in this run: " + names + " (their sections are left out).</p>\n";
  }
  out += "<details class=\"table\"><summary>table: every stage</summary>\n" + StagesTable(stages) + "</details>\n";
  for (const json& s : stages)
    if (!Get(s, "summary").is_null())
      out += "<details><summary>" + Text(Get(s, "summary_file")) + "</summary><pre>" +
             EscapeHtml(Get(s, "summary").dump(2)) + "</pre></details>\n";
  return out;
}

}  // namespace v2m::report::html
