// The Delaunay tetrahedralisation of a point set as flat arrays (what the
// graph cut labels), and walks of a line through it from one of its vertices.
//
// The walk projects the vertices it meets onto the plane orthogonal to the
// line (the line becomes the origin of that plane): the facet it crosses is
// the one whose projected triangle holds the origin. Entering a tetrahedron
// through a facet (a, b, c), only its fourth vertex v is new, and the facet it
// leaves by follows from the signs of three 2-D cross products of v with a, b
// and c (Platis & Theoharis 2003, in Plücker form) — a few multiplications
// per step instead of three ray–triangle intersections, and no distance
// comparison that rounding could get wrong. The distance along the line to a
// crossing comes from the barycentric coordinates of the origin in the
// projected facet.
#pragma once

#include "v2m/core/types.h"

#include <array>
#include <cstdint>
#include <vector>

namespace v2m::tessellate {

struct Tetrahedra {
  struct Cell {
    std::array<std::int32_t, 4> vertex;  // vertex ids
    std::array<std::int32_t, 4> across;  // facet k (opposite vertex k): neighbour << 2 | its index of
                                         // the shared facet; −1 = the infinite cell (outside the hull)
  };
  std::vector<Vec3d> points;  // per vertex
  std::vector<Cell> cells;    // the finite tetrahedra
  std::vector<std::int32_t> star_begin, star;  // CSR: the cells around each vertex (empty for a duplicate point)

  std::int32_t size() const { return static_cast<std::int32_t>(cells.size()); }
  std::int32_t neighbor(std::int32_t c, int k) const {
    const std::int32_t a = cells[c].across[k];
    return a < 0 ? -1 : a >> 2;
  }
  int mirror(std::int32_t c, int k) const { return cells[c].across[k] & 3; }
};

// Throws GeometryError when the points span no volume (all on one plane,
// line or point). Duplicate points share one vertex: the others have an
// empty star.
Tetrahedra Tetrahedralise(const std::vector<Vec3d>& points);

// A walk along the half-line from vertex p in direction d, cell by cell.
class RayWalk {
 public:
  // The walks from p along +d and −d (d a unit vector); either may be
  // outside() at once (p on the hull, that side pointing out of it).
  static void Start(const Tetrahedra& m, std::int32_t p, const Vec3d& d, RayWalk* forward, RayWalk* backward);

  bool outside() const { return cell_ < 0; }  // left the hull (or never entered it)
  bool lost() const { return lost_; }         // no facet could be told apart (degenerate geometry)
  std::int32_t cell() const { return cell_; }
  int exit_facet() const { return exit_; }  // the facet of cell() the line leaves by
  double exit_t() const { return t_; }      // its distance from p along the walk

  // Into the cell across the exit facet; false when that is outside the hull
  // or the walk is lost.
  bool Advance();

 private:
  struct Projected {
    double x, y, t;  // in the plane orthogonal to the line; distance along it
  };
  Projected Project(std::int32_t v) const;
  void SetExit(std::int32_t opposite_vertex);

  const Tetrahedra* m_ = nullptr;
  Vec3d o_ = Vec3d::Zero(), d_ = Vec3d::Zero();  // origin p, direction
  Vec3d u_ = Vec3d::Zero(), w_ = Vec3d::Zero();  // a basis of the plane orthogonal to d_
  std::int32_t cell_ = -1;
  int exit_ = -1;
  double t_ = 0;
  bool lost_ = false;
  std::array<std::int32_t, 3> face_{};  // the exit facet's vertices, counter-clockwise around the line
  std::array<Projected, 3> proj_{};
};

}  // namespace v2m::tessellate
