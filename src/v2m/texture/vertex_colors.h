// Per-vertex colours of a textured mesh (for the coloured PLY, and for
// untextured faces with UntexturedMode::kVertexColors).
#pragma once

#include "v2m/core/triangle_mesh.h"
#include "v2m/texture/ray_caster.h"
#include "v2m/texture/texture_view.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace v2m::texture {

// The atlas colour at every textured corner of the vertex, averaged
// (bilinear look-ups in the pages); vertices without a textured corner get
// `fallback` and have has_color[v] = 0.
std::vector<Rgb8> VertexColorsFromAtlas(const TriangleMesh& mesh, const std::vector<cv::Mat>& pages,
                                        const Rgb8& fallback, std::vector<std::uint8_t>* has_color);

// The mean colour of the views in which vertex v is in front of the camera,
// inside the image and not occluded (a ray from the camera centre), for the
// vertices with wanted[v] != 0; others and vertices no view sees keep
// colors[v]. Colours are RGB (the views' images are BGR). With `found`,
// sets found[v] = 1 for the vertices that got a colour. `margin`: the
// occlusion ray stops this fraction of its length short of the vertex
// (VisibilityOptions::occlusion_margin).
void VertexColorsFromViews(const TriangleMesh& mesh, const std::vector<TextureView>& views, const RayCaster& caster,
                           const std::vector<std::uint8_t>& wanted, std::vector<Rgb8>& colors,
                           std::vector<std::uint8_t>* found = nullptr, float margin = 1e-3f);

}  // namespace v2m::texture
