// The options of `video2mesh run` as one JSON document, one section per stage:
//
//   { "keyframes": {...}, "sfm": {...}, "depth": {...}, "tessellate": {...}, "texture": {...} }
//
// A preset (fast | default | quality) gives every field; a --config file
// (JSON) overrides any of them, section by section. Each stage's section is
// what the manifest records and hashes for it, so changing one field reruns
// from that stage on. docs/pipeline.md lists the fields.
#pragma once

#include "v2m/dense/depth_job.h"
#include "v2m/pipeline/keyframes.h"
#include "v2m/tessellate/sequence.h"
#include "v2m/texture/texture_options.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

// Declared only: sfm_job.h brings Ceres' headers, which stay out of the
// translation units that include this file (DESIGN §6).
namespace v2m::sfm {
struct SfmJobOptions;
}  // namespace v2m::sfm

namespace v2m::run {

const std::vector<std::string>& PresetNames();  // fast, default, quality

// Every field of every section; InvalidArgument for an unknown preset.
nlohmann::json PresetConfig(const std::string& preset);

// The preset overlaid by `config_file` (when not empty). Throws FormatError
// naming the file for bad JSON, and InvalidArgument naming the file, the
// section and the field for an unknown field or a value of the wrong type or
// range.
nlohmann::json LoadRunConfig(const std::string& preset, const std::filesystem::path& config_file);

// A section as the stage's options (validated: InvalidArgument naming the field).
sfm::SfmJobOptions SfmOptionsFromJson(const nlohmann::json& section);
dense::DepthJobOptions DepthOptionsFromJson(const nlohmann::json& section);
tessellate::SequenceOptions TessellateOptionsFromJson(const nlohmann::json& section);
texture::TextureOptions TextureOptionsFromJson(const nlohmann::json& section);

// The depth section's "every": depth maps for every k-th keyframe (the
// tessellation uses the same reference frames).
int ReferenceEvery(const nlohmann::json& depth_section);

}  // namespace v2m::run
