// The workspace folder of a run (DESIGN.md §4):
//
//   WORK/manifest.json   inputs, options, per-stage records (manifest.h)
//   WORK/frames/         decoded keyframes (PNG)
//   WORK/sparse/         cameras.txt, images.txt, points3D.txt (COLMAP text)
//   WORK/depth/          depth maps (+ confidence), previews
//   WORK/denoised/       same layout as depth/
//   WORK/tessellate/     per-reference-frame meshes, fused mesh
//   WORK/surface/        L1-spline surface, DSM raster
//   WORK/model/          model.obj/.mtl + atlas, model.glb
//   WORK/report/         report.json, report.html
//
// Each stage owns exactly one of these folders; the stage runner builds it
// under a temporary name and renames it into place when the stage succeeds.
// WORK/.lock is held (flock) by the process that has the workspace open, so
// two runs never write into one workspace; the kernel drops it when the
// process dies, even by SIGKILL.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace v2m::pipeline {

// The stage folder names, in pipeline order.
const std::vector<std::string>& WorkspaceFolders();

class Workspace {
 public:
  // Opens WORK, creating it (and an empty manifest) when it does not exist or
  // is an empty folder. Throws v2m::Error naming WORK when it is a file, or a
  // non-empty folder without manifest.json (not a video2mesh workspace — we
  // never write into someone else's folder), and FormatError when its
  // manifest is corrupt, and Error when another process holds the workspace.
  // Removes temporary stage folders left by a killed run. Copies share the
  // lock; it is released when the last copy goes.
  static Workspace Open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path manifest_path() const { return root_ / "manifest.json"; }
  // WORK/<folder>; InvalidArgument for a name not in WorkspaceFolders().
  std::filesystem::path folder(const std::string& name) const;
  // Where a stage builds its folder before the rename: WORK/.<folder>.v2m-tmp
  std::filesystem::path temporary_folder(const std::string& name) const;

 private:
  explicit Workspace(std::filesystem::path root) : root_(std::move(root)) {}
  void Lock();
  void RemoveStaleTemporaries() const;
  std::filesystem::path root_;
  std::shared_ptr<const int> lock_fd_;
};

}  // namespace v2m::pipeline
