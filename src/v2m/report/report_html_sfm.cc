// The "Structure from motion" section of report.html: what the sparse stage
// found when no poses were given (WORK/sparse/sfm.json): registered frames,
// reprojection error, the self-calibrated camera and how well it is
// determined, the scale, the pose errors after alignment to the ground truth,
// points per frame, and the trajectory seen from above.
#include "v2m/report/html_util.h"
#include "v2m/report/report_sections.h"
#include "v2m/report/svg_plot.h"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <cmath>
#include <vector>

namespace v2m::report::html {

using nlohmann::json;

namespace {

// The note already gives f ± σ when self-calibration ran; else the value.
std::string CameraRow(const json& sfm) {
  const std::string note = Text(Get(sfm, {"self_calibration", "note"}));
  std::string text = Get(sfm, {"self_calibration", "parameters", "f"}).is_object()
                         ? note
                         : "focal length " + Num(Get(sfm, {"intrinsics", "f"}), "{:.2f}") + " px (held)";
  text += "; started from " + Num(Get(sfm, {"initial_intrinsics", "f"}), "{:.1f}") + " px; k1 " +
          Num(Get(sfm, {"intrinsics", "k1"}), "{:.3g}") + ", k2 " + Num(Get(sfm, {"intrinsics", "k2"}), "{:.3g}");
  return Row({"camera", text});
}

std::string FiguresTable(const json& sfm) {
  std::string out = "<table id=\"sfm-figures\">\n";
  out += Row({"registered frames", Num(Get(sfm, "registered"), "{}") + " of " + Num(Get(sfm, "frames"), "{}")});
  out += Row({"points", Num(Get(sfm, "points"), "{}") + " (tracks: " + Num(Get(sfm, {"tracks", "count"}), "{}") +
                            ", mean length " + Num(Get(sfm, {"tracks", "mean_length"}), "{:.1f}") + ")"});
  const json& e = Get(sfm, "reprojection_error");
  out += Row({"reprojection error", "mean " + Num(Get(e, "mean_px"), "{:.3f}") + " px, median " +
                                        Num(Get(e, "median_px"), "{:.3f}") + ", p95 " + Num(Get(e, "p95_px"), "{:.3f}")});
  out += CameraRow(sfm);
  out += Row({"scale", Text(Get(sfm, "scale"))});
  const json& r = Get(sfm, "reference");
  if (r.is_object())
    out += Row({"poses against the ground truth (after a similarity)",
                "rotation error median " + Num(Get(r, {"rotation_deg", "median"}), "{:.4f}") + "°, max " +
                    Num(Get(r, {"rotation_deg", "max"}), "{:.3f}") + "°; centre error median " +
                    Num(Get(r, {"centre_percent", "median"}), "{:.4f}") + " % of the trajectory"});
  if (Get(sfm, "segments").is_array() && Get(sfm, "segments").size() > 1)
    out += Row({"segments", Num(json(Get(sfm, "segments").size()), "{}") +
                                " (the sequence breaks; the model is the largest, the others are in sparse/segments/)"});
  out += Row({"time", Num(Get(sfm, {"seconds", "total"}), "{:.1f}") + " s (tracking " +
                          Num(Get(sfm, {"seconds", "tracking"}), "{:.1f}") + ", bundle adjustment " +
                          Num(Get(sfm, {"seconds", "bundle_adjustment"}), "{:.1f}") + ")"});
  return out + "</table>\n";
}

// The camera centres projected on their two main directions (PCA): the
// trajectory from above for a flight, from the side of its plane otherwise.
std::string TrajectorySvg(const json& frames) {
  std::vector<Eigen::Vector3d> c;
  for (const json& f : frames)
    if (f.contains("centre")) c.emplace_back(f["centre"][0], f["centre"][1], f["centre"][2]);
  if (c.size() < 2) return "";
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : c) mean += p;
  mean /= static_cast<double>(c.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : c) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d u = eig.eigenvectors().col(2), v = eig.eigenvectors().col(1);
  std::vector<Eigen::Vector2d> q;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& p : c) {
    q.emplace_back((p - mean).dot(u), (p - mean).dot(v));
    lo = lo.cwiseMin(q.back());
    hi = hi.cwiseMax(q.back());
  }
  const double size = 320, margin = 12, span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-12});
  const auto X = [&](const Eigen::Vector2d& p) { return margin + (p.x() - lo.x()) / span * (size - 2 * margin); };
  const auto Y = [&](const Eigen::Vector2d& p) { return size - margin - (p.y() - lo.y()) / span * (size - 2 * margin); };
  std::string points;
  for (const auto& p : q) points += fmt::format("{:.1f},{:.1f} ", X(p), Y(p));
  std::string out = fmt::format(
      "<figure class=\"plot\"><figcaption>camera centres on their two main directions (first frame "
      "green)</figcaption><svg id=\"sfm-trajectory\" width=\"{0}\" height=\"{0}\" viewBox=\"0 0 {0} {0}\">"
      "<polyline points=\"{1}\" fill=\"none\" stroke=\"{2}\" stroke-width=\"1.5\"/>",
      size, points, kBlue);
  out += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"{}\"/>", X(q.front()), Y(q.front()), kGreen);
  return out + "</svg></figure>\n";
}

}  // namespace

std::string SfmSection(const json& sfm) {
  if (!sfm.is_object()) return "";
  std::string out = "<h2 id=\"sfm-section\">Structure from motion</h2>\n<p class=\"note\">No poses were given: the "
                    "cameras come from the frames (sparse/sfm.json, docs/sfm.md).</p>\n" +
                    FiguresTable(sfm);
  const json& frames = Get(sfm, "per_frame");
  if (frames.is_array() && !frames.empty()) {
    out += LinePlotSvg({.id = "sfm-points",
                        .title = "points and live tracks per frame",
                        .x = Labels(frames, "name"),
                        .series = {{"points", Column(frames, {"points"}), kBlue},
                                   {"tracks alive", Column(frames, {"tracks", "alive"}), kOrange}},
                        .unit = {.scale = 1, .unit = "", .decimals = 0}});
    out += TrajectorySvg(frames);
  }
  return out;
}

}  // namespace v2m::report::html
