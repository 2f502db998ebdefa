#include "v2m/texture/texture_job.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/io/ply.h"
#include "v2m/texture/model_writer.h"
#include "v2m/texture/texture_view.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace v2m::texture {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The fraction of the area some view sees (wholly or in part) that is
// textured from a view (not filled, not grey); the rest of a mesh (ground to
// the horizon, the far side of an object) is nobody's texture to give.
// NaN when no view sees any of the mesh.
double TexturedFractionOfSeenArea(const TexturedModel& m) {
  double textured = 0, seen = 0;
  for (std::size_t f = 0; f < m.mesh.faces.size(); ++f) {
    if (f >= m.face_seen.size() || !m.face_seen[f]) continue;
    const auto& t = m.mesh.faces[f];
    const Vec3f a = m.mesh.vertices[t[0]], b = m.mesh.vertices[t[1]], c = m.mesh.vertices[t[2]];
    const double area = 0.5 * static_cast<double>((b - a).cross(c - a).norm());
    seen += area;
    if (m.face_view[f] >= 0) textured += area;
  }
  return seen > 0 ? textured / seen : std::numeric_limits<double>::quiet_NaN();
}

json SummaryJson(const TexturedModel& m, const TextureOptions& o, std::size_t views, const ModelFiles& files) {
  const TexturingStats& s = m.stats;
  return {{"views", views},
          {"textured_fraction_of_seen_area", TexturedFractionOfSeenArea(m)},
          {"method", ToString(o.selection.method)},
          {"color_adjust", o.color.enabled},
          {"faces", {{"input", s.visibility.input_faces}, {"output", m.mesh.faces.size()},
                     {"textured", s.textured_faces}, {"filled", s.filled_faces},
                     {"untextured", s.untextured_faces},
                     {"seen_wholly", s.visibility.wholly_seen}, {"seen_in_part", s.visibility.partly_seen},
                     {"unseen", s.visibility.unseen}}},
          {"visibility", {{"rays", s.visibility.rays}, {"candidates", s.visibility.candidates},
                          {"rejected_occluded", s.visibility.rejected_occluded},
                          {"rejected_depth", s.visibility.rejected_depth},
                          {"rejected_photo", s.visibility.rejected_photo},
                          {"without_depth", s.visibility.without_depth},
                          {"rejected_unconfirmed", s.visibility.rejected_unconfirmed},
                          {"grazing", s.visibility.grazing},
                          {"seconds", s.visibility.seconds}}},
          {"labeling", {{"patches", s.labeling.patches}, {"seam_edges", s.labeling.seam_edges},
                        {"seam_length_px", s.labeling.seam_length_px}, {"energy", s.labeling.energy},
                        {"initial_energy", s.labeling.initial_energy}, {"seconds", s.labeling.seconds}}},
          {"color", {{"seam_rms_before", s.color.seam_rms_before}, {"seam_rms_after", s.color.seam_rms_after},
                     {"iterations", s.color.iterations}, {"seconds", s.color.seconds}}},
          {"atlas", {{"pages", s.atlas.pages}, {"patches", s.atlas.patches}, {"page_texels", s.atlas.page_texels},
                     {"patch_texels", s.atlas.patch_texels}, {"seconds", s.atlas.seconds}}},
          {"files", {{"obj", files.obj.filename().string()}, {"glb", files.glb.filename().string()},
                     {"ply", files.ply.filename().string()}}},
          {"estimated_peak_bytes", s.estimated_peak_bytes},
          {"seconds", s.seconds}};
}

}  // namespace

json RunTextureJob(const TextureJobOptions& o, const fs::path& out) {
  o.texture.Check();
  if (fs::exists(out) && !fs::is_directory(out)) throw IoError(out.string() + ": exists and is not a folder");
  const TriangleMesh mesh = io::ReadPly(o.mesh);
  if (mesh.faces.empty()) throw GeometryError(o.mesh.string() + ": the mesh has no faces");
  const std::vector<TextureView> views = LoadViews(o.images, o.poses, o.depth);
  const TexturedModel model = TextureMesh(mesh, views, o.texture);
  const double textured = TexturedFractionOfSeenArea(model);
  if (std::isnan(textured))
    throw GeometryError(fmt::format("{}: none of the {} views sees the mesh: do the poses match the images, and "
                                    "does the mesh lie where the cameras look?",
                                    o.mesh.string(), views.size()));
  if (textured < o.texture.min_textured_area)
    throw GeometryError(fmt::format(
        "{}: only {:.1f} % of the mesh's area that the {} views see is textured from them (at least {:.0f} % "
        "needed, min_textured_area): do the poses match the images?",
        o.mesh.string(), 100 * textured, views.size(), 100 * o.texture.min_textured_area));
  const ModelFiles files = WriteTexturedModel(out, model, o.texture.untextured != UntexturedMode::kGrey);
  const json summary = SummaryJson(model, o.texture, views.size(), files);
  WriteFileAtomically(out / "texture.json", [&](std::ostream& s) { s << summary.dump(2) << "\n"; }, false);
  return summary;
}

void PrintTextureSummary(const json& s, std::FILE* to) {
  const json &f = s["faces"], &l = s["labeling"], &a = s["atlas"];
  std::fprintf(to, "textured %zu of %zu faces (%zu input faces) from %zu views, %s selection, colour adjustment %s\n",
               f["textured"].get<std::size_t>(), f["output"].get<std::size_t>(), f["input"].get<std::size_t>(),
               s["views"].get<std::size_t>(), s["method"].get<std::string>().c_str(),
               s["color_adjust"].get<bool>() ? "on" : "off");
  std::fprintf(to, "  %zu filled from the views' or the neighbours' colours, %zu untextured\n",
               f["filled"].get<std::size_t>(), f["untextured"].get<std::size_t>());
  std::fprintf(to, "  %zu patches, %zu seam edges; %zu atlas pages (%.1f Mtexels); %.2f s\n",
               l["patches"].get<std::size_t>(), l["seam_edges"].get<std::size_t>(), a["pages"].get<std::size_t>(),
               a["page_texels"].get<double>() / 1e6, s["seconds"].get<double>());
}

}  // namespace v2m::texture
