// report.html from report.json's content (report_content.h): one page with
// inline CSS and no address outside the report folder — the pictures, the
// viewer's script and the model's script sit beside it — so it works opened
// from file:// without a network. The order: the headline (the run's key
// figures), the 3D viewer, then the sections (report_sections.h), per-frame
// figures as inline SVG plots with their full tables folded in <details>,
// pictures as thumbnail grids opening in a lightbox (gallery.h).
// Stable ids for tests and scripts: "headline"; in it "f-score" (4 decimals),
// "depth-within-1pct", "total-time" and with a "rendering" section
// "textured-coverage", "psnr", "novel-view-psnr" (held-out frames only),
// "model-faces", "textured-faces";
// "viewer", "viewer-canvas", "viewer-missing"; "rendering-overall",
// "rendering-frames", "rendering-grid"; "mesh-metrics", "mesh-scores";
// "depth-summary", "depth-metrics", "depth-grid"; "stages", "inputs";
// plots "plot-…" (svg); "lightbox".
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace v2m::report {

// 2: the model first (issue 12) — viewer under the headline, plots, folded tables, grids.
// 3: the rendering section filled by the report stage itself.
inline constexpr int kPageLayoutVersion = 3;

std::string RenderReportHtml(const nlohmann::json& report);

// `text` with & < > " ' replaced by entities.
std::string EscapeHtml(const std::string& text);

}  // namespace v2m::report
