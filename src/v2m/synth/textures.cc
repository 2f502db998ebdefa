#include "v2m/synth/textures.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/synth/random.h"

#include <algorithm>
#include <cmath>
#include <functional>

namespace v2m::synth {
namespace {

// Lattice value in [-1, 1].
inline float LatticeValue(int ix, int iy, std::uint64_t seed) {
  const std::uint64_t h = HashCombine(seed, static_cast<std::uint32_t>(ix), static_cast<std::uint32_t>(iy));
  return static_cast<float>(h >> 40) * (2.0f / 16777216.0f) - 1.0f;
}

inline float Smooth(float t) { return t * t * (3.0f - 2.0f * t); }

// Value noise with period (px, py) lattice cells; x, y in cell units.
float ValueNoise(float x, float y, int px, int py, std::uint64_t seed) {
  const float xf = std::floor(x), yf = std::floor(y);
  const float fx = Smooth(x - xf), fy = Smooth(y - yf);
  int x0 = static_cast<int>(xf) % px, y0 = static_cast<int>(yf) % py;
  if (x0 < 0) x0 += px;
  if (y0 < 0) y0 += py;
  const int x1 = (x0 + 1) % px, y1 = (y0 + 1) % py;
  const float a = LatticeValue(x0, y0, seed), b = LatticeValue(x1, y0, seed);
  const float c = LatticeValue(x0, y1, seed), d = LatticeValue(x1, y1, seed);
  return (a + fx * (b - a)) + fy * ((c + fx * (d - c)) - (a + fx * (b - a)));
}

// Periodic fractal noise in about [-1, 1] over a w × h texel image whose
// largest features are `cell` texels (cell divides w and h).
float Fbm(int x, int y, int w, int h, int cell, int octaves, std::uint64_t seed, float gain = 0.5f) {
  float sum = 0, amp = 1, norm = 0;
  for (int o = 0; o < octaves && cell >= 1; ++o, cell /= 2, amp *= gain) {
    sum += amp * ValueNoise((static_cast<float>(x) + 0.5f) / static_cast<float>(cell),
                            (static_cast<float>(y) + 0.5f) / static_cast<float>(cell), std::max(1, w / cell),
                            std::max(1, h / cell), seed + static_cast<std::uint64_t>(o) * 0x9e37u);
    norm += amp;
  }
  return norm > 0 ? sum / norm : 0.0f;
}

// Per-texel white noise in [-1, 1].
inline float Grain(int x, int y, std::uint64_t seed) { return LatticeValue(x, y, seed ^ 0x5eedu); }

Texture Fill(int w, int h, const std::function<Vec3f(int, int)>& texel) {
  Texture tex(w, h);
  ParallelFor(0, h, [&](std::int64_t y0, std::int64_t y1) {
    for (int y = static_cast<int>(y0); y < y1; ++y)
      for (int x = 0; x < w; ++x) tex.Set(x, y, texel(x, y));
  });
  tex.BuildMips();
  return tex;
}

Vec3f Rgb(float r, float g, float b) { return {r, g, b}; }

Texture Grass(std::uint64_t seed) {
  const int n = 1024;
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const float patch = Fbm(x, y, n, n, 64, 4, seed + 1);          // ~3 m
    const float clump = Fbm(x, y, n, n, 16, 3, seed + 2);          // ~0.75 m
    const float grain = Grain(x, y, seed);
    const float t = std::clamp(0.5f + 0.9f * patch, 0.0f, 1.0f);
    Vec3f c = (1 - t) * Rgb(62, 104, 38) + t * Rgb(128, 134, 62);
    c *= 1.0f + 0.28f * clump + 0.12f * grain;
    if (Fbm(x, y, n, n, 8, 2, seed + 3) > 0.55f) c = c * 0.55f + Rgb(110, 90, 60) * 0.45f;  // bare soil
    return c;
  });
}

Vec3f AsphaltColour(int x, int y, int w, int h, std::uint64_t seed) {
  // Deliberately weak: about ±3 % at metre scale, ±2 % per texel.
  const float large = Fbm(x, y, w, h, std::min(w, h) / 8, 3, seed + 11);
  const float grain = Grain(x, y, seed + 12);
  return Rgb(84, 84, 87) * (1.0f + 0.03f * large + 0.02f * grain);
}

