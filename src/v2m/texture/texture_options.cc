#include "v2m/texture/texture_options.h"

#include "v2m/core/error.h"

#include <cmath>

namespace v2m::texture {

namespace {

void Require(bool ok, const char* field, const std::string& expected) {
  if (!ok) throw InvalidArgument(std::string("texture option ") + field + ": expected " + expected);
}
bool Finite(double x) { return std::isfinite(x); }

}  // namespace

ViewSelectionMethod ParseViewSelectionMethod(const std::string& text) {
  if (text == "best") return ViewSelectionMethod::kBest;
  if (text == "graph") return ViewSelectionMethod::kGraph;
  throw InvalidArgument("view selection '" + text + "': expected best or graph");
}

const char* ToString(ViewSelectionMethod method) {
  return method == ViewSelectionMethod::kBest ? "best" : "graph";
}

UntexturedMode ParseUntexturedMode(const std::string& text) {
  if (text == "grey" || text == "gray") return UntexturedMode::kGrey;
  if (text == "vertex-colors" || text == "vertex-colours") return UntexturedMode::kVertexColors;
  if (text == "fill") return UntexturedMode::kFill;
  throw InvalidArgument("untextured mode '" + text + "': expected fill, grey or vertex-colors");
}

const char* ToString(UntexturedMode mode) {
  switch (mode) {
    case UntexturedMode::kGrey: return "grey";
    case UntexturedMode::kVertexColors: return "vertex-colors";
    case UntexturedMode::kFill: break;
  }
  return "fill";
}

void TextureOptions::Check() const {
  const VisibilityOptions& v = visibility;
  Require(Finite(v.min_cos_angle) && v.min_cos_angle >= 0 && v.min_cos_angle < 1, "min_cos_angle", "a value in [0, 1)");
  Require(Finite(v.fallback_min_cos) && v.fallback_min_cos >= 0 && v.fallback_min_cos < 1, "fallback_min_cos",
          "a value in [0, 1)");
  Require(Finite(v.sample_spacing_px) && v.sample_spacing_px >= 0.5, "sample_spacing_px", "at least 0.5 pixels");
  Require(v.max_samples_per_edge >= 1 && v.max_samples_per_edge <= 256, "max_samples_per_edge", "1 ... 256");
  Require(Finite(v.image_margin_px) && v.image_margin_px >= 0, "image_margin_px", "a margin >= 0");
  Require(Finite(v.depth_eps) && v.depth_eps > 0 && v.depth_eps < 1, "depth_eps", "a value in (0, 1)");
  Require(Finite(v.occlusion_margin) && v.occlusion_margin >= 0 && v.occlusion_margin < 0.5, "occlusion_margin", "a value in [0, 0.5)");
  Require(Finite(v.outlier_min_distance) && v.outlier_min_distance >= 0, "outlier_min_distance", ">= 0");
  Require(Finite(v.outlier_mad_factor) && v.outlier_mad_factor > 0, "outlier_mad_factor", "> 0");
  Require(v.max_candidates >= 1 && v.max_candidates <= 65535, "max_candidates", "1 ... 65535");
  Require(Finite(min_textured_area) && min_textured_area >= 0 && min_textured_area <= 1, "min_textured_area",
          "a fraction in [0, 1]");
  const RefineOptions& r = refine;
  Require(Finite(r.min_face_px) && r.min_face_px >= 0.5, "min_face_px", "at least 0.5 pixels");
  Require(Finite(r.resolution_ratio) && r.resolution_ratio >= 1, "resolution_ratio", ">= 1");
  Require(Finite(r.resolution_min_face_px) && r.resolution_min_face_px >= 0.5, "resolution_min_face_px",
          "at least 0.5 pixels");
  Require(r.max_level >= 0 && r.max_level <= 30, "max_level", "0 ... 30");
  Require(Finite(r.max_growth) && r.max_growth >= 0, "max_growth", ">= 0");
  Require(r.max_faces >= 0, "max_faces", ">= 0 (0 = no absolute budget)");
  const ViewSelectionOptions& s = selection;
  Require(Finite(s.neighbour_bonus) && s.neighbour_bonus >= 0, "neighbour_bonus", ">= 0");
  Require(Finite(s.smoothness) && s.smoothness >= 0, "smoothness", ">= 0");
  Require(s.max_cycles >= 1 && s.max_cycles <= 100, "max_cycles", "1 ... 100");
  Require(Finite(s.min_change_fraction) && s.min_change_fraction >= 0 && s.min_change_fraction < 1,
          "min_change_fraction", "a value in [0, 1)");
  const ColorAdjustmentOptions& c = color;
  Require(Finite(c.smoothness) && c.smoothness > 0, "color smoothness", "> 0");
  Require(Finite(c.robust_log_difference) && c.robust_log_difference > 0, "robust_log_difference", "> 0");
  Require(Finite(c.prior) && c.prior >= 0, "color.prior", ">= 0");
  Require(c.max_iterations >= 1, "color max_iterations", ">= 1");
  Require(Finite(c.tolerance) && c.tolerance > 0 && c.tolerance < 1, "color tolerance", "a value in (0, 1)");
  const AtlasOptions& a = atlas;
  Require(a.max_page_size >= 64 && a.max_page_size <= 16384, "max_page_size", "64 ... 16384");
  Require(a.padding >= 0 && a.padding <= 64, "padding", "0 ... 64");
  Require(a.align >= 1 && a.align <= 64 && (a.align & (a.align - 1)) == 0, "align", "a power of two in 1 ... 64");
  Require(Finite(a.texel_scale) && a.texel_scale > 0 && a.texel_scale <= 1, "texel_scale", "a value in (0, 1]");
  Require(Finite(a.min_fill) && a.min_fill >= 0 && a.min_fill < 1, "min_fill", "a value in [0, 1)");
  Require(2 * a.padding + 2 * a.align < a.max_page_size, "padding", "much smaller than max_page_size");
}

}  // namespace v2m::texture
