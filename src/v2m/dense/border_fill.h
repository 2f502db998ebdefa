// The plane sweep gives no cost to the pixels closer than win/2 to the
// reference's border (no full window, plane_sweep.h), so a W × H map has a
// frame of 2·(W + H) − 4 pixels (≈ 0.7 % of 640 × 480 with win = 3) without
// depth. They take the depth and confidence of the nearest pixel at distance
// `radius` from the border (the clamped coordinate) when that one has a
// depth: on a smooth surface the depth changes by a fraction of a percent
// per pixel, so replicating it over one or two pixels is within the
// accuracy of the map itself.
#pragma once

#include <vector>

namespace v2m::dense {

// depth, confidence: W × H, row-major, depth 0 = none. Pixels that already
// have a depth are left alone. Throws InvalidArgument for sizes that do not
// match or radius < 0.
void FillWindowBorder(std::vector<float>& depth, std::vector<float>& confidence, int width, int height, int radius);

}  // namespace v2m::dense