Texture Road(std::uint64_t seed) {
  const int w = 1024, h = 256;            // 16 m along × 9 m across
  const float mu = w / 16.0f, mv = h / 9.0f;  // texels per metre
  return Fill(w, h, [&](int x, int y) -> Vec3f {
    Vec3f c = AsphaltColour(x, y, w, h, seed);
    const float along = (static_cast<float>(x) + 0.5f) / mu;
    const float across = (static_cast<float>(y) + 0.5f) / mv;  // from the top row
    const bool edge_line = std::abs(across - 0.45f) < 0.075f || std::abs(across - 8.55f) < 0.075f;
    const float dash = std::fmod(along, 8.0f);
    const bool centre_line = std::abs(across - 4.5f) < 0.07f && dash < 3.0f;
    if (edge_line || centre_line) {
      const float wear = 0.85f + 0.15f * Fbm(x, y, w, h, 8, 2, seed + 13);
      c = Rgb(228, 228, 222) * wear + c * (1 - wear);
    }
    return c;
  });
}

Texture Asphalt(std::uint64_t seed) {
  const int n = 512;
  return Fill(n, n, [&](int x, int y) -> Vec3f { return AsphaltColour(x, y, n, n, seed); });
}

Texture Sidewalk(std::uint64_t seed) {
  const int n = 512;                    // 6 m, slabs of 1.5 m = 128 texels
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const int sx = x / 128, sy = y / 128;
    const bool joint = (x % 128) < 2 || (y % 128) < 2;
    const float slab = LatticeValue(sx, sy, seed + 21);
    const float stain = Fbm(x, y, n, n, 64, 4, seed + 22);
    Vec3f c = Rgb(172, 166, 156) * (1.0f + 0.08f * slab + 0.07f * stain + 0.05f * Grain(x, y, seed));
    if (joint) c *= 0.62f;
    return c;
  });
}

Texture FlatRoof(std::uint64_t seed) {
  const int n = 512;  // 16 m, deliberately weak
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const float large = Fbm(x, y, n, n, 128, 3, seed + 31);
    return Rgb(160, 158, 152) * (1.0f + 0.02f * large + 0.01f * Grain(x, y, seed));
  });
}

Texture Concrete(std::uint64_t seed) {
  const int n = 512;  // 4 m
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const float blot = Fbm(x, y, n, n, 32, 4, seed + 41);
    return Rgb(168, 164, 156) * (1.0f + 0.12f * blot + 0.06f * Grain(x, y, seed));
  });
}

Texture Trim(std::uint64_t seed) {
  const int n = 256;  // 2 m
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const float blot = Fbm(x, y, n, n, 32, 3, seed + 51);
    return Rgb(222, 218, 208) * (1.0f + 0.04f * blot + 0.02f * Grain(x, y, seed));
  });
}

Texture RoofTiles(std::uint64_t seed, const Vec3f& base) {
  const int n = 512;                    // 4 m × 4 m: courses and tiles of 0.25 m (32 texels)
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const int course = y / 32, in_course = y % 32;
    const int xs = x + (course % 2) * 16;
    const int tile = (xs / 32) % (n / 32);
    const bool gap = (xs % 32) == 0 && in_course > 2;
    const float tone = LatticeValue(tile, course, seed + 61);
    const float weathering = Fbm(x, y, n, n, 64, 4, seed + 63);  // 0.5 m and finer: visible from the air
    const float moss = Fbm(x, y, n, n, 128, 4, seed + 62);
    // Each course darkens towards its top, where the course above overlaps it.
    const float overlap = 0.72f + 0.28f * static_cast<float>(in_course) / 31.0f;
    Vec3f c = base * ((1.0f + 0.22f * tone) * (1.0f + 0.25f * weathering) * overlap *
                      (1.0f + 0.05f * Grain(x, y, seed)));
    if (moss > 0.3f) c = c * 0.6f + Rgb(70, 80, 45) * 0.4f;
    if (gap || in_course < 2) c *= 0.55f;
    return c;
  });
}

