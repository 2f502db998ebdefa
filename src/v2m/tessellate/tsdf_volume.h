// Volumetric fusion of depth maps: a truncated signed distance field (TSDF)
// on a sparse voxel grid, and its zero level set by marching cubes — one
// surface, whatever the number of depth maps that saw it (Curless & Levoy
// 1996; sparse blocks as in Nießner et al. 2013's voxel hashing).
//
// The grid: voxel v (integer coordinates) is the point v · voxel_size. Voxels
// live in blocks of 8³, allocated only where some depth map put a surface:
// every depth pixel's point, ± the truncation distance along its ray.
//
// Integrating a depth map (camera centre C, depth D(x) along the optical
// axis): for every voxel X of the blocks near this frame's surface, with x its
// pixel and z its depth, the signed distance along the ray is
//   sdf = (D(x) − z) · |ray(x)|      (positive in front of the surface)
// and, when sdf ≥ −truncation (not hidden behind the surface),
//   tsdf = min(1, sdf / truncation)
// joins the voxel's running weighted mean with the pixel's weight (its
// depth confidence relative to confidence_full, at most 1; its colour too when
// |sdf| < truncation). Carving: blocks that lie wholly in front of the
// frame's surface (free space the camera looked through) take tsdf = 1 for
// every voxel the frame sees clearly in front of its depth, so that a wrong
// surface seen by one frame is erased by the frames that look through it.
//
// Extraction: every cube of 8 voxels whose weights all reach min_weight and
// whose crossing edges do not jump by more than max_jump (a jump from free
// space to far behind a surface is an occlusion boundary, not a surface) is
// triangulated (marching_cubes.h). Vertices on shared edges are shared: the
// mesh is welded, oriented towards the cameras, and has vertex colours.
//
// Deterministic: blocks are created in sorted key order, each block is
// updated by one thread in frame order, and the mesh is assembled in block
// key order — the result does not depend on the thread count.
#pragma once

#include "v2m/core/depth_map.h"
#include "v2m/core/triangle_mesh.h"
#include "v2m/tessellate/frame.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

namespace v2m::tessellate {

struct TsdfOptions {
  double voxel_size = 0;         // scene units; 0 = voxel_px × the first frame's median pixel footprint
  double voxel_px = 2.0;         // the automatic voxel size, in pixels at the first frame's median depth
  double truncation_voxels = 4;  // truncation distance, in voxels
  double min_weight = 2;         // a voxel takes part in the surface from this many observations
  double max_weight = 64;        // running means forget older frames beyond this weight (≤ 1000)
  // An observation's weight is its depth's confidence (the dense stage's
  // .conf.bin) over confidence_full, at most 1 (0 = every observation 1: on
  // the demo flight 0.4 lost 1.7 % of F-score and 0.4 dB, min_weight then
  // being reached in fewer places).
  double confidence_full = 0;
  double max_jump = 1.0;         // largest tsdf step across a crossing edge (2 = no test)
  bool carve = true;             // free space seen through erases surfaces (above)
  int pixel_stride = 2;          // allocation looks at every k-th pixel in x and y (a block spans ~16)
  void Check() const;            // throws InvalidArgument naming the field
};

struct TsdfStats {
  std::int64_t frames = 0, blocks = 0, updated_blocks = 0, carved_blocks = 0;
  std::int64_t cubes = 0, triangles = 0;  // surface cubes and triangles of the last extraction
  double voxel_size = 0, truncation = 0;
  std::size_t bytes = 0;  // voxel storage
};

class TsdfVolume {
 public:
  // voxel_size > 0 (resolve the automatic size with AutomaticVoxelSize).
  TsdfVolume(const TsdfOptions& options, double voxel_size);
  ~TsdfVolume();
  TsdfVolume(const TsdfVolume&) = delete;
  TsdfVolume& operator=(const TsdfVolume&) = delete;

  // One depth map (same size as the geometry's image; 0 = no depth) with its
  // frame's colours (8-bit BGR of that size, or empty).
  void Integrate(const FrameGeometry& geometry, const DepthMap& depth, const cv::Mat& image);

  // The zero level set, welded, with vertex colours (grey without images).
  TriangleMesh ExtractMesh();

  const TsdfStats& stats() const { return stats_; }

 private:
  struct Block;
  std::vector<std::int32_t> BlocksNearSurface(const FrameGeometry& g, const DepthMap& depth);
  std::vector<std::int32_t> BlocksInFreeSpace(const FrameGeometry& g, const DepthMap& depth,
                                              const std::vector<std::int32_t>& near) const;
  void UpdateBlock(Block& block, const FrameGeometry& g, const DepthMap& depth, const cv::Mat& image,
                   bool carve_only) const;
  const Block* Find(std::int64_t bx, std::int64_t by, std::int64_t bz) const;

  TsdfOptions o_;
  double voxel_ = 0, truncation_ = 0;
  std::vector<std::unique_ptr<Block>> blocks_;
  std::unordered_map<std::uint64_t, std::int32_t> index_;  // block key → blocks_ index
  TsdfStats stats_;
};

// voxel_px × the median over the depth map's valid pixels of depth / focal.
// Throws GeometryError when the depth map has no depth.
double AutomaticVoxelSize(const FrameGeometry& geometry, const DepthMap& depth, double voxel_px);

}  // namespace v2m::tessellate
