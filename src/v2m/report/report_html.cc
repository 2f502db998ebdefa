#include "v2m/report/report_html.h"

#include "v2m/report/gallery.h"
#include "v2m/report/html_util.h"
#include "v2m/report/report_sections.h"

#include <fmt/format.h>

namespace v2m::report {

using nlohmann::json;
using namespace html;

namespace {

constexpr const char* kStyle = R"(
body { font: 14px/1.45 system-ui, sans-serif; margin: 24px auto; max-width: 1100px; color: #1d2330; padding: 0 16px; }
h1 { font-size: 24px; margin-bottom: 4px; } h2 { font-size: 18px; margin-top: 32px; border-bottom: 1px solid #ccd; }
table { border-collapse: collapse; margin: 8px 0; } td, th { padding: 3px 10px; border-bottom: 1px solid #e3e6ee; text-align: left; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
.bar { background: #4a78c2; height: 10px; min-width: 1px; } .bar.mem { background: #c2844a; } .barcell { width: 160px; }
.headline { display: flex; flex-wrap: wrap; gap: 10px; margin: 16px 0; }
.headline div { background: #f1f4fa; padding: 8px 12px; border-radius: 6px; font-size: 12px; }
.headline .value { font-size: 22px; font-weight: 600; display: block; } .headline .sub { display: block; font-size: 12px; color: #556; }
#viewer { position: relative; width: 100%; height: 560px; background: #dde3ea; border-radius: 6px; overflow: hidden; }
#viewer-canvas { width: 100%; height: 100%; display: block; }
#viewer-status { position: absolute; top: 8px; left: 8px; color: #333; }
.plots { display: grid; grid-template-columns: repeat(auto-fit, minmax(460px, 1fr)); gap: 12px 20px; margin: 8px 0; }
figure.plot { margin: 0; } figure.plot figcaption { font-size: 13px; font-weight: 600; color: #334; }
figure.plot svg { width: 100%; height: auto; display: block; font-family: system-ui, sans-serif; }
svg .tick { font-size: 10px; fill: #556; } svg .legend { font-size: 11px; fill: #334; }
svg .grid { stroke: #e3e6ee; } svg .axis { stroke: #99a; } svg .line { fill: none; stroke-width: 1.6; }
svg .band { fill: #f1dfb8; opacity: 0.7; }
details.table > summary { cursor: pointer; color: #345; margin: 6px 0; }
pre { background: #f6f7f9; padding: 8px; overflow: auto; max-height: 400px; font-size: 12px; } .note { color: #667; }
)";

// 134685 as "134 685" (narrow no-break spaces, the SI's digit groups).
std::string Grouped(long long n) {
  std::string digits = std::to_string(n < 0 ? -n : n), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += "\u202f";
    out += digits[i];
  }
  return (n < 0 ? "-" : "") + out;
}

// The model's size and textured share from model/texture.json (its
// "faces" {"output", "textured"}): with or without ground truth, the first
// thing to know about the deliverable. Nothing when the stage wrote neither.
std::string ModelFaces(const json& report) {
  for (const json& s : Get(report, "stages"))
    if (Get(s, "name") == "model") {
      const json& faces = Get(s, {"summary", "faces"});
      const json &total = Get(faces, "output"), &textured = Get(faces, "textured");
      if (!total.is_number()) return "";
      std::string out = "<div title=\"faces of model/model.glb and the share of them textured from a photo\">model "
                        "faces<span class=\"value\" id=\"model-faces\">" + Grouped(total.get<long long>()) + "</span>";
      if (textured.is_number() && total.get<double>() > 0)
        out += "<span class=\"sub\" id=\"textured-faces\">" + Percent(textured.get<double>() / total.get<double>()) +
               " textured</span>";
      return out + "</div>\n";
    }
  return "";
}

// The run's key figures: the model's geometry, its rendering (when the report
// has that section), the depth maps, the time.
std::string Headline(const json& report) {
  const json& h = Get(report, "headline");
  std::string out = "<div class=\"headline\" id=\"headline\">\n";
  if (Get(h, "f_score").is_number()) {
    const json& tolerance = Get(h, "f_score_tolerance_relative");
    const std::string tau = tolerance.is_number() ? fmt::format("{:g} %", 100 * tolerance.get<double>()) : "–";
    out += "<div title=\"F-score of the model against the true surface at a tolerance of " + tau +
           " of the scene diagonal\">F-score at τ = " + tau + "<span class=\"value\" id=\"f-score\">" +
           Num(Get(h, "f_score"), "{:.4f}") + "</span></div>\n";
  }
  out += RenderingHeadline(Get(report, "rendering")) + ModelFaces(report);
  if (Get(h, "depth_within_1pct").is_number())
    out += "<div title=\"pixels of the depth maps within 1 % of the true depth\">depth within 1 %<span class=\"value\" id=\"depth-within-1pct\">" +
           Percent(Get(h, "depth_within_1pct")) + "</span></div>\n";
  out += "<div title=\"the stages' wall time, summed\">time of the stages<span class=\"value\" id=\"total-time\">" + Num(Get(h, "total_wall_s"), "{:.1f}") +
         " s</span></div>\n";
  return out + "</div>\n";
}

// The textured model in the three.js viewer, first thing under the headline.
std::string Viewer(const json& report) {
  const json& model = Get(report, "model");
  if (model.is_null()) return "";
  const json& v = Get(report, "viewer");
  if (Get(v, "script").is_null())
    return "<p class=\"note\" id=\"viewer-missing\">The 3D viewer is not in this report: " +
           (Get(v, "built") == true ? std::string("the model has no .glb") : Text(Get(v, "note"))) +
           ". The model is " + Text(Get(model, "glb")) + ".</p>\n";
  std::string out = "<div id=\"viewer\"><canvas id=\"viewer-canvas\"></canvas><div id=\"viewer-status\">loading…</div></div>\n";
  out += "<p class=\"note\">" + Text(Get(model, "glb")) + ": drag to orbit, scroll to zoom, right-drag to pan. " +
         Text(Get(v, "note")) + ".</p>\n";
  out += "<script src=\"" + Text(Get(v, "model_script")) + "\"></script>\n<script src=\"" + Text(Get(v, "script")) +
         "\"></script>\n";
  return out;
}

std::string MeshMetrics(const json& mesh) {
  if (!mesh.is_object()) return "";
  std::string out = "<h2 id=\"mesh-section\">Mesh against the ground truth</h2>\n<p>" + Text(Get(mesh, "reconstruction")) +
                    " against " + Text(Get(mesh, "truth")) + " (completeness from " +
                    Text(Get(mesh, "completeness_from")) + "), scene diagonal " + Num(Get(mesh, "scene_diagonal")) +
                    "</p>\n<table id=\"mesh-metrics\">\n" + Row({"", "mean", "median", "p90", "max"}, true);
  for (const char* side : {"accuracy", "completeness"}) {
    const json& d = Get(mesh, {side, "distances"});
    out += "<tr><td>" + std::string(side) + "</td>" + NumCell(Num(Get(d, "mean"))) + NumCell(Num(Get(d, "median"))) +
           NumCell(Num(Get(d, "p90"))) + NumCell(Num(Get(d, "max"))) + "</tr>\n";
  }
  out += "</table>\n<table id=\"mesh-scores\">\n" + Row({"τ", "τ / diagonal", "precision", "recall", "F-score"}, true);
  const json& scores = Get(mesh, "scores");
  const json& relative = Get(mesh, "relative_tolerances");
  for (std::size_t i = 0; scores.is_array() && i < scores.size(); ++i) {
    const json& s = scores[i];
    out += "<tr>" + NumCell(Num(Get(s, "tolerance"))) +
           NumCell(relative.is_array() && i < relative.size() ? Percent(relative[i]) : "–") +
           NumCell(Num(Get(s, "precision"), "{:.4f}")) + NumCell(Num(Get(s, "recall"), "{:.4f}")) +
           NumCell(Num(Get(s, "f_score"), "{:.4f}")) + "</tr>\n";
  }
  return out + "</table>\n";
}

// What the run was given: last, for reference.
std::string Inputs(const json& report) {
  std::string out = "<h2 id=\"inputs-section\">Inputs</h2>\n<table id=\"inputs\">\n";
  const json& inputs = Get(report, "inputs");
  if (inputs.is_object())
    for (const auto& [key, value] : inputs.items()) out += Row({EscapeHtml(key), Text(value)});
  out += Row({"workspace", Text(Get(report, "workspace"))});
  if (Get(report, "evaluation").is_object()) out += Row({"ground truth", Text(Get(report, {"evaluation", "dataset"}))});
  out += "</table>\n<details><summary>options</summary><pre>" + EscapeHtml(Get(report, "options").dump(2)) +
         "</pre></details>\n";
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

// The page in the order a user reads it: the key figures, the model itself,
// how well it renders the photos and matches the truth, then the per-frame
// detail (plots first, tables folded), the pictures, the costs, the inputs.
std::string RenderReportHtml(const json& report) {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                     "<title>video2mesh report</title>\n<style>" + std::string(kStyle) + GalleryStyle() +
                     "</style>\n</head>\n<body>\n";
  html += "<h1>video2mesh report</h1>\n<p class=\"note\">" + Text(Get(report, "workspace")) + "</p>\n";
  html += Headline(report) + Viewer(report) + RenderingSection(Get(report, "rendering"));
  html += MeshMetrics(Get(report, {"evaluation", "mesh"})) + DepthAccuracySection(Get(report, {"evaluation", "depth"}));
  html += SfmSection(Get(report, "sfm")) + DepthPicturesSection(report) + StagesSection(report) + Inputs(report);
  return html + LightboxHtml() + "</body>\n</html>\n";
}

}  // namespace v2m::report
