// The texturing stage as one call: textures a PLY mesh from posed images
// (texturing.h) and writes OBJ+MTL+PNG, binary glTF and a coloured PLY
// (model_writer.h) with a JSON summary. `video2mesh texture` and the model
// stage of `video2mesh run` are both thin wrappers of it.
#pragma once

#include "v2m/texture/texturing.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

namespace v2m::texture {

struct TextureJobOptions {
  std::filesystem::path mesh;    // PLY
  std::filesystem::path images;  // the images the poses name
  std::string poses;             // pose source (io/pose_source.h)
  std::filesystem::path depth;   // depth maps for the 2·eps test; empty: none
  TextureOptions texture;
};

// Writes OUT/model.{obj,mtl,glb,ply}, OUT/model_tex*.png and OUT/texture.json
// (returned). Throws v2m::Error naming the file for a missing or faceless
// mesh, unreadable images or poses.
nlohmann::json RunTextureJob(const TextureJobOptions& options, const std::filesystem::path& out);

// The summary as the lines `video2mesh texture` prints.
void PrintTextureSummary(const nlohmann::json& summary, std::FILE* to);

}  // namespace v2m::texture
