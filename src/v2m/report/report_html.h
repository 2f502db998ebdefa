// report.html from report.json's content (report_content.h): one page with
// inline CSS and no address outside the report folder — the pictures, the
// viewer's script and the model's script sit beside it — so it works opened
// from file:// without a network. Stable ids for tests and scripts:
// "f-score" (the headline F-score, 4 decimals), "depth-within-1pct",
// "total-time", "stages", "depth-metrics", "mesh-metrics", "viewer-canvas".
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace v2m::report {

std::string RenderReportHtml(const nlohmann::json& report);

// `text` with & < > " ' replaced by entities.
std::string EscapeHtml(const std::string& text);

}  // namespace v2m::report
