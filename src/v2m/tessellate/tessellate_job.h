// The tessellation stage as one call: the depth maps of a posed sequence's
// reference frames → per-frame RTDQT meshes fused into one mesh (sequence.h),
// written as fused.ply with a JSON summary. `video2mesh tessellate` and the
// tessellate stage of `video2mesh run` are both thin wrappers of it.
//
// LIFT's fused mesh is finished here rather than in the fuser: its layers are
// consolidated into one (LiftOptions::consolidate, layer_consolidation.h),
// the duplicated surface measured by frame while the faces still know their
// frame ("duplicated_surface_before_cleanup" when cleaning follows), and the
// clean-up counts components across layers (layer_components.h).
#pragma once

#include "v2m/tessellate/sequence.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace v2m::tessellate {

struct TessellateJobOptions {
  std::filesystem::path depth;   // <stem>.depth.bin | <stem>.pfm (+ <stem>.conf.bin)
  std::filesystem::path images;  // the frames (vertex colours, pose pairing)
  std::string poses;             // pose source (io/pose_source.h)
  SequenceOptions sequence;
  int every = 1, first = 0, max_frames = -1;  // reference frames: first, first + every, ...
  bool frame_meshes = false;                  // also OUT/frames/<stem>.ply
  bool fate_images = false;                   // OUT/frames/<stem>.fate.png
  bool ascii = false;                         // ascii PLY
  std::vector<double> duplication;            // τ of the duplicated-surface measure (scene units)
  // A reference frame without a depth map: an error, or (the pipeline, whose
  // depth stage skips frames it cannot match) skipped with a warning.
  bool skip_missing_depth = false;
};

// Writes OUT/fused.ply and OUT/summary.json (returned). Throws v2m::Error
// naming the file for a missing or mis-sized depth map or image, and a
// GeometryError when no frame gives a triangle. A progress bar "tessellate"
// runs over the reference frames.
nlohmann::json RunTessellateJob(const TessellateJobOptions& options, const std::filesystem::path& out);

// The summary as the few lines `video2mesh tessellate` prints.
void PrintTessellateSummary(const nlohmann::json& summary, std::FILE* to);

}  // namespace v2m::tessellate
