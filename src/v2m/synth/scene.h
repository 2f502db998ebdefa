// A synthetic scene: the exact surface as a triangle mesh, a material per
// face (texture, region, weak-texture flag) and procedural texture images
// with their UVs, plus hints for the default flight.
//
// Conventions: metres; x east, y north, z up; ground at z = 0. UVs are in
// texture tiles (the texture repeats: u, v wrap), v up as in OBJ; the texel
// of a UV is (u·W − 0.5, (1 − v)·H − 0.5) modulo the size.
#pragma once

#include "v2m/core/point_cloud.h"
#include "v2m/core/triangle_mesh.h"
#include "v2m/core/types.h"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace v2m::synth {

enum class SceneKind { kUrban, kHouse, kFacade, kInterior };
// "urban", "house", "facade", "interior"; InvalidArgument otherwise.
SceneKind ParseSceneKind(const std::string& name);
const char* ToString(SceneKind kind);

// An RGB texture (8 bits per channel) with its mip pyramid; sizes are powers
// of two. Sampling is trilinear (bilinear within a level) with wrap-around.
class Texture {
 public:
  Texture() = default;
  Texture(int width, int height);  // InvalidArgument unless powers of two

  int width() const { return levels_.empty() ? 0 : levels_[0].width; }
  int height() const { return levels_.empty() ? 0 : levels_[0].height; }
  int levels() const { return static_cast<int>(levels_.size()); }
  bool empty() const { return levels_.empty(); }

  // Level-0 texel; rgb in [0, 255] (clamped, rounded).
  void Set(int x, int y, const Vec3f& rgb);
  Vec3f Get(int level, int x, int y) const;
  // Rebuilds levels 1.. by 2×2 box filtering of level 0.
  void BuildMips();

  // lod = log2(texels per sample footprint at level 0), clamped to the pyramid.
  Vec3f Sample(float u, float v, float lod) const;
  Vec3f SampleLevel(int level, float u, float v) const;  // bilinear

  cv::Mat ToBgr() const;  // level 0 as CV_8UC3 (for inspection)

 private:
  struct Level {
    int width = 0, height = 0;
    std::vector<std::array<std::uint8_t, 4>> texels;  // RGBx, row-major
  };
  std::vector<Level> levels_;
};

// What part of the scene a surface belongs to (for error break-downs).
enum class Region : int { kGround = 0, kWall = 1, kRoof = 2, kDetail = 3 };
const char* ToString(Region region);

struct Material {
  std::string name;
  int texture = -1;     // index into Scene::textures
  bool weak = false;    // deliberately weak texture (matching alone fails)
  bool hidden = false;  // never visible (ground under a building)
  Region region = Region::kGround;
  // Optics beyond a matte surface (renderer.h): the mirror reflectance at
  // normal incidence (Schlick's F0; the reflected ray's colour is mixed in,
  // more at grazing angles: a glossy floor), the fraction of the light from
  // behind that a transparent surface lets through (> 0: glass, which is in
  // the mesh but not in the depth maps nor in the dense ground-truth points)
  // and an emitter drawn with its texture colour, unlit (a lamp).
  float reflectance = 0;
  float transmittance = 0;
  bool emissive = false;
  bool transparent() const { return transmittance > 0; }
};

// A light bulb: a sphere of `radius` (soft shadows) at `position` whose
// direct light on a surface facing it at distance d is power / d², in units
// of the full direct light (RenderOptions::ambient is the rest); with an
// `axis`, a downlight: a Lambertian emitter that shines into the hemisphere
// of the axis only (times the cosine to it).
struct PointLight {
  Vec3d position = Vec3d::Zero();
  double radius = 0.05;
  double power = 1.0;
  Vec3d axis = Vec3d::Zero();  // zero: the same in every direction
};

