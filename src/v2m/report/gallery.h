// Thumbnail grids that open one tile at a time, larger, in a lightbox: the
// depth maps (depth | error) and the rendering comparisons (photo | render |
// error). Plain HTML, CSS and a small inline script (no library, nothing
// fetched), so report.html stays one offline file; without script the grid
// still shows every picture.
#pragma once

#include <string>
#include <vector>

namespace v2m::report {

struct GalleryPicture {
  std::string src;    // relative to the report folder
  std::string label;  // under the picture in the lightbox ("inverse depth")
};

struct GalleryTile {
  std::string caption;  // under the thumbnail and in the lightbox (escaped here)
  std::vector<GalleryPicture> pictures;  // the thumbnail shows them side by side, small
  bool marked = false;  // drawn with an outline (a held-out frame)
};

// <div class="gallery-grid" id=`id`>: one clickable tile per entry. Tiles of
// one grid are stepped through together in the lightbox (arrows, ← →).
// `min_tile_px`: the tiles' minimum width, as many per row as fit.
std::string GalleryGrid(const std::string& id, const std::vector<GalleryTile>& tiles, int min_tile_px);

// The lightbox's markup and script, once per page (after the grids).
std::string LightboxHtml();
// Its CSS and the grids', for the page's <style>.
const char* GalleryStyle();

}  // namespace v2m::report
