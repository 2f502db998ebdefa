// `video2mesh stereo`: a disparity map from a rectified image pair (left
// image = reference; left pixel x matches right pixel x − d). Writes a float
// PFM (0 = no value), a coloured PNG preview and, on request, the
// confidence map (PFM, 0 … 1).
#include "commands.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/dense/simd.h"
#include "v2m/dense/stereo.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

namespace v2m::cli {

namespace fs = std::filesystem;

namespace {

struct StereoCliOptions {
  std::string left, right, out, preview, confidence;
  bool no_preview = false;
  std::string method = "sgm", cost = "census", census = "auto";
  dense::StereoOptions stereo;
  bool no_subpixel = false, no_median = false, no_lr_check = false;
};

void ParseCensusWindow(const std::string& text, dense::StereoCostOptions* o) {
  if (text == "auto") {  // the method's window (dense::StereoCensusWindow)
    o->census_width = o->census_height = 0;
    return;
  }
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X'))
    throw InvalidArgument("--census '" + text + "': expected WIDTHxHEIGHT, e.g. 9x7");
  o->census_width = w, o->census_height = h;
}

// Disparity / D through the TURBO colour map (near = red), no value = black.
cv::Mat DisparityPreview(const cv::Mat& disparity, int max_disparity) {
  cv::Mat grey;
  disparity.convertTo(grey, CV_8U, 255.0 / std::max(1, max_disparity - 1));
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar::all(0), disparity <= 0);
  return colour;
}

cv::Mat ReadGrey(const std::string& path, const char* which) {
  if (path.empty()) throw InvalidArgument(std::string("--") + which + ": missing");
  return io::ReadImage(path, cv::IMREAD_GRAYSCALE);
}

void Run(StereoCliOptions& o) {
  dense::StereoOptions& s = o.stereo;
  s.method = dense::ParseStereoMethod(o.method);
  s.cost.type = dense::ParseCostType(o.cost);
  ParseCensusWindow(o.census, &s.cost);
  s.subpixel = !o.no_subpixel, s.median = !o.no_median, s.lr_check = !o.no_lr_check;
  s.confidence = !o.confidence.empty();  // computed only when it is written
  if (fs::path(o.out).extension() != ".pfm") throw InvalidArgument("--out " + o.out + ": expected a .pfm file");

  const cv::Mat left = ReadGrey(o.left, "left"), right = ReadGrey(o.right, "right");
  if (left.size() != right.size())
    throw InvalidArgument("--left " + o.left + " is " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                          " but --right " + o.right + " is " + std::to_string(right.cols) + "x" +
                          std::to_string(right.rows) + ": a rectified pair has images of one size");
  s.Check(left.cols);

  const auto t0 = std::chrono::steady_clock::now();
  const dense::StereoResult r = dense::MatchRectified(left, right, s);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  io::WriteFloatImage(o.out, r.disparity);
  if (!o.no_preview) {
    const fs::path preview = o.preview.empty() ? fs::path(o.out).replace_extension(".png") : fs::path(o.preview);
    io::WriteImage(preview, DisparityPreview(r.disparity, s.max_disparity));
  }
  if (!o.confidence.empty()) io::WriteFloatImage(o.confidence, r.confidence);

  const double cells = static_cast<double>(left.cols) * left.rows * s.max_disparity;
  std::printf("stereo %s: %dx%d, %d disparities, %s / %s", o.out.c_str(), left.cols, left.rows, s.max_disparity,
              dense::StereoMethodName(s.method), dense::CostTypeName(s.cost.type));
  if (s.method == dense::StereoMethod::kSgm) std::printf(" / %d paths", s.paths);
  if (s.method != dense::StereoMethod::kLocal) std::printf(", λ1 %d λ2 %d (costs 0 … %d)", r.p1, r.p2, r.max_cost);
  std::printf("\n  density %.1f %% (uniqueness rejected %lld, left-right rejected %lld, filled %lld), %.3f s, "
              "%.0f M disparity evaluations/s, %s\n",
              100.0 * r.valid / std::max<long long>(1, r.pixels), r.rejected_uniqueness, r.rejected_lr, r.filled,
              seconds, cells / seconds / 1e6, dense::SimdLevelName(dense::ActiveSimdLevel()));
}

}  // namespace

Command RegisterStereo(CLI::App& app) {
  auto o = std::make_shared<StereoCliOptions>();
  dense::StereoOptions& s = o->stereo;
  app.add_option("--left", o->left, "Left (reference) image of the rectified pair")->required();
  app.add_option("--right", o->right, "Right image")->required();
  app.add_option("--max-disp", s.max_disparity, "Disparities 0 … D−1 are searched")->required();
  app.add_option("--out", o->out, "Disparity map (PFM, float, 0 = no value)")->required();
  app.add_option("--preview", o->preview, "Coloured preview (default: --out with .png)");
  app.add_flag("--no-preview", o->no_preview, "Do not write the preview");
  app.add_option("--confidence", o->confidence, "Also write the confidence map (PFM, 0 … 1)");
  app.add_option("--method", o->method, "sgm, dp or local")->capture_default_str();
  app.add_option("--cost", o->cost, "census, sad or ncc")->capture_default_str();
  app.add_option("--paths", s.paths, "SGM paths: 8 or 16")->capture_default_str();
  app.add_option("--p1", s.p1, "λ1 in cost units (0 = automatic, Sec. 4.5.4)")->capture_default_str();
  app.add_option("--p2", s.p2, "λ2 in cost units (0 = automatic)")->capture_default_str();
  app.add_option("--p2-gradient", s.p2_gradient, "SGM: λ2 divided by the intensity step above this (0 = off)")
      ->capture_default_str();
  app.add_option("--window", s.cost.window, "Cost aggregation window (odd; 0 = census 3, sad/ncc 5)")
      ->capture_default_str();
  app.add_option("--census", o->census, "Census transform window WxH (≤ 64 bits), or auto: 7x5 for sgm, 9x7 for dp and local")->capture_default_str();
  app.add_option("--truncation", s.cost.truncation, "SAD truncation ε_max, grey levels")->capture_default_str();
  app.add_option("--uniqueness", s.uniqueness, "Uniqueness ratio in percent (0 = off)")->capture_default_str();
  app.add_option("--lr-max-diff", s.lr_max_diff, "Left-right check tolerance, pixels")->capture_default_str();
  app.add_flag("--no-lr-check", o->no_lr_check, "Keep pixels that fail the left-right check");
  app.add_flag("--no-subpixel", o->no_subpixel, "Integer disparities");
  app.add_flag("--no-median", o->no_median, "No 3x3 median filter");
  app.add_flag("--fill", s.fill, "Fill rejected pixels with the farther neighbouring disparity");
  return [o] { Run(*o); };
}

}  // namespace v2m::cli
