#include "v2m/synth/scene.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/synth/random.h"
#include "v2m/synth/textures.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace v2m::synth {

SceneKind ParseSceneKind(const std::string& name) {
  if (name == "urban") return SceneKind::kUrban;
  if (name == "house") return SceneKind::kHouse;
  if (name == "facade") return SceneKind::kFacade;
  if (name == "interior") return SceneKind::kInterior;
  throw InvalidArgument("--scene '" + name + "': expected urban, house, facade or interior");
}

const char* ToString(SceneKind kind) {
  switch (kind) {
    case SceneKind::kUrban: return "urban";
    case SceneKind::kHouse: return "house";
    case SceneKind::kFacade: return "facade";
    case SceneKind::kInterior: return "interior";
  }
  return "?";
}

const char* ToString(Region region) {
  switch (region) {
    case Region::kGround: return "ground";
    case Region::kWall: return "wall";
    case Region::kRoof: return "roof";
    case Region::kDetail: return "detail";
  }
  return "?";
}

// ---------------------------------------------------------------- Texture

namespace {
bool IsPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }
}  // namespace

Texture::Texture(int width, int height) {
  if (!IsPowerOfTwo(width) || !IsPowerOfTwo(height))
    throw InvalidArgument("texture size " + std::to_string(width) + "x" + std::to_string(height) +
                          ": expected powers of two");
  Level level;
  level.width = width;
  level.height = height;
  level.texels.assign(static_cast<std::size_t>(width) * height, {0, 0, 0, 255});
  levels_.push_back(std::move(level));
}

void Texture::Set(int x, int y, const Vec3f& rgb) {
  auto& t = levels_[0].texels[static_cast<std::size_t>(y) * levels_[0].width + x];
  for (int c = 0; c < 3; ++c)
    t[c] = static_cast<std::uint8_t>(std::clamp(std::lround(rgb[c]), 0l, 255l));
}

Vec3f Texture::Get(int level, int x, int y) const {
  const Level& l = levels_[level];
  const auto& t = l.texels[static_cast<std::size_t>(y) * l.width + x];
  return {static_cast<float>(t[0]), static_cast<float>(t[1]), static_cast<float>(t[2])};
}

void Texture::BuildMips() {
  levels_.resize(1);
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& src = levels_.back();
    Level dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    dst.texels.resize(static_cast<std::size_t>(dst.width) * dst.height);
    const int sx = src.width > 1 ? 2 : 1, sy = src.height > 1 ? 2 : 1;
    for (int y = 0; y < dst.height; ++y)
      for (int x = 0; x < dst.width; ++x) {
        int sum[3] = {0, 0, 0};
        for (int dy = 0; dy < sy; ++dy)
          for (int dx = 0; dx < sx; ++dx) {
            const auto& t = src.texels[static_cast<std::size_t>(y * sy + dy) * src.width + x * sx + dx];
            for (int c = 0; c < 3; ++c) sum[c] += t[c];
          }
        const int n = sx * sy;
        auto& t = dst.texels[static_cast<std::size_t>(y) * dst.width + x];
        for (int c = 0; c < 3; ++c) t[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
        t[3] = 255;
      }
    levels_.push_back(std::move(dst));
  }
}

Vec3f Texture::SampleLevel(int level, float u, float v) const {
  const Level& l = levels_[level];
  const float fu = u - std::floor(u), fv = v - std::floor(v);
  const float x = fu * static_cast<float>(l.width) - 0.5f;
  const float y = (1.0f - fv) * static_cast<float>(l.height) - 0.5f;
  const float xf = std::floor(x), yf = std::floor(y);
  const float ax = x - xf, ay = y - yf;
  int x0 = static_cast<int>(xf), y0 = static_cast<int>(yf);
  // x ∈ [-0.5, w - 0.5]: x0 ∈ [-1, w - 1] (w when rounding reaches the edge).
  x0 = ((x0 % l.width) + l.width) % l.width;
  y0 = ((y0 % l.height) + l.height) % l.height;
  const int x1 = x0 + 1 == l.width ? 0 : x0 + 1;
  const int y1 = y0 + 1 == l.height ? 0 : y0 + 1;
  const auto& t00 = l.texels[static_cast<std::size_t>(y0) * l.width + x0];
  const auto& t10 = l.texels[static_cast<std::size_t>(y0) * l.width + x1];
  const auto& t01 = l.texels[static_cast<std::size_t>(y1) * l.width + x0];
  const auto& t11 = l.texels[static_cast<std::size_t>(y1) * l.width + x1];
  Vec3f out;
  for (int c = 0; c < 3; ++c) {
    const float top = t00[c] + ax * (static_cast<float>(t10[c]) - t00[c]);
    const float bottom = t01[c] + ax * (static_cast<float>(t11[c]) - t01[c]);
    out[c] = top + ay * (bottom - top);
  }
  return out;
}

