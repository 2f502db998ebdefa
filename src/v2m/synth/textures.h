// Procedural texture images for the synthetic scenes. Every texture tiles
// (its noise is periodic over the image) and is a pure function of its kind
// and the seed.
//
// Tile sizes in metres (how the scenes map them):
//   grass 48 × 48, road 16 (along) × 9 (across, the full carriageway with
//   edge lines and a dashed centre line), asphalt 10 × 10, sidewalk 6 × 6
//   (1.5 m slabs), flat roof 16 × 16, concrete 4 × 4, trim 2 × 2, roof tiles
//   4 × 4 (u along the eaves, v up the slope).
//   Interior: polished stone floor 4 × 4 (60 cm slabs, deliberately weak),
//   interior plaster 4 × 4 (weak), wood 2 × 2 (grain along u), fabric 1 × 1,
//   books 2 × 2 (shelves of 40 cm), parquet 2 × 2, glass pane 2 × 2 (a
//   near-white tint with faint smudges), lamp 1 × 1 (uniform). A rug is one
//   tile, the painting tile holds 2 × 2 pictures: the scene maps them onto
//   the objects.
//   Facades (brick, plaster, glass): kFacadeBaysPerTile bays ×
//   kFacadeFloorsPerTile floors, one window per bay and floor, v = 0 at a
//   floor boundary; the scene scales a bay to the building's bay width and
//   floor height.
#pragma once

#include "v2m/synth/scene.h"

#include <cstdint>

namespace v2m::synth {

enum TextureKind : int {
  kGrassTexture = 0,
  kRoadTexture,
  kAsphaltTexture,
  kSidewalkTexture,
  kBrickFacadeTexture,
  kPlasterCreamTexture,
  kPlasterGrayTexture,
  kGlassFacadeTexture,
  kRoofRedTexture,
  kRoofGrayTexture,
  kFlatRoofTexture,
  kConcreteTexture,
  kTrimTexture,
  // Interior (interior_scene.cc).
  kFloorStoneTexture,
  kInteriorPlasterTexture,
  kWoodTexture,
  kFabricTexture,
  kBooksTexture,
  kPaintingTexture,
  kRugTexture,
  kLampTexture,
  kGlassPaneTexture,
  kParquetTexture,
  kTextureKindCount
};

inline constexpr int kFacadeBaysPerTile = 8;
inline constexpr int kFacadeFloorsPerTile = 4;

const char* TextureKindName(int kind);
// Metres per tile along u and v for the kinds mapped metrically (not facades).
Vec2d TextureTileSize(int kind);

// InvalidArgument for an unknown kind.
Texture MakeTexture(int kind, std::uint64_t seed);

}  // namespace v2m::synth
