// Colours for the faces that no view textures (UntexturedMode::kFill, the
// default): instead of the dissertation's semi-transparent grey, every
// such face gets a small block of its own in an extra texture page, filled
// from its vertices' colours, so that the exported model has no untextured
// material at all.
//
// Vertex colours come, in this order of preference, from the atlas (the
// vertex has a textured corner), from the views that see the vertex
// (VertexColorsFromViews: faces seen in part, or rejected by the depth or
// photo test), and otherwise by a push from the coloured neighbourhood:
// rings of uncoloured vertices next to coloured ones take their coloured
// neighbours' mean, ring after ring (Jacobi order: deterministic). A
// component with no coloured vertex at all stays grey 128.
#pragma once

#include "v2m/core/triangle_mesh.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace v2m::texture {

// Fills colors[v] for the vertices with known[v] == 0 from the coloured
// neighbourhood (see above); sets known[v] = 1 for those it reached.
// Returns the number of rings.
int PushVertexColors(const TriangleMesh& mesh, std::vector<Rgb8>& colors, std::vector<std::uint8_t>& known);

// Texels per side of a fill block (the face's corners sit on texel
// centres (0, 0), (k − 1, 0), (0, k − 1) of its block, so bilinear look-ups
// inside the face never leave the block).
inline constexpr int kFillBlock = 4;

// Gives every face with face_texture[f] < 0 a fill block in one new page
// appended to `pages` (width `page_width`, a multiple of kFillBlock),
// filled by barycentric interpolation of the face's vertex colours (RGB;
// pages are BGR), and sets face_texture and wedge_uvs. Returns the faces
// filled (0: no page added).
std::size_t AddFillPage(TriangleMesh& mesh, std::vector<cv::Mat>& pages, int page_width);

}  // namespace v2m::texture
