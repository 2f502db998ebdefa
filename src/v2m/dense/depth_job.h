// The multi-view depth stage as one call: depth maps of the chosen reference
// frames of a posed image folder, written with their confidences, previews,
// optional dense points and a JSON summary. `video2mesh depth` and the depth
// stage of `video2mesh run` are both thin wrappers of RunDepthJob.
#pragma once

#include "v2m/dense/multiview.h"
#include "v2m/dense/plane_fill.h"
#include "v2m/dense/world_plane.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace v2m::dense {

// What to do with the agreement of each depth map with its neighbours' depth
// maps of the same run (depth_consistency.h).
enum class ConsistencyMode { kOff, kReport, kFilter };
ConsistencyMode ParseConsistencyMode(const std::string& text);  // off | report | filter
const char* ToString(ConsistencyMode mode);

struct DepthJobOptions {
  std::filesystem::path images;  // folder of the frames
  std::string poses;             // pose source (io/pose_source.h)
  std::string frames = "all";    // ParseFrameList syntax
  int every = 1;                 // then keep every k-th of those frames (the 1st, the (k+1)-th, ...)
  MultiViewOptions multiview;
  ConsistencyMode consistency = ConsistencyMode::kReport;
  double tolerance = 0.01;  // relative depth tolerance of the agreement check
  // After all maps are computed: the piecewise-planar fill of plane_fill.h,
  // from the depths `plane_fill.min_confirmations` neighbours confirm (within
  // `tolerance`). With plane_fill_check, a filled pixel that some neighbour's
  // filled map checks but none confirms takes its own depth back.
  bool plane_fill = false;
  PlaneFillOptions plane_fill_options;
  // Then (before the check) the world planes of world_plane.h: the frames'
  // planes clustered in space, each segment given the one that explains it.
  bool world_planes = false;
  WorldPlaneOptions world_plane_options;
  bool plane_fill_check = true;
};

// Where the outputs go. Files are named by the frame's image stem.
struct DepthJobLayout {
  std::filesystem::path depth_dir;    // <stem>.depth.bin, <stem>.conf.bin (COLMAP float layout)
  std::filesystem::path preview_dir;  // <stem>.png, coloured inverse depth
  std::filesystem::path points_dir;   // <stem>.ply dense points; empty: none
  std::filesystem::path summary;      // per-frame JSON (neighbours, range, labels, times, agreement)

  // `video2mesh depth --out DIR`: DIR/depth/, DIR/preview/, DIR/points/, DIR/depth.json.
  static DepthJobLayout Separate(const std::filesystem::path& out, bool points);
  // One folder for everything (the run's WORK/depth): no points.
  static DepthJobLayout Flat(const std::filesystem::path& dir);
};

// Computes and writes the depth maps; returns the summary it wrote (an array,
// one object per reference frame, in frame order). Throws v2m::Error for bad
// input (see LoadSequence, ParseFrameList, ComputeDepthMap). A frame whose
// depth map fails geometrically (no neighbour qualifies, no depth range) is
// skipped with a warning and a {"frame", "skipped": why} entry — unless it is
// the only frame, or every frame fails: then the GeometryError is thrown.
// Shows a progress bar named "depth" over the reference frames.
nlohmann::json RunDepthJob(const DepthJobOptions& options, const DepthJobLayout& layout);

}  // namespace v2m::dense
