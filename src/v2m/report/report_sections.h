// The sections of report.html (report_html.cc assembles the page). Each takes
// its part of report.json's content and returns HTML, or "" when that part is
// absent, so a section another stage has not written yet is simply left out.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace v2m::report::html {

// Colours of the plots' series, one per kind of figure across the page.
inline constexpr const char* kBlue = "#4a78c2";
inline constexpr const char* kOrange = "#d9822b";
inline constexpr const char* kGreen = "#3a9a5b";
inline constexpr const char* kRed = "#c2453e";
inline constexpr const char* kPurple = "#7d5ba6";

// Time and memory per stage as bars, the depth stage's per-frame time and
// neighbour agreement (depth/depth.json) as plots; the full table and the
// stages' summaries folded behind <details>.
std::string StagesSection(const nlohmann::json& report);

// evaluation.depth: the figures over all frames, accuracy, error and N_B per
// frame as plots, the per-frame table behind <details>.
std::string DepthAccuracySection(const nlohmann::json& depth);

// The depth previews as a thumbnail grid, each tile depth | error.
std::string DepthPicturesSection(const nlohmann::json& report);

// The optional "sfm" section (sparse/sfm.json when no poses were given):
// registered frames, reprojection error, camera, scale, pose errors after
// alignment, points per frame, the trajectory.
std::string SfmSection(const nlohmann::json& sfm);

// The optional "rendering" section (the textured model rendered from the
// cameras against the photos): its overall figures, PSNR, coverage and SSIM
// per frame, and photo | rendering | error per frame as a thumbnail grid.
std::string RenderingSection(const nlohmann::json& rendering);
// Its figures for the headline: textured coverage and PSNR from the input
// views, PSNR of the held-out (novel) views.
std::string RenderingHeadline(const nlohmann::json& rendering);

}  // namespace v2m::report::html