Vec3f Texture::Sample(float u, float v, float lod) const {
  const float max_level = static_cast<float>(levels() - 1);
  lod = std::clamp(lod, 0.0f, max_level);
  const int l0 = static_cast<int>(lod);
  const float f = lod - static_cast<float>(l0);
  const Vec3f c0 = SampleLevel(l0, u, v);
  if (f <= 1e-3f || l0 + 1 >= levels()) return c0;
  return c0 + f * (SampleLevel(l0 + 1, u, v) - c0);
}

cv::Mat Texture::ToBgr() const {
  cv::Mat out(height(), width(), CV_8UC3);
  for (int y = 0; y < height(); ++y)
    for (int x = 0; x < width(); ++x) {
      const auto& t = levels_[0].texels[static_cast<std::size_t>(y) * width() + x];
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(t[2], t[1], t[0]);
    }
  return out;
}

// ---------------------------------------------------------------- Scene

void Scene::Validate() const {
  mesh.Validate("scene " + name);
  const std::size_t nf = mesh.faces.size();
  auto check = [&](std::size_t got, std::size_t want, const char* what) {
    if (got != want)
      throw GeometryError("scene " + name + ": " + std::to_string(got) + " " + what + ", expected " +
                          std::to_string(want));
  };
  check(wedge_uv.size(), 3 * nf, "wedge UVs");
  check(face_material.size(), nf, "face materials");
  check(face_normal.size(), nf, "face normals");
  check(face_texel_log2.size(), nf, "face texel sizes");
  for (std::size_t f = 0; f < nf; ++f) {
    const int m = face_material[f];
    if (m < 0 || m >= static_cast<int>(materials.size()))
      throw GeometryError("scene " + name + ": face " + std::to_string(f) + " has material " + std::to_string(m));
  }
  for (const Material& m : materials) {
    if (m.texture < 0 || m.texture >= static_cast<int>(textures.size()))
      throw GeometryError("scene " + name + ": material " + m.name + " has no texture");
    if (!(m.reflectance >= 0 && m.reflectance <= 1) || !(m.transmittance >= 0 && m.transmittance <= 1))
      throw GeometryError("scene " + name + ": material " + m.name + " has reflectance or transmittance outside [0, 1]");
  }
}

int SceneBuilder::AddMaterial(const std::string& name, int texture_kind, Region region, bool weak,
                              bool hidden) {
  if (texture_kind < 0 || texture_kind >= kTextureKindCount)
    throw InvalidArgument("material " + name + ": unknown texture kind " + std::to_string(texture_kind));
  Material m;
  m.name = name;
  m.region = region;
  m.weak = weak;
  m.hidden = hidden;
  materials_.push_back(m);
  material_kind_.push_back(texture_kind);
  return static_cast<int>(materials_.size()) - 1;
}

Vec2d SceneBuilder::TileSize(int material) const {
  if (material < 0 || material >= static_cast<int>(materials_.size()))
    throw InvalidArgument("TileSize: unknown material " + std::to_string(material));
  return TextureTileSize(material_kind_[material]);
}

Material& SceneBuilder::material(int m) {
  if (m < 0 || m >= static_cast<int>(materials_.size()))
    throw InvalidArgument("material: unknown material " + std::to_string(m));
  return materials_[m];
}

void SceneBuilder::AddTriangle(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec2d& ta,
                               const Vec2d& tb, const Vec2d& tc, int material) {
  const auto base = static_cast<std::uint32_t>(vertices_.size());
  vertices_.push_back(a.cast<float>());
  vertices_.push_back(b.cast<float>());
  vertices_.push_back(c.cast<float>());
  faces_.push_back({base, base + 1, base + 2});
  uvs_.push_back(ta.cast<float>());
  uvs_.push_back(tb.cast<float>());
  uvs_.push_back(tc.cast<float>());
  face_material_.push_back(material);
}

