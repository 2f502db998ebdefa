// `video2mesh texture`: textures a mesh from posed images (dissertation
// Sec. 5.4 and beyond) and exports OBJ+MTL+PNG, binary glTF and a coloured
// PLY into one folder, with a summary in DIR/texture.json.
#include "commands.h"

#include "v2m/core/error.h"
#include "v2m/texture/texture_job.h"

#include <cstdio>
#include <memory>

namespace v2m::cli {

namespace fs = std::filesystem;

namespace {

struct TextureCliOptions {
  texture::TextureOptions o;
  std::string mesh, images, poses, depth, out, views = "graph", color_adjust = "on", untextured = "fill";
};

bool ParseOnOff(const std::string& text, const char* flag) {
  if (text == "on") return true;
  if (text == "off") return false;
  throw InvalidArgument(std::string(flag) + " '" + text + "': expected on or off");
}

}  // namespace

Command RegisterTexture(CLI::App& app) {
  auto c = std::make_shared<TextureCliOptions>();
  texture::TextureOptions& o = c->o;
  app.add_option("--mesh", c->mesh, "Mesh to texture (PLY)")->required();
  app.add_option("--images", c->images, "Folder of the images named by the poses")->required();
  app.add_option("--poses", c->poses, "Pose source: colmap:DIR, par:FILE or projmatrix:DIR")->required();
  app.add_option("--depth", c->depth, "Folder of depth maps <stem>.depth.bin|.pfm (the 2·eps test)");
  app.add_option("--out", c->out, "Output folder (model.obj/.mtl/_tex*.png, model.glb, model.ply)")->required();
  app.add_option("--views", c->views, "View selection: best (dissertation) or graph (MRF, alpha-expansion)")
      ->capture_default_str();
  app.add_option("--color-adjust", c->color_adjust, "Global colour adjustment of the seams: on or off")
      ->capture_default_str();
  app.add_option("--untextured", c->untextured,
                 "Faces no view sees wholly: fill (colours of the views and neighbours, opaque), grey (alpha 0.5) "
                 "or vertex-colors")
      ->capture_default_str();
  app.add_option("--min-cos", o.visibility.min_cos_angle, "Smallest cos of the viewing angle")->capture_default_str();
  app.add_option("--depth-eps", o.visibility.depth_eps, "eps of the 2·eps depth test")->capture_default_str();
  app.add_option("--neighbour-bonus", o.selection.neighbour_bonus,
                 "best: A_tex as a multiple of the median score (0 = off)")->capture_default_str();
  app.add_option("--smoothness", o.selection.smoothness, "graph: seam weight per seam pixel")->capture_default_str();
  app.add_option("--max-page-size", o.atlas.max_page_size, "Largest texture page side (texels)")->capture_default_str();
  app.add_option("--padding", o.atlas.padding, "Texels of image content around every patch")->capture_default_str();
  app.add_option("--texel-scale", o.atlas.texel_scale, "Texels per source pixel, (0, 1]")->capture_default_str();
  app.add_flag("!--no-refine", o.refine.enabled, "Do not subdivide faces that no view sees wholly");
  app.add_option("--max-faces", o.refine.max_faces, "Subdivision stops at this many faces in all (0 = no budget)")
      ->capture_default_str();
  app.add_option("--min-textured-area", o.min_textured_area,
                 "Fail (exit 2) when less than this fraction of the mesh's area is textured from the views")
      ->capture_default_str();
  app.footer("Example:\n  video2mesh texture --mesh data/urban/gt/mesh.ply --images data/urban/images \\\n"
             "      --poses colmap:data/urban/sparse --out model");
  return [c] {
    texture::TextureOptions o = c->o;
    o.selection.method = texture::ParseViewSelectionMethod(c->views);
    o.color.enabled = ParseOnOff(c->color_adjust, "--color-adjust");
    o.untextured = texture::ParseUntexturedMode(c->untextured);
    o.Check();
    const nlohmann::json summary = texture::RunTextureJob({c->mesh, c->images, c->poses, c->depth, o}, c->out);
    texture::PrintTextureSummary(summary, stdout);
    const fs::path out = c->out;
    std::printf("  wrote %s, %s, %s\n", (out / "model.obj").string().c_str(), (out / "model.glb").string().c_str(),
                (out / "model.ply").string().c_str());
  };
}

}  // namespace v2m::cli