enum class FacadeStyle { kBrick, kPlasterCream, kPlasterGray, kGlass };

// One floor × one bay is B × B texels; the bay stands for about 3.2 m × 3.2 m
// (brick, plaster) or 1.6 m × 3.6 m (glass).
Texture Facade(FacadeStyle style, std::uint64_t seed) {
  const int B = style == FacadeStyle::kGlass ? 64 : 128;
  const int w = B * kFacadeBaysPerTile, h = B * kFacadeFloorsPerTile;
  const float m = static_cast<float>(B) / 3.2f;  // texels per metre (plaster, brick)
  Rng palette(seed, 71);
  const Vec3f shutter_colour = std::array<Vec3f, 3>{Rgb(62, 100, 72), Rgb(112, 80, 56), Rgb(80, 96, 118)}
      [palette.UniformInt(0, 2)];
  const Vec3f plaster = style == FacadeStyle::kPlasterCream ? Rgb(226, 208, 168) : Rgb(188, 194, 200);

  return Fill(w, h, [&, B](int x, int y) -> Vec3f {
    const int bx = x / B, fy = y / B;
    const int xb = x % B;
    const int yb = B - 1 - (y % B);  // texels above the floor line
    const std::uint64_t win = HashCombine(seed, static_cast<std::uint64_t>(bx), static_cast<std::uint64_t>(fy));
    auto rnd = [&](int k) { return static_cast<float>(HashCombine(win, static_cast<std::uint64_t>(k)) >> 40) / 16777216.0f; };

    if (style == FacadeStyle::kGlass) {
      const bool mullion = xb < 2 || xb >= B - 1;
      const bool spandrel = yb < B * 22 / 100;
      if (mullion || yb < 2) return Rgb(172, 176, 182) * (1.0f + 0.03f * Grain(x, y, seed));
      if (spandrel) return Rgb(70, 75, 84) * (1.0f + 0.12f * (rnd(1) - 0.5f) + 0.03f * Grain(x, y, seed));
      const float panel = 0.65f + 0.7f * rnd(2);
      const float reflect = Fbm(x, y, w, h, 64, 4, seed + 72);  // clouds mirrored in the glass
      const float diag = static_cast<float>(xb + yb) / static_cast<float>(2 * B);
      Vec3f c = Rgb(38, 70, 96) * panel * (1.0f + 0.35f * reflect) + Rgb(30, 30, 30) * diag;
      return c;
    }

    // Wall material.
    Vec3f wall;
    const float dirt = Fbm(x, y, w, h, 128, 4, seed + 73);
    if (style == FacadeStyle::kBrick) {
      const int course = y / 4;  // 10 cm courses, 20 cm bricks: both divide the tile
      const int xs = x + (course % 2) * 4;
      const bool mortar = (y % 4) == 3 || (xs % 8) == 7;
      const float tone = LatticeValue((xs / 8) % (w / 8), course, seed + 74);
      wall = mortar ? Rgb(178, 172, 160) : Rgb(150, 72, 52) * (1.0f + 0.16f * tone);
      wall *= 1.0f + 0.08f * dirt;
    } else {
      wall = plaster * (1.0f + 0.07f * dirt + 0.035f * Grain(x, y, seed));
      if (yb < static_cast<int>(0.16f * m)) wall *= 0.86f;                      // floor band
      if (yb == static_cast<int>(0.16f * m)) wall *= 1.08f;
    }

    // Window: 1.2 m × 1.5 m, sill at 0.9 m.
    const float xm = (static_cast<float>(xb) + 0.5f) / m - 1.6f;  // metres from the bay centre
    const float zm = (static_cast<float>(yb) + 0.5f) / m;         // metres above the floor line
    const float hw = 0.6f, z0 = 0.9f, z1 = 2.4f, frame = 0.07f;
    if (std::abs(xm) < hw && zm > z0 && zm < z1) {
      const bool is_frame = std::abs(xm) > hw - frame || zm < z0 + frame || zm > z1 - frame ||
                            std::abs(xm) < 0.03f || std::abs(zm - 1.95f) < 0.03f;
      if (is_frame) return Rgb(228, 226, 220) * (1.0f + 0.02f * Grain(x, y, seed));
      Vec3f glass = Rgb(40 + 30 * rnd(3), 50 + 30 * rnd(4), 62 + 34 * rnd(5));
      glass += Rgb(45, 45, 50) * (rnd(6) * (zm - z0) / (z1 - z0));  // sky reflection
      if (rnd(7) < 0.55f) {  // a curtain behind the glass
        const bool left = rnd(8) < 0.5f;
        const float edge = -hw + (0.3f + 0.6f * rnd(9)) * 2 * hw;
        if ((left && xm < edge) || (!left && xm > edge))
          glass = Rgb(120 + 100 * rnd(10), 110 + 90 * rnd(11), 100 + 80 * rnd(12)) * 0.55f;
      }
      return glass;
    }
    if (std::abs(xm) < hw + 0.08f && zm > z0 - 0.07f && zm <= z0) return Rgb(205, 203, 198);  // sill
    if (style == FacadeStyle::kBrick && std::abs(xm) < hw + 0.1f && zm >= z1 && zm < z1 + 0.14f)
      return Rgb(112, 58, 44) * (1.0f + 0.1f * LatticeValue(x / 3, fy, seed + 75));  // lintel
    if (style == FacadeStyle::kPlasterCream && rnd(13) < 0.8f && zm > z0 && zm < z1 &&
        std::abs(xm) >= hw + 0.02f && std::abs(xm) < hw + 0.47f) {
      const bool slat = (static_cast<int>(zm * 20.0f) % 2) == 0;
      return shutter_colour * (slat ? 0.85f : 1.0f) * (1.0f + 0.1f * (rnd(14) - 0.5f));
    }
    return wall;
  });
}