void SceneBuilder::AddPolygon(const std::vector<Vec3d>& points, const UvMap& uv, int material,
                              const Vec3d& outward) {
  if (points.size() < 3) return;
  if (material < 0 || material >= static_cast<int>(materials_.size()))
    throw InvalidArgument("AddPolygon: unknown material " + std::to_string(material));
  Vec3d normal = Vec3d::Zero();  // Newell's method
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3d& p = points[i];
    const Vec3d& q = points[(i + 1) % points.size()];
    normal += p.cross(q);
  }
  std::vector<Vec3d> poly = points;
  if (normal.dot(outward) < 0) std::reverse(poly.begin(), poly.end());
  // Fan with shared vertices (one vertex per polygon corner).
  const auto base = static_cast<std::uint32_t>(vertices_.size());
  for (const Vec3d& p : poly) vertices_.push_back(p.cast<float>());
  for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
    const double area2 = (poly[i] - poly[0]).cross(poly[i + 1] - poly[0]).norm();
    const double scale = std::max({(poly[i] - poly[0]).norm(), (poly[i + 1] - poly[0]).norm(), 1e-9});
    if (area2 <= 1e-9 * scale * scale) continue;  // degenerate (repeated corner)
    faces_.push_back({base, base + static_cast<std::uint32_t>(i), base + static_cast<std::uint32_t>(i + 1)});
    uvs_.push_back(uv(poly[0]).cast<float>());
    uvs_.push_back(uv(poly[i]).cast<float>());
    uvs_.push_back(uv(poly[i + 1]).cast<float>());
    face_material_.push_back(material);
  }
}

Scene SceneBuilder::Build(const BoundingBox& roi, const ViewHints& hints, std::uint64_t seed) {
  Scene scene;
  scene.name = name_;
  scene.mesh.vertices = vertices_;
  scene.mesh.faces = faces_;
  scene.wedge_uv = uvs_;
  scene.face_material = face_material_;
  scene.materials = materials_;
  scene.roi = roi;
  scene.hints = hints;

  // One texture per kind used, in order of first use.
  std::map<int, int> texture_of_kind;
  std::vector<int> kinds;
  for (std::size_t m = 0; m < materials_.size(); ++m) {
    const int kind = material_kind_[m];
    auto [it, inserted] = texture_of_kind.emplace(kind, static_cast<int>(kinds.size()));
    if (inserted) kinds.push_back(kind);
    scene.materials[m].texture = it->second;
  }
  scene.textures.resize(kinds.size());
  for (std::size_t i = 0; i < kinds.size(); ++i)
    scene.textures[i] = MakeTexture(kinds[i], HashCombine(seed, 0x7e47u, static_cast<std::uint64_t>(kinds[i])));

  const std::size_t nf = faces_.size();
  scene.face_normal.resize(nf);
  scene.face_texel_log2.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& face = faces_[f];
    const Vec3d a = vertices_[face[0]].cast<double>(), b = vertices_[face[1]].cast<double>(),
                c = vertices_[face[2]].cast<double>();
    const Vec3d n = (b - a).cross(c - a);
    const double area3d = 0.5 * n.norm();
    scene.face_normal[f] = n.norm() > 0 ? Vec3f(n.normalized().cast<float>()) : Vec3f::UnitZ();
    const Texture& tex = scene.textures[scene.materials[face_material_[f]].texture];
    const Vec2d ta = uvs_[3 * f].cast<double>(), tb = uvs_[3 * f + 1].cast<double>(),
                tc = uvs_[3 * f + 2].cast<double>();
    const Vec2d e1 = (tb - ta).cwiseProduct(Vec2d(tex.width(), tex.height()));
    const Vec2d e2 = (tc - ta).cwiseProduct(Vec2d(tex.width(), tex.height()));
    const double area_texels = 0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x());
    const double texel = area_texels > 0 ? std::sqrt(area3d / area_texels) : 1.0;
    scene.face_texel_log2[f] = static_cast<float>(std::log2(std::max(texel, 1e-9)));
  }
  scene.Validate();
  return scene;
}

Scene BuildScene(SceneKind kind, std::uint64_t seed) {
  switch (kind) {
    case SceneKind::kUrban: return BuildUrbanScene(seed);
    case SceneKind::kHouse: return BuildHouseScene(seed);
    case SceneKind::kFacade: return BuildFacadeScene(seed);
    case SceneKind::kInterior: return BuildInteriorScene(seed);
  }
  throw InvalidArgument("unknown scene kind");
}

}  // namespace v2m::synth
