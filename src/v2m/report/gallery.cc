#include "v2m/report/gallery.h"

#include "v2m/report/report_html.h"

#include <fmt/format.h>

namespace v2m::report {

namespace {

constexpr const char* kStyle = R"(
.gallery-grid { display: grid; gap: 10px; margin: 8px 0; }
.tile { margin: 0; padding: 4px; border: 1px solid #dde2ec; border-radius: 4px; cursor: zoom-in; background: #fafbfd; }
.tile:hover, .tile:focus { border-color: #4a78c2; outline: none; box-shadow: 0 0 0 2px #c9d8f2; }
.tile.marked { border: 2px solid #d19a2c; }
.tile .thumbs { display: flex; gap: 2px; } .tile .thumbs img { flex: 1 1 0; min-width: 0; width: 100%; display: block; }
.tile figcaption { font-size: 12px; color: #556; margin-top: 2px; overflow: hidden; text-overflow: ellipsis; white-space: nowrap; }
#lightbox { position: fixed; inset: 0; z-index: 10; background: rgba(12, 16, 24, 0.95); display: flex;
  flex-direction: column; align-items: center; justify-content: center; gap: 10px; }
#lightbox[hidden] { display: none; }
#lightbox .lb-body { display: flex; gap: 8px; justify-content: center; width: 92vw; }
#lightbox figure { margin: 0; flex: 1 1 0; min-width: 0; text-align: center; }
#lightbox figure img { width: 100%; max-height: 78vh; object-fit: contain; display: block; background: #000; }
#lightbox figure figcaption, #lightbox .lb-caption { color: #e6e9f0; font-size: 13px; }
#lightbox button { position: absolute; background: none; border: 0; color: #fff; font-size: 40px; cursor: pointer; padding: 8px 16px; }
#lightbox .lb-close { top: 4px; right: 8px; } #lightbox .lb-prev { left: 4px; top: 45%; } #lightbox .lb-next { right: 4px; top: 45%; }
)";

// The script: a tile opens its pictures (copies of the thumbnails' <img>, the
// same files, shown large) in #lightbox; ← → step through the tile's grid,
// Esc or a click beside the pictures closes. window.V2M_LIGHTBOX tells a test
// which tile is open.
constexpr const char* kScript = R"(<script>
(function () {
  const box = document.getElementById('lightbox');
  const body = box.querySelector('.lb-body'), caption = box.querySelector('.lb-caption');
  let tiles = [], index = -1;
  function show() {
    const tile = tiles[index];
    body.replaceChildren(...Array.from(tile.querySelectorAll('.thumbs img')).map(function (img) {
      const figure = document.createElement('figure'), label = document.createElement('figcaption');
      figure.appendChild(img.cloneNode());
      label.textContent = img.dataset.label || '';
      figure.appendChild(label);
      return figure;
    }));
    caption.textContent = tile.dataset.caption + '  (' + (index + 1) + ' of ' + tiles.length + ')';
    box.hidden = false;
    window.V2M_LIGHTBOX = { grid: tile.parentElement.id, index: index };
  }
  function open(tile) {
    tiles = Array.from(tile.parentElement.querySelectorAll('.tile'));
    index = tiles.indexOf(tile);
    show();
  }
  function step(delta) { index = (index + delta + tiles.length) % tiles.length; show(); }
  function close() { box.hidden = true; body.replaceChildren(); window.V2M_LIGHTBOX = null; }
  document.querySelectorAll('.gallery-grid .tile').forEach(function (tile) {
    tile.addEventListener('click', function () { open(tile); });
    tile.addEventListener('keydown', function (e) {
      if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); open(tile); }
    });
  });
  box.querySelector('.lb-close').addEventListener('click', close);
  box.querySelector('.lb-prev').addEventListener('click', function () { step(-1); });
  box.querySelector('.lb-next').addEventListener('click', function () { step(1); });
  box.addEventListener('click', function (e) { if (e.target === box || e.target === body) close(); });
  document.addEventListener('keydown', function (e) {
    if (box.hidden) return;
    if (e.key === 'Escape') close();
    else if (e.key === 'ArrowLeft') step(-1);
    else if (e.key === 'ArrowRight') step(1);
  });
})();
</script>
)";

std::string Tile(const GalleryTile& tile) {
  const std::string caption = EscapeHtml(tile.caption);
  std::string out = fmt::format("<figure class=\"tile{}\" tabindex=\"0\" data-caption=\"{}\"><div class=\"thumbs\">",
                                tile.marked ? " marked" : "", caption);
  for (const GalleryPicture& p : tile.pictures)
    out += fmt::format("<img src=\"{}\" alt=\"{} {}\" data-label=\"{}\">", EscapeHtml(p.src), EscapeHtml(p.label),
                       caption, EscapeHtml(p.label));
  return out + "</div><figcaption>" + caption + "</figcaption></figure>\n";
}

}  // namespace

std::string GalleryGrid(const std::string& id, const std::vector<GalleryTile>& tiles, int min_tile_px) {
  std::string out = fmt::format(
      "<div class=\"gallery-grid\" id=\"{}\" style=\"grid-template-columns: repeat(auto-fill, minmax({}px, 1fr))\">\n",
      EscapeHtml(id), min_tile_px);
  for (const GalleryTile& tile : tiles) out += Tile(tile);
  return out + "</div>\n";
}

std::string LightboxHtml() {
  return std::string("<div id=\"lightbox\" hidden role=\"dialog\" aria-modal=\"true\" aria-label=\"picture\">"
                     "<button class=\"lb-close\" aria-label=\"close\">×</button>"
                     "<button class=\"lb-prev\" aria-label=\"previous\">‹</button>"
                     "<button class=\"lb-next\" aria-label=\"next\">›</button>"
                     "<div class=\"lb-body\"></div><div class=\"lb-caption\"></div></div>\n") +
         kScript;
}

const char* GalleryStyle() { return kStyle; }

}  // namespace v2m::report
