#include "v2m/texture/texturing.h"

#include "v2m/core/error.h"
#include "v2m/core/interrupt.h"
#include "v2m/core/logging.h"
#include "v2m/texture/adjacency.h"
#include "v2m/texture/fill.h"
#include "v2m/texture/ray_caster.h"
#include "v2m/texture/vertex_colors.h"

#include <chrono>

namespace v2m::texture {

namespace {

std::size_t EstimatePeakBytes(const std::vector<TextureView>& views, const TriangleMesh& mesh, std::size_t faces,
                              std::size_t candidates, std::uint64_t atlas_texels) {
  const std::size_t F = faces, V = mesh.vertices.size();
  return ViewBytes(views) + 3 * (12 * V + 12 * F) + 700 * F + 12 * candidates + 3 * atlas_texels;
}

}  // namespace

TexturedModel TextureMesh(const TriangleMesh& mesh, const std::vector<TextureView>& views,
                          const TextureOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.Check();
  CheckViews(views);
  if (mesh.faces.empty()) throw GeometryError("texturing needs a mesh with faces (this one has none)");
  mesh.Validate("mesh to texture");

  TexturedModel model;
  TexturingStats& st = model.stats;
  {
    const RayCaster caster(mesh);
    VisibleMesh visible = ComputeVisibility(mesh, views, caster, options.visibility, options.refine);
    st.visibility = visible.stats;
    model.mesh = std::move(visible.mesh);
    model.source_face = std::move(visible.source_face);
    ThrowIfInterrupted();  // core/interrupt.h: Ctrl-C stops between steps
    const FaceAdjacency adjacency = BuildFaceAdjacency(model.mesh);
    Labeling labeling = SelectViews(model.mesh, visible.candidates, adjacency, views.size(), options.selection);
    st.labeling = labeling.stats;
    const std::size_t candidates = visible.candidates.entries.size();
    model.face_seen.resize(model.mesh.faces.size());
    for (std::size_t f = 0; f < model.face_seen.size(); ++f)
      model.face_seen[f] = !visible.candidates.of(f).empty() || visible.partly_seen[f];
    visible.candidates = FaceCandidates();  // no longer needed: free before the atlas

    ColorAdjustment adjustment;
    if (options.color.enabled) {
      adjustment = ComputeColorAdjustment(model.mesh, labeling.label, adjacency, views, options.color);
      st.color = adjustment.stats;
    }
    ThrowIfInterrupted();
    Atlas atlas = BuildAtlas(model.mesh, labeling.label, adjacency, views,
                             options.color.enabled ? &adjustment : nullptr, options.atlas);
    st.atlas = atlas.stats;
    model.pages = std::move(atlas.pages);
    model.mesh.wedge_uvs = std::move(atlas.wedge_uvs);
    model.mesh.face_texture = std::move(atlas.face_page);
    model.face_view = std::move(labeling.label);
    st.estimated_peak_bytes = EstimatePeakBytes(views, model.mesh, model.mesh.faces.size(), candidates,
                                                st.atlas.page_texels);

    // Vertex colours: from the atlas; the untextured faces' vertices from the views or grey.
    std::vector<std::uint8_t> has_color;
    model.mesh.colors = VertexColorsFromAtlas(model.mesh, model.pages, Rgb8(128, 128, 128), &has_color);
    if (options.untextured != UntexturedMode::kGrey) {
      std::vector<std::uint8_t> wanted(model.mesh.vertices.size(), 0);
      for (std::size_t f = 0; f < model.mesh.faces.size(); ++f)
        if (model.mesh.face_texture[f] < 0)
          for (std::uint32_t v : model.mesh.faces[f]) wanted[v] = !has_color[v];
      // The input mesh is the occluder: refined faces lie on it.
      VertexColorsFromViews(model.mesh, views, caster, wanted, model.mesh.colors, &has_color,
                            static_cast<float>(std::max(options.visibility.occlusion_margin, 1e-4)));
    }
    if (options.untextured == UntexturedMode::kFill) {
      st.fill_rings = PushVertexColors(model.mesh, model.mesh.colors, has_color);
      const int width = model.pages.empty() ? 1024 : std::max(kFillBlock, model.pages[0].cols / kFillBlock * kFillBlock);
      st.filled_faces = AddFillPage(model.mesh, model.pages, width);
    }
  }
  for (std::size_t f = 0; f < model.mesh.faces.size(); ++f) {
    if (model.mesh.face_texture[f] < 0) ++st.untextured_faces;
    else if (model.face_view[f] >= 0) ++st.textured_faces;
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  V2M_LOG_INFO("texture: {} of {} faces textured from {} views, {} filled, {} untextured, in {:.2f} s (estimated peak "
               "{:.0f} MB)",
               st.textured_faces, model.mesh.faces.size(), views.size(), st.filled_faces, st.untextured_faces,
               st.seconds, st.estimated_peak_bytes / 1e6);
  return model;
}

}  // namespace v2m::texture
