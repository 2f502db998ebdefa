// Wavefront OBJ + MTL: the textured model that every viewer opens.
//
// WriteObj(".../model.obj", mesh, pages) writes
//   model_tex<N>.png  one PNG per texture page,
//   model.mtl         "material_<N>" (map_Kd model_tex<N>.png) per page, plus a
//                     grey "untextured" material (alpha 0.5) when some face has none,
//   model.obj         v (with "r g b" in 0..1 when the mesh has colours),
//                     vt (one per distinct wedge UV), vn (per vertex, when the
//                     mesh has normals), and faces grouped by material under
//                     "usemtl": untextured faces first, then page 0, 1, ...;
//                     within a group the mesh's face order is kept.
// The OBJ is written last, so its presence means the model is complete; each
// file is written atomically. Floats use the shortest exact representation.
#pragma once

#include "v2m/core/triangle_mesh.h"

#include <opencv2/core.hpp>

#include <filesystem>
#include <vector>

namespace v2m::io {

// Throws GeometryError for an invalid mesh, InvalidArgument when a face's
// texture index has no page, textured faces lack UVs, or a page is empty.
void WriteObj(const std::filesystem::path& obj_path, const TriangleMesh& mesh,
              const std::vector<cv::Mat>& texture_pages);

// A minimal reader (for round trips and simple inputs): v (optional colour),
// vt, vn, f with "v", "v/vt", "v//vn", "v/vt/vn" and negative indices;
// polygons are fan-triangulated. Per-corner normals become per-vertex normals
// (the last corner naming a vertex wins). usemtl sets face_texture: a
// material with a map_Kd in the mtllib file gets its rank among those
// materials; a material without map_Kd gets -1; a material the MTL does not
// declare (or without a readable MTL) gets the next index in order of first
// use. Without any usemtl, face_texture stays empty. When `texture_files` is
// given it receives, per texture index, the map_Kd path (resolved against the
// MTL's folder; empty when unknown). Other statements (o, g, s, l, ...) are
// ignored. FormatError names file and line for bad numbers, non-finite
// values and indices out of range.
TriangleMesh ReadObj(const std::filesystem::path& path,
                     std::vector<std::filesystem::path>* texture_files = nullptr);

// A textured model with its pages, for rendering it (texture/render_evaluation.h).
struct TexturedObj {
  TriangleMesh mesh;                                // as ReadObj reads it
  std::vector<cv::Mat> pages;                       // per texture index, CV_8UC3 BGR; empty when no face uses it
  std::vector<std::filesystem::path> page_files;    // per texture index, the map_Kd path
};

// ReadObj made strict, since a model judged by its texture must be complete:
// besides ReadObj's errors, FormatError naming the OBJ and line for an
// mtllib that cannot be read, a usemtl of a material the MTL does not
// declare (or before any mtllib), a face of a textured material without a vt
// at every corner; naming the MTL and the map_Kd line for a texture that
// does not exist or does not decode; GeometryError for an invalid mesh.
TexturedObj ReadTexturedObj(const std::filesystem::path& path);

}  // namespace v2m::io
