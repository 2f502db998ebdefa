// Marching cubes: the triangles of the zero level set of a trilinear-sampled
// field inside one cube of eight corner samples.
//
// The triangle table is generated, not typed in: for every sign pattern the
// crossings on each face of the cube are joined by chords, the chords chain
// into closed loops around the negative region, and each loop is fanned into
// triangles, with no diagonal inside an ambiguous face (where the
// neighbouring cube could draw the same segment); a loop that has no such
// triangulation (a tunnel through the cube) is fanned around its centre, the
// mean of its crossings. A face with two diagonally opposite negative corners is
// ambiguous; it is resolved by the sign of the mean of its four values (the
// face centre of the bilinear interpolant's cheap stand-in), which depends on
// that face's values only. Neighbouring cubes therefore always make the same
// choice on the face they share, and the surface of a grid of cubes has no
// cracks: every mesh edge inside the grid is shared by exactly two triangles.
//
// Conventions: corner c sits at (c & 1, (c >> 1) & 1, (c >> 2) & 1); a corner
// is inside when its value is negative. Edge e runs along axis e / 4 from
// CubeEdgeCorners(e)[0] to [1] (the lower corner first). Triangles are
// oriented so that their right-hand normal points from the negative side to
// the non-negative side (for a signed distance, outwards).
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace v2m::tessellate {

using CubeTriangle = std::array<std::uint8_t, 3>;  // three cube edges, or kCubeCentre
constexpr std::uint8_t kCubeCentre = 12;

// The two corners edge `edge` (0..11) joins, lower corner first.
std::array<int, 2> CubeEdgeCorners(int edge);

struct CubeSurface {
  std::span<const CubeTriangle> triangles;
  // When a triangle uses kCubeCentre: the edges whose crossings it is the
  // mean of (at most one centre per cube); empty otherwise.
  std::span<const std::uint8_t> centre_edges;
};

// The triangles of the surface value = 0 in a cube with these corner values
// (any finite floats). Empty when all corners are on one side.
CubeSurface CubeTriangles(const std::array<float, 8>& values);

// Where the surface crosses an edge whose end values are a (lower corner) and
// b, as a fraction of the edge from the lower corner; a and b must be on
// different sides. Clamped to [0.001, 0.999] so that crossings on different
// edges of one corner never coincide (no zero-area triangles).
inline float EdgeCrossing(float a, float b) {
  const float t = a / (a - b);
  return t < 0.001f ? 0.001f : (t > 0.999f ? 0.999f : t);
}

}  // namespace v2m::tessellate