// ---- Interior.

Texture FloorStone(std::uint64_t seed) {
  const int n = 1024;  // 4 m: slabs of 0.6 m do not divide it, so use 0.5 m (128 texels) slabs
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const int sx = x / 128, sy = y / 128;
    const bool joint = (x % 128) == 0 || (y % 128) == 0;
    const float slab = LatticeValue(sx, sy, seed + 81);
    const float cloud = Fbm(x, y, n, n, 128, 4, seed + 82);
    // Deliberately weak: ±2 % between slabs, ±2.5 % veining, ±1 % grain; faint joints.
    Vec3f c = Rgb(196, 190, 180) * (1.0f + 0.02f * slab + 0.025f * cloud + 0.01f * Grain(x, y, seed));
    if (joint) c *= 0.93f;
    return c;
  });
}

Texture InteriorPlaster(std::uint64_t seed) {
  const int n = 512;  // 4 m, deliberately weak (±1.5 % at metre scale)
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const float large = Fbm(x, y, n, n, 128, 3, seed + 91);
    return Rgb(232, 228, 218) * (1.0f + 0.015f * large + 0.008f * Grain(x, y, seed));
  });
}

Texture Wood(std::uint64_t seed) {
  const int n = 512;  // 2 m: boards of 0.125 m (32 texels) along u, grain lines
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const int board = y / 32;
    const float tone = LatticeValue(board, 0, seed + 101);
    const float ring = std::sin(0.35f * static_cast<float>(y % 32) + 6.0f * Fbm(x, y, n, n, 128, 3, seed + 102 + board));
    Vec3f c = Rgb(150, 98, 58) * (1.0f + 0.15f * tone + 0.12f * ring + 0.04f * Grain(x, y, seed));
    if (y % 32 == 0) c *= 0.6f;
    return c;
  });
}

Texture Fabric(std::uint64_t seed) {
  const int n = 256;  // 1 m
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const bool weave = ((x / 2) + (y / 2)) % 2 == 0;
    const float blot = Fbm(x, y, n, n, 32, 3, seed + 111);
    const bool stripe = (x / 16) % 4 == 0;
    Vec3f c = stripe ? Rgb(150, 60, 58) : Rgb(70, 84, 120);
    return c * (1.0f + 0.12f * blot + (weave ? 0.06f : -0.06f));
  });
}

