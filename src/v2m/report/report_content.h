// report.json: everything the report shows, gathered from the manifest, the
// stages' outputs and (with ground truth) the evaluations. report.html is
// rendered from this object alone, so the page and the file never disagree.
#pragma once

#include "v2m/pipeline/stage_runner.h"
#include "v2m/report/report_stage.h"

#include <nlohmann/json.hpp>

namespace v2m::report {

inline constexpr const char* kReportFormat = "video2mesh-report";
inline constexpr int kReportVersion = 1;

// Builds report.json's content. Writes the pictures it refers to into
// ctx.output_dir (depth_<stem>.png thumbnails, error_<stem>.png heat maps).
nlohmann::json BuildReportJson(const pipeline::StageContext& ctx, const ReportOptions& options);

}  // namespace v2m::report
