// The texturing stage as one call: visibility (ray casting + optional depth
// test, with refinement of faces no view sees wholly), view selection (the
// dissertation's criterion or the MRF labelling), global colour
// adjustment, atlas, and colours for untextured faces.
//
// Peak memory (bytes), F = faces after refinement, V = vertices, N = views,
// c = mean candidates per face (≤ max_candidates), A = atlas texels:
//   images and depth maps of the views (ViewBytes)
//   + mesh copies ≈ 3 · (12 V + 12 F)             input, refined, output
//   + Embree BVH ≈ 100 F
//   + candidates 12 c F + 8 F                     (visibility.h)
//   + adjacency ≈ 1.5 F · (16 + 8)                (adjacency.h)
//   + labelling ≈ 60 F + (F/N ≤ faces per view) · 80 (graph cut of one move)
//   + colour adjustment ≈ 3 F · 150               (variables, rows, CG vectors)
//   + atlas: 3 A + 40 F                           (pages, corner positions, UVs)
// i.e. about ViewBytes + (700 + 12 c) F + 3 A for the default options.
#pragma once

#include "v2m/core/triangle_mesh.h"
#include "v2m/texture/atlas.h"
#include "v2m/texture/color_adjustment.h"
#include "v2m/texture/texture_options.h"
#include "v2m/texture/texture_view.h"
#include "v2m/texture/view_selection.h"
#include "v2m/texture/visibility.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace v2m::texture {

struct TexturingStats {
  VisibilityStats visibility;
  LabelingStats labeling;
  ColorAdjustmentStats color;
  AtlasStats atlas;
  std::size_t textured_faces = 0;    // from a view
  std::size_t filled_faces = 0;      // from the fill page (UntexturedMode::kFill; fill.h)
  std::size_t untextured_faces = 0;  // neither (grey or vertex colours)
  int fill_rings = 0;                // rings of the colour push (fill.h)
  std::size_t estimated_peak_bytes = 0;  // the formula above, for this input
  double seconds = 0;
};

struct TexturedModel {
  // The refined mesh with wedge UVs, face_texture (page or −1) and vertex
  // colours (atlas colour averaged over the textured corners; for vertices
  // of untextured faces only: grey 128, or the views' colours with
  // UntexturedMode::kVertexColors, or with kFill the views' colours else
  // the neighbours'). With kFill the faces no view textures have a block
  // of the last page (face_view −1, face_texture ≥ 0).
  TriangleMesh mesh;
  std::vector<cv::Mat> pages;             // CV_8UC3, BGR
  std::vector<std::int32_t> face_view;    // per face: the view it is textured from, −1 = none
  std::vector<std::uint32_t> source_face; // per face: the input face it lies in
  std::vector<std::uint8_t> face_seen;    // per face: some view sees it, wholly or in part
  TexturingStats stats;
};

// Throws InvalidArgument for bad options or views, GeometryError for a mesh
// without faces.
TexturedModel TextureMesh(const TriangleMesh& mesh, const std::vector<TextureView>& views,
                          const TextureOptions& options);

}  // namespace v2m::texture