Texture Books(std::uint64_t seed) {
  const int n = 512;  // 2 m × 2 m: 5 shelves of 0.4 m (102.4 texels: rows of 102/103)
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const int shelf = y * 5 / n;
    const int in_shelf = y - shelf * n / 5;
    if (in_shelf < 8) return Rgb(120, 86, 56) * (1.0f + 0.05f * Grain(x, y, seed));  // the board
    // Books of 1.5 ... 5 cm along the shelf, heights 60 ... 95 % of it.
    int start = 0, book = 0;
    std::uint64_t h = HashCombine(seed, static_cast<std::uint64_t>(shelf));
    while (true) {
      h = Mix64(h);
      const int width = 4 + static_cast<int>(h % 9);
      if (x < start + width || start + width >= n) break;
      start += width;
      ++book;
    }
    const std::uint64_t b = HashCombine(seed, static_cast<std::uint64_t>(shelf), static_cast<std::uint64_t>(book));
    const float height = 0.6f + 0.35f * static_cast<float>(b % 1000) / 1000.0f;
    const int top = n / 5 - static_cast<int>(height * static_cast<float>(n / 5 - 8));
    if (in_shelf < top) return Rgb(40, 34, 30);  // the dark back of the shelf
    const Vec3f colours[6] = {Rgb(150, 40, 40), Rgb(40, 70, 130), Rgb(200, 180, 120),
                              Rgb(50, 110, 70), Rgb(220, 220, 210), Rgb(90, 50, 90)};
    Vec3f c = colours[(b >> 12) % 6] * (1.0f + 0.15f * LatticeValue(book, shelf, seed + 121));
    if (x == start) c *= 0.5f;                                                   // gap between books
    if (std::abs(in_shelf - (top + 20)) < 2 && (b >> 20) % 2) c = Rgb(210, 190, 90);  // a title band
    return c;
  });
}

Texture Painting(std::uint64_t seed) {
  const int n = 1024;  // 2 × 2 pictures per tile, each with a dark frame
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const int px = x % (n / 2), py = y % (n / 2);
    if (px < 16 || py < 16 || px >= n / 2 - 16 || py >= n / 2 - 16)
      return Rgb(50, 40, 32) * (1.0f + 0.1f * Grain(x, y, seed));
    const float a = Fbm(x, y, n, n, 128, 5, seed + 131, 0.6f), b = Fbm(x, y, n, n, 64, 4, seed + 132, 0.6f);
    const float t = std::clamp(0.5f + a, 0.0f, 1.0f);
    Vec3f c = (1 - t) * Rgb(30, 70, 140) + t * Rgb(230, 170, 60);
    c = c * (1.0f + 0.6f * b);
    if (b > 0.35f) c = Rgb(200, 60, 50) * (1.0f + 0.2f * a);
    return c;
  });
}

Texture Rug(std::uint64_t seed) {
  const int n = 512;  // one rug per tile: border, field with a lattice of motifs
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const float fibre = 0.06f * Grain(x, y, seed) + 0.08f * Fbm(x, y, n, n, 16, 2, seed + 141);
    const int bx = std::min({x, y, n - 1 - x, n - 1 - y});
    if (bx < 40) return ((bx / 8) % 2 ? Rgb(180, 150, 90) : Rgb(110, 40, 40)) * (1.0f + fibre);
    const int cx = (x - 40) % 72 - 36, cy = (y - 40) % 72 - 36;
    const int diamond = std::abs(cx) + std::abs(cy);
    Vec3f c = Rgb(140, 44, 44);
    if (diamond < 26 && diamond > 18) c = Rgb(210, 190, 140);
    else if (diamond <= 10) c = Rgb(40, 60, 100);
    return c * (1.0f + fibre);
  });
}

Texture Lamp(std::uint64_t) {
  return Fill(64, 64, [&](int, int) -> Vec3f { return Rgb(255, 250, 236); });
}