// Planar texture mapping: uv = ((p − origin)·u_axis / u_size + u_offset,
//                                (p − origin)·v_axis / v_size + v_offset).
struct UvMap {
  Vec3d origin = Vec3d::Zero();
  Vec3d u_axis = Vec3d::UnitX(), v_axis = Vec3d::UnitY();
  double u_size = 1, v_size = 1;  // metres per texture tile
  double u_offset = 0, v_offset = 0;
  Vec2d operator()(const Vec3d& p) const {
    const Vec3d d = p - origin;
    return {d.dot(u_axis) / u_size + u_offset, d.dot(v_axis) / v_size + v_offset};
  }
};

// Where and how to fly by default over a scene.
struct ViewHints {
  Vec3d centre = Vec3d::Zero();          // what the cameras look at (ground level)
  Vec2d half_extent = Vec2d(50, 50);     // of the interesting area, x and y
  double line_offset = 0;                // line path: horizontal distance to the target line (0 = auto)
};

// What a generated scene contains (for tests and dataset.json).
struct SceneInfo {
  int buildings = 0, towers = 0;
  int flat_roofs = 0, gable_roofs = 0, hip_roofs = 0;
  int l_shaped = 0, balconies = 0, roof_overhangs = 0, rooftop_boxes = 0;
  double max_height = 0;
};

struct Scene {
  std::string name;
  SceneInfo info;
  TriangleMesh mesh;                     // the exact surface: vertices + faces
  std::vector<Vec2f> wedge_uv;           // 3 per face (texture tiles)
  std::vector<std::int32_t> face_material;
  std::vector<Vec3f> face_normal;        // unit, outward
  std::vector<float> face_texel_log2;    // log2(metres per level-0 texel) per face
  std::vector<Material> materials;
  std::vector<Texture> textures;
  BoundingBox roi;                       // the scene proper (the far ground excluded)
  Vec3d sun = Vec3d(-0.45, -0.55, 0.70).normalized();  // towards the sun
  std::vector<PointLight> lights;        // when not empty, they light the scene instead of the sun
  ViewHints hints;

  // Diagonal of the region of interest: the scale for tolerances.
  double Diagonal() const { return roi.Diagonal().norm(); }
  // Throws GeometryError on inconsistent sizes or indices.
  void Validate() const;
};

// Accumulates faces; Build() generates the textures and per-face data.
class SceneBuilder {
 public:
  explicit SceneBuilder(std::string name) : name_(std::move(name)) {}

  // A material drawing `texture_kind` (see textures.h); textures are shared
  // between materials of the same kind.
  int AddMaterial(const std::string& name, int texture_kind, Region region, bool weak = false,
                  bool hidden = false);

  void AddTriangle(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec2d& ta, const Vec2d& tb,
                   const Vec2d& tc, int material);
  // A planar convex polygon, fan-triangulated; the winding is fixed so that
  // the face normal points to the side of `outward`. Degenerate fan
  // triangles are dropped.
  void AddPolygon(const std::vector<Vec3d>& points, const UvMap& uv, int material, const Vec3d& outward);

  std::size_t face_count() const { return faces_.size(); }
  // Metres per texture tile of the material's texture (TextureTileSize).
  Vec2d TileSize(int material) const;
  const std::vector<Material>& materials() const { return materials_; }
  // To set a material's optics (reflectance, transmittance, emissive).
  Material& material(int m);

  // Generates the textures (seeded) and returns the scene.
  Scene Build(const BoundingBox& roi, const ViewHints& hints, std::uint64_t seed);

 private:
  std::string name_;
  std::vector<Material> materials_;
  std::vector<int> material_kind_;
  std::vector<Vec3f> vertices_;
  std::vector<TriangleMesh::Face> faces_;
  std::vector<Vec2f> uvs_;
  std::vector<std::int32_t> face_material_;
};

Scene BuildUrbanScene(std::uint64_t seed);
Scene BuildFacadeScene(std::uint64_t seed);
Scene BuildHouseScene(std::uint64_t seed);
Scene BuildInteriorScene(std::uint64_t seed);
Scene BuildScene(SceneKind kind, std::uint64_t seed);

}  // namespace v2m::synth
