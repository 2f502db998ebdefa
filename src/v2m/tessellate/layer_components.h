// Connected components of a layered mesh (LIFT after layer consolidation).
//
// The layers of LIFT are not welded: each reference frame's faces share
// vertices only among themselves, so after consolidation one surface is a
// mosaic of pieces of many frames that meet edge to edge without sharing a
// vertex. Counted by shared vertices (mesh_cleanup.h) every piece is a
// component of its own, and removing "small components" would erase most of
// the surface (57 % of the area of the demo flight's LIFT mesh). Here two
// faces of different layers are also joined when a border vertex of one lies
// within `reach` of the other (its depth uncertainty): pieces that meet are
// one component; a fragment that meets nothing stays one.
#pragma once

#include "v2m/core/triangle_mesh.h"

#include <cstdint>
#include <vector>

namespace v2m::tessellate {

struct LayerComponentStats {
  std::int64_t components_in = 0, components_removed = 0;
  std::int64_t faces_removed = 0;
  double area_in = 0, area_removed = 0;
};

// Per face the id of its component (the smallest face index in it).
// face_reach: per face, the distance within which it joins a border vertex
// of another layer (≥ 0). Throws InvalidArgument on a size mismatch.
std::vector<std::int64_t> LayeredComponents(const TriangleMesh& mesh, const std::vector<std::int32_t>& face_layer,
                                            const std::vector<double>& face_reach);

// Drops the components below min_fraction of the mesh's area (with their
// entries of face_layer and face_reach) and the unused vertices.
void RemoveSmallLayeredComponents(TriangleMesh* mesh, std::vector<std::int32_t>* face_layer,
                                  std::vector<double>* face_reach, double min_fraction, LayerComponentStats* stats);

}  // namespace v2m::tessellate