Texture GlassPane(std::uint64_t seed) {
  const int n = 256;  // 2 m: a faint green tint and smudges (±2 %)
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const float smudge = Fbm(x, y, n, n, 32, 3, seed + 151);
    return Rgb(236, 246, 240) * (1.0f - 0.02f * std::max(0.0f, smudge));
  });
}

Texture Parquet(std::uint64_t seed) {
  const int n = 512;  // 2 m: staggered planks 1 m × 0.125 m
  return Fill(n, n, [&](int x, int y) -> Vec3f {
    const int row = y / 32;
    const int xs = (x + (row % 2) * 128) % n;
    const int plank = xs / 256;
    const float tone = LatticeValue(plank, row, seed + 161);
    const float grain = Fbm(x, y * 8, n, n * 8, 64, 3, seed + 162);
    Vec3f c = Rgb(176, 128, 80) * (1.0f + 0.12f * tone + 0.08f * grain + 0.03f * Grain(x, y, seed));
    if (y % 32 == 0 || xs % 256 == 0) c *= 0.7f;
    return c;
  });
}

}  // namespace

const char* TextureKindName(int kind) {
  static const char* kNames[] = {"grass",        "road",         "asphalt",    "sidewalk", "brick_facade",
                                 "plaster_cream", "plaster_gray", "glass_facade", "roof_tiles_red",
                                 "roof_tiles_gray", "flat_roof",   "concrete",   "trim",
                                 "floor_stone",   "interior_plaster", "wood",  "fabric",  "books",
                                 "painting",      "rug",          "lamp",       "glass_pane", "parquet"};
  static_assert(sizeof(kNames) / sizeof(kNames[0]) == kTextureKindCount);
  if (kind < 0 || kind >= kTextureKindCount) return "?";
  return kNames[kind];
}

Vec2d TextureTileSize(int kind) {
  switch (kind) {
    case kGrassTexture: return {48, 48};
    case kRoadTexture: return {16, 9};
    case kAsphaltTexture: return {10, 10};
    case kSidewalkTexture: return {6, 6};
    case kFlatRoofTexture: return {16, 16};
    case kConcreteTexture: return {4, 4};
    case kTrimTexture: return {2, 2};
    case kRoofRedTexture:
    case kRoofGrayTexture: return {4, 4};
    case kFloorStoneTexture:
    case kInteriorPlasterTexture: return {4, 4};
    case kWoodTexture:
    case kBooksTexture:
    case kGlassPaneTexture:
    case kParquetTexture: return {2, 2};
    default: return {1, 1};
  }
}

Texture MakeTexture(int kind, std::uint64_t seed) {
  switch (kind) {
    case kGrassTexture: return Grass(seed);
    case kRoadTexture: return Road(seed);
    case kAsphaltTexture: return Asphalt(seed);
    case kSidewalkTexture: return Sidewalk(seed);
    case kBrickFacadeTexture: return Facade(FacadeStyle::kBrick, seed);
    case kPlasterCreamTexture: return Facade(FacadeStyle::kPlasterCream, seed);
    case kPlasterGrayTexture: return Facade(FacadeStyle::kPlasterGray, seed);
    case kGlassFacadeTexture: return Facade(FacadeStyle::kGlass, seed);
    case kRoofRedTexture: return RoofTiles(seed, Rgb(168, 74, 52));
    case kRoofGrayTexture: return RoofTiles(seed, Rgb(92, 94, 100));
    case kFlatRoofTexture: return FlatRoof(seed);
    case kConcreteTexture: return Concrete(seed);
    case kTrimTexture: return Trim(seed);
    case kFloorStoneTexture: return FloorStone(seed);
    case kInteriorPlasterTexture: return InteriorPlaster(seed);
    case kWoodTexture: return Wood(seed);
    case kFabricTexture: return Fabric(seed);
    case kBooksTexture: return Books(seed);
    case kPaintingTexture: return Painting(seed);
    case kRugTexture: return Rug(seed);
    case kLampTexture: return Lamp(seed);
    case kGlassPaneTexture: return GlassPane(seed);
    case kParquetTexture: return Parquet(seed);
    default: throw InvalidArgument("unknown texture kind " + std::to_string(kind));
  }
}

}  // namespace v2m::synth
