#include "v2m/report/report_html.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace v2m::report {

using nlohmann::json;

namespace {

constexpr const char* kStyle = R"(
body { font: 14px/1.45 system-ui, sans-serif; margin: 24px auto; max-width: 1100px; color: #1d2330; padding: 0 16px; }
h1 { font-size: 24px; margin-bottom: 4px; } h2 { font-size: 18px; margin-top: 32px; border-bottom: 1px solid #ccd; }
table { border-collapse: collapse; margin: 8px 0; } td, th { padding: 3px 10px; border-bottom: 1px solid #e3e6ee; text-align: left; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
.bar { background: #4a78c2; height: 10px; min-width: 1px; } .bar.mem { background: #c2844a; } .barcell { width: 160px; }
.headline { display: flex; gap: 24px; margin: 16px 0; } .headline div { background: #f1f4fa; padding: 10px 16px; border-radius: 6px; }
.headline .value { font-size: 22px; font-weight: 600; display: block; }
.gallery { display: flex; flex-wrap: wrap; gap: 12px; } figure { margin: 0; } figure img { display: block; max-width: 320px; }
figcaption { font-size: 12px; color: #556; } .pair { display: flex; gap: 4px; }
#viewer { position: relative; width: 100%; height: 560px; background: #dde3ea; }
#viewer-canvas { width: 100%; height: 100%; display: block; }
#viewer-status { position: absolute; top: 8px; left: 8px; color: #333; }
pre { background: #f6f7f9; padding: 8px; overflow: auto; max-height: 400px; font-size: 12px; } .note { color: #667; }
)";

std::string Num(const json& value, const char* format = "{:.4g}") {
  if (!value.is_number()) return "–";
  return fmt::format(fmt::runtime(format), value.get<double>());
}
std::string Percent(const json& fraction) {
  return fraction.is_number() ? fmt::format("{:.2f} %", 100 * fraction.get<double>()) : "–";
}
std::string Text(const json& value) { return EscapeHtml(value.is_string() ? value.get<std::string>() : value.dump()); }

std::string Row(std::initializer_list<std::string> cells, bool header = false) {
  std::string row = "<tr>";
  for (const std::string& c : cells) row += header ? "<th>" + c + "</th>" : "<td>" + c + "</td>";
  return row + "</tr>\n";
}
std::string NumCell(const std::string& text) { return "<td class=\"num\">" + text + "</td>"; }

std::string Bar(double value, double max, bool memory) {
  const double percent = max > 0 ? std::clamp(100 * value / max, 0.0, 100.0) : 0;
  return fmt::format("<div class=\"bar{}\" style=\"width:{:.1f}%\"></div>", memory ? " mem" : "", percent);
}

std::string Headline(const json& report) {
  const json& h = report["headline"];
  std::string out = "<div class=\"headline\">\n";
  if (h["f_score"].is_number())
    out += fmt::format("<div>F-score at τ = {:g} % of the scene diagonal<span class=\"value\" id=\"f-score\">{:.4f}</span></div>\n",
                       100 * h["f_score_tolerance_relative"].get<double>(), h["f_score"].get<double>());
  if (h["depth_within_1pct"].is_number())
    out += "<div>depth within 1 % of the truth<span class=\"value\" id=\"depth-within-1pct\">" +
           Percent(h["depth_within_1pct"]) + "</span></div>\n";
  out += "<div>time of the stages<span class=\"value\" id=\"total-time\">" + Num(h["total_wall_s"], "{:.1f}") +
         " s</span></div>\n";
  return out + "</div>\n";
}

std::string Inputs(const json& report) {
  std::string out = "<h2>Inputs</h2>\n<table id=\"inputs\">\n";
  for (const auto& [key, value] : report["inputs"].items()) out += Row({EscapeHtml(key), Text(value)});
  out += Row({"workspace", Text(report["workspace"])});
  if (report["evaluation"].is_object()) out += Row({"ground truth", Text(report["evaluation"]["dataset"])});
  out += "</table>\n<details><summary>options</summary><pre>" + EscapeHtml(report["options"].dump(2)) +
         "</pre></details>\n";
  return out;
}

std::string Stages(const json& report) {
  double max_s = 0, max_mb = 0;
  for (const auto& s : report["stages"]) {
    max_s = std::max(max_s, s["wall_s"].get<double>());
    max_mb = std::max(max_mb, s["peak_rss_mb"].get<double>());
  }
  std::string out = "<h2>Stages: time and memory</h2>\n<table id=\"stages\">\n";
  out += "<tr><th>stage</th><th>status</th><th class=\"num\">wall s</th><th class=\"barcell\"></th>"
         "<th class=\"num\">peak RSS MB</th><th class=\"barcell\"></th><th>RSS scope</th></tr>\n";
  for (const auto& s : report["stages"]) {
    out += "<tr><td>" + Text(s["name"]) + "</td><td>" + Text(s["status"]) + "</td>" +
           NumCell(Num(s["wall_s"], "{:.2f}")) + "<td class=\"barcell\">" + Bar(s["wall_s"].get<double>(), max_s, false) + "</td>" +
           NumCell(Num(s["peak_rss_mb"], "{:.1f}")) + "<td class=\"barcell\">" + Bar(s["peak_rss_mb"].get<double>(), max_mb, true) +
           "</td><td>" + Text(s["peak_rss_scope"]) + "</td></tr>\n";
  }
  out += "</table>\n";
  if (!report["stages_missing"].empty()) {
    std::string names;
    for (const auto& n : report["stages_missing"]) names += (names.empty() ? "" : ", ") + Text(n);
    out += "<p class=\"note\">Not in this run: " + names + " (their sections are left out).</p>\n";
  }
  for (const auto& s : report["stages"])
    if (!s["summary"].is_null())
      out += "<details><summary>" + Text(s["summary_file"]) + "</summary><pre>" + EscapeHtml(s["summary"].dump(2)) +
             "</pre></details>\n";
  return out;
}

std::string DepthRow(const std::string& name, const json& h) {
  const json& weak = h["weak"];
  return "<tr><td>" + name + "</td>" + NumCell(Percent(h["within_1pct"])) + NumCell(Num(h["n_b_permille"], "{:.2f}")) +
         NumCell(Num(h["median_relative_error"])) + NumCell(Percent(h["density"])) +
         NumCell(weak.is_object() ? Percent(weak["within_1pct"]) : "–") +
         NumCell(weak.is_object() ? Percent(weak["density"]) : "–") + "</tr>\n";
}

std::string DepthMetrics(const json& depth) {
  std::string out = "<h2>Depth maps against the ground truth</h2>\n<table id=\"depth-metrics\">\n";
  out += "<tr><th>frame</th><th class=\"num\">within 1 %</th><th class=\"num\">N<sub>B</sub> ‰</th>"
         "<th class=\"num\">median rel. error</th><th class=\"num\">density</th>"
         "<th class=\"num\">weak texture: within 1 %</th><th class=\"num\">weak texture: density</th></tr>\n";
  if (!depth["summary"].is_null()) out += DepthRow("<b>all frames</b>", depth["summary"]["headline"]);
  for (const auto& f : depth["frames"]) out += DepthRow(Text(f["frame"]), f["headline"]);
  out += "</table>\n<p class=\"note\">Within 1 %: pixels with a relative depth error ≤ 1 % among the pixels with "
         "ground truth; N<sub>B</sub>: label error &gt; 1 per mille of the valid pixels.";
  if (!depth["truths_without_estimate"].empty())
    out += fmt::format(" {} ground-truth frames have no depth map (not keyframes) and are not counted.",
                       depth["truths_without_estimate"].size());
  return out + "</p>\n";
}

std::string Pictures(const json& report) {
  std::map<std::string, std::string> errors;
  const json& e = report["evaluation"];
  if (e.is_object() && e["depth"].is_object())
    for (const auto& f : e["depth"]["frames"]) errors[f["frame"]] = f["error_image"];
  if (report["depth_previews"].empty()) return "";
  std::string out = "<h2>Depth maps</h2>\n<p class=\"note\">Left: inverse depth (near red, far blue). ";
  if (!errors.empty()) out += "Right: relative error, dark blue 0 to dark red ≥ 5 %, black = no ground truth or no depth.";
  out += "</p>\n<div class=\"gallery\">\n";
  for (const auto& p : report["depth_previews"]) {
    const std::string frame = p["frame"];
    out += "<figure><div class=\"pair\"><img src=\"" + Text(p["image"]) + "\" alt=\"depth " + EscapeHtml(frame) + "\">";
    if (errors.count(frame)) out += "<img src=\"" + EscapeHtml(errors[frame]) + "\" alt=\"error " + EscapeHtml(frame) + "\">";
    out += "</div><figcaption>" + EscapeHtml(frame) + "</figcaption></figure>\n";
  }
  return out + "</div>\n";
}

std::string MeshMetrics(const json& mesh) {
  std::string out = "<h2>Mesh against the ground truth</h2>\n<p>" + Text(mesh["reconstruction"]) + " against " +
                    Text(mesh["truth"]) + " (completeness from " + Text(mesh["completeness_from"]) +
                    "), scene diagonal " + Num(mesh["scene_diagonal"]) + "</p>\n<table id=\"mesh-metrics\">\n";
  out += Row({"", "mean", "median", "p90", "max"}, true);
  for (const char* side : {"accuracy", "completeness"}) {
    const json& d = mesh[side]["distances"];
    out += "<tr><td>" + std::string(side) + "</td>" + NumCell(Num(d["mean"])) + NumCell(Num(d["median"])) +
           NumCell(Num(d["p90"])) + NumCell(Num(d["max"])) + "</tr>\n";
  }
  out += "</table>\n<table id=\"mesh-scores\">\n" + Row({"τ", "τ / diagonal", "precision", "recall", "F-score"}, true);
  for (std::size_t i = 0; i < mesh["scores"].size(); ++i) {
    const json& s = mesh["scores"][i];
    out += "<tr>" + NumCell(Num(s["tolerance"])) + NumCell(Percent(mesh["relative_tolerances"][i])) +
           NumCell(Num(s["precision"], "{:.4f}")) + NumCell(Num(s["recall"], "{:.4f}")) +
           NumCell(Num(s["f_score"], "{:.4f}")) + "</tr>\n";
  }
  return out + "</table>\n";
}

std::string Viewer(const json& report) {
  if (report["model"].is_null()) return "";
  std::string out = "<h2>Textured model</h2>\n";
  const json& v = report["viewer"];
  if (v["script"].is_null())
    return out + "<p class=\"note\" id=\"viewer-missing\">The 3D viewer is not in this report: " +
           (v["built"].get<bool>() ? std::string("the model has no .glb") : Text(v["note"])) + ". The model is " +
           Text(report["model"]["glb"]) + ".</p>\n";
  out += "<div id=\"viewer\"><canvas id=\"viewer-canvas\"></canvas><div id=\"viewer-status\">loading…</div></div>\n";
  out += "<p class=\"note\">" + Text(report["model"]["glb"]) + "; drag to orbit, scroll to zoom, right-drag to pan. " +
         Text(v["note"]) + ".</p>\n";
  out += "<script src=\"" + Text(v["model_script"]) + "\"></script>\n<script src=\"" + Text(v["script"]) +
         "\"></script>\n";
  return out;
}

}  // namespace

std::string EscapeHtml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string RenderReportHtml(const json& report) {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                     "<title>video2mesh report</title>\n<style>" + std::string(kStyle) + "</style>\n</head>\n<body>\n";
  html += "<h1>video2mesh report</h1>\n<p class=\"note\">" + Text(report["workspace"]) + "</p>\n";
  html += Headline(report) + Inputs(report) + Stages(report);
  const json& e = report["evaluation"];
  if (e.is_object() && e["depth"].is_object()) html += DepthMetrics(e["depth"]);
  html += Pictures(report);
  if (e.is_object() && e["mesh"].is_object()) html += MeshMetrics(e["mesh"]);
  html += Viewer(report);
  return html + "</body>\n</html>\n";
}

}  // namespace v2m::report
