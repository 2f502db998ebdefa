#include "v2m/synth/renderer.h"

#include "v2m/core/parallel.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace v2m::synth {

namespace {
// Points on a bulb for the four anti-aliasing rays of a pixel (a regular
// tetrahedron: soft shadows and a glossy blur over the pixel), and none for
// the single centre ray.
const Vec3f kSampleOffsets[5] = {Vec3f(0.577f, 0.577f, 0.577f), Vec3f(0.577f, -0.577f, -0.577f),
                                 Vec3f(-0.577f, 0.577f, -0.577f), Vec3f(-0.577f, -0.577f, 0.577f), Vec3f::Zero()};
constexpr int kCentreSample = 4;
// Directions of glossy reflections spread by this much (radians, about) over a pixel's samples.
constexpr float kGlossSpread = 0.035f;

// Schlick's approximation of the Fresnel reflectance.
float Schlick(float f0, float cos_incidence) {
  const float c = 1.0f - std::clamp(cos_incidence, 0.0f, 1.0f);
  const float c2 = c * c;
  return f0 + (1.0f - f0) * c2 * c2 * c;
}
}  // namespace

struct Renderer::Impl {
  const Scene* scene = nullptr;
  Vec3f sun = Vec3f::UnitZ();
  RTCDevice device = nullptr;
  RTCScene rtc_scene = nullptr;    // the opaque faces: depth, visibility, shadows
  RTCScene glass_scene = nullptr;  // the transparent faces (null when there are none): colour rays only
  std::vector<int> opaque_face, glass_face;  // Embree primitive id → scene face
  // Point lights, glossy, transparent or emissive materials: the per-ray
  // shading path (ShadeRich); otherwise the sun path, bit for bit as before.
  bool rich = false;

  ~Impl() {
    if (glass_scene) rtcReleaseScene(glass_scene);
    if (rtc_scene) rtcReleaseScene(rtc_scene);
    if (device) rtcReleaseDevice(device);
  }

  void Check(const char* what) const {
    const RTCError error = rtcGetDeviceError(device);
    if (error != RTC_ERROR_NONE) throw std::runtime_error(std::string("Embree: ") + what + " failed (error " +
                                                          std::to_string(static_cast<int>(error)) + ")");
  }

  // One ray against the opaque faces; returns the hit face or -1.
  int Cast(const Vec3f& o, const Vec3f& d, float tnear, float tfar, float* t, float* u, float* v) const {
    const int prim = CastInto(rtc_scene, o, d, tnear, tfar, t, u, v);
    return prim < 0 ? -1 : opaque_face[prim];
  }
  // The same against the transparent faces.
  int CastGlass(const Vec3f& o, const Vec3f& d, float tfar, float* t, float* u, float* v) const {
    if (!glass_scene) return -1;
    const int prim = CastInto(glass_scene, o, d, 0.0f, tfar, t, u, v);
    return prim < 0 ? -1 : glass_face[prim];
  }

  static int CastInto(RTCScene into, const Vec3f& o, const Vec3f& d, float tnear, float tfar, float* t, float* u,
                      float* v) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = o.x();
    rh.ray.org_y = o.y();
    rh.ray.org_z = o.z();
    rh.ray.dir_x = d.x();
    rh.ray.dir_y = d.y();
    rh.ray.dir_z = d.z();
    rh.ray.tnear = tnear;
    rh.ray.tfar = tfar;
    rh.ray.time = 0;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(into, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -1;
    *t = rh.ray.tfar;
    *u = rh.hit.u;
    *v = rh.hit.v;
    return static_cast<int>(rh.hit.primID);
  }

  bool Occluded(const Vec3f& o, const Vec3f& d, float tnear, float tfar) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    ray.org_x = o.x();
    ray.org_y = o.y();
    ray.org_z = o.z();
    ray.dir_x = d.x();
    ray.dir_y = d.y();
    ray.dir_z = d.z();
    ray.tnear = tnear;
    ray.tfar = tfar;
    ray.time = 0;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(rtc_scene, &context, &ray);
    return ray.tfar < 0;  // Embree sets tfar = -inf on a hit
  }

  Vec3f Sky(const Vec3f& d) const {
    const float elevation = std::clamp(d.z() / d.norm(), -1.0f, 1.0f);
    const float t = std::sqrt(std::max(0.0f, elevation));
    return (1 - t) * Vec3f(205, 215, 228) + t * Vec3f(105, 145, 205);
  }

  // What a ray sees at a hit, before shadowing: albedo (filtered texture),
  // the normal turned to the camera, the direct-light factor and the origin
  // for a shadow ray. `footprint_scale` shrinks the texture footprint when a
  // pixel is covered by several rays.
  struct SurfacePoint {
    Vec3f albedo, normal, shadow_origin;
    float direct = 0;
  };
  SurfacePoint AtHit(const Vec3f& o, const Vec3f& d, int f, float t, float u, float v, float inv_focal,
                     float footprint_scale) const {
    const Scene& s = *scene;
    const Texture& tex = s.textures[s.materials[s.face_material[f]].texture];
    const float w = 1.0f - u - v;
    const Vec2f uv = w * s.wedge_uv[3 * f] + u * s.wedge_uv[3 * f + 1] + v * s.wedge_uv[3 * f + 2];
    SurfacePoint sp;
    sp.normal = s.face_normal[f];
    const float dn = d.norm();
    const float dot = sp.normal.dot(d) / dn;
    if (dot > 0) sp.normal = -sp.normal;  // light the side the camera sees
    // Footprint of the ray on the surface in metres → mip level.
    const float cos_view = std::max(std::abs(dot), 0.2f);
    const float footprint = t * dn * inv_focal / cos_view * footprint_scale;
    const float lod = std::log2(std::max(footprint, 1e-9f)) - s.face_texel_log2[f];
    sp.albedo = tex.Sample(uv.x(), uv.y(), lod);
    sp.direct = std::max(0.0f, sp.normal.dot(sun));
    sp.shadow_origin = o + t * d + sp.normal * (2e-3f + 2e-5f * t);
    return sp;
  }

  Vec3f Lit(const SurfacePoint& sp, float direct, const RenderOptions& opt) const {
    const float ambient = static_cast<float>(opt.ambient);
    return sp.albedo * (ambient + (1.0f - ambient) * 1.25f * direct);
  }

  // Colour seen along one ray (direction with z_cam = 1, so t is depth).
  Vec3f Shade(const Vec3f& o, const Vec3f& d, float inv_focal, const RenderOptions& opt) const {
    float t, u, v;
    const int f = Cast(o, d, 0.0f, std::numeric_limits<float>::infinity(), &t, &u, &v);
    if (f < 0) return Sky(d);
    const SurfacePoint sp = AtHit(o, d, f, t, u, v, inv_focal, opt.antialias ? 0.6f : 1.0f);
    float direct = sp.direct;
    if (direct > 0 && opt.shadows && Occluded(sp.shadow_origin, sun, 0.0f, std::numeric_limits<float>::infinity()))
      direct = 0;
    return Lit(sp, direct, opt);
  }

  // The four anti-aliasing rays of a pixel as one Embree packet (they are
  // coherent), and their shadow rays as a second packet. Same result as four
  // Shade calls.
  Vec3f Shade4(const Vec3f& o, const Vec3f (&d)[4], float inv_focal, const RenderOptions& opt) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    alignas(16) int valid[4] = {-1, -1, -1, -1};
    alignas(16) RTCRayHit4 rh;
    for (int i = 0; i < 4; ++i) {
      rh.ray.org_x[i] = o.x();
      rh.ray.org_y[i] = o.y();
      rh.ray.org_z[i] = o.z();
      rh.ray.dir_x[i] = d[i].x();
      rh.ray.dir_y[i] = d[i].y();
      rh.ray.dir_z[i] = d[i].z();
      rh.ray.tnear[i] = 0.0f;
      rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
      rh.ray.time[i] = 0;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.id[i] = static_cast<unsigned>(i);
      rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect4(valid, rtc_scene, &context, &rh);
    SurfacePoint sp[4];
    Vec3f sky_sum = Vec3f::Zero();
    alignas(16) int shadow_valid[4] = {0, 0, 0, 0};
    alignas(16) RTCRay4 shadow;
    bool any_shadow = false;
    for (int i = 0; i < 4; ++i) {
      if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
        sky_sum += Sky(d[i]);
        continue;
      }
      sp[i] = AtHit(o, d[i], opaque_face[rh.hit.primID[i]], rh.ray.tfar[i], rh.hit.u[i], rh.hit.v[i], inv_focal,
                    0.6f);
      if (sp[i].direct > 0 && opt.shadows) {
        shadow_valid[i] = -1;
        any_shadow = true;
        shadow.org_x[i] = sp[i].shadow_origin.x();
        shadow.org_y[i] = sp[i].shadow_origin.y();
        shadow.org_z[i] = sp[i].shadow_origin.z();
      }
    }
    if (any_shadow) {
      for (int i = 0; i < 4; ++i) {
        if (!shadow_valid[i]) {
          shadow.org_x[i] = shadow.org_y[i] = shadow.org_z[i] = 0;
        }
        shadow.dir_x[i] = sun.x();
        shadow.dir_y[i] = sun.y();
        shadow.dir_z[i] = sun.z();
        shadow.tnear[i] = 0.0f;
        shadow.tfar[i] = std::numeric_limits<float>::infinity();
        shadow.time[i] = 0;
        shadow.mask[i] = 0xFFFFFFFFu;
        shadow.id[i] = static_cast<unsigned>(i);
        shadow.flags[i] = 0;
      }
      RTCIntersectContext shadow_context;
      rtcInitIntersectContext(&shadow_context);
      rtcOccluded4(shadow_valid, rtc_scene, &shadow_context, &shadow);
      for (int i = 0; i < 4; ++i)
        if (shadow_valid[i] && shadow.tfar[i] < 0) sp[i].direct = 0;
    }
    Vec3f sum = sky_sum;
    for (int i = 0; i < 4; ++i)
      if (rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID) sum += Lit(sp[i], sp[i].direct, opt);
    return 0.25f * sum;
  }

  // ---- The per-ray path: point lights, glossy reflection, glass, lamps.

  // Direct light at a surface point from the point lights (or the sun when
  // there are none); `sample` picks the point on each bulb.
  float DirectLight(const SurfacePoint& sp, int sample, bool shadows) const {
    const auto& lights = scene->lights;
    if (lights.empty()) {
      if (sp.direct > 0 && shadows && Occluded(sp.shadow_origin, sun, 0.0f, std::numeric_limits<float>::infinity()))
        return 0;
      return sp.direct;
    }
    float sum = 0;
    for (const PointLight& light : lights) {
      const Vec3f bulb = light.position.cast<float>() + static_cast<float>(light.radius) * kSampleOffsets[sample];
      const Vec3f to = bulb - sp.shadow_origin;
      const float d2 = to.squaredNorm();
      const float cos_light = sp.normal.dot(to) / std::sqrt(d2);
      if (cos_light <= 0) continue;
      const float cos_emitter = light.axis.isZero() ? 1.0f : -light.axis.cast<float>().dot(to) / std::sqrt(d2);
      if (cos_emitter <= 0) continue;
      if (shadows && Occluded(sp.shadow_origin, to, 0.0f, 0.999f)) continue;
      sum += static_cast<float>(light.power) * cos_light * cos_emitter / d2;
    }
    return sum;
  }

  // A mirror direction of unit `dn` about the normal `n` (facing the
  // viewer), spread over the pixel's samples by kGlossSpread.
  static Vec3f Reflect(const Vec3f& dn, const Vec3f& n, int sample) {
    Vec3f r = dn - 2.0f * dn.dot(n) * n;
    r = (r + kGlossSpread * kSampleOffsets[sample]).normalized();
    if (r.dot(n) < 0.01f) r = (r + (0.01f - r.dot(n)) * n).normalized();
    return r;
  }

  // Colour of an opaque hit: lamp, or lit texture, plus the reflection of a
  // glossy material (one bounce; reflected rays see no further reflection
  // and no cast shadows).
  Vec3f SurfaceColour(const Vec3f& o, const Vec3f& d, int f, float t, float u, float v, float inv_focal,
                      const RenderOptions& opt, int sample, int bounce) const {
    const Material& m = scene->materials[scene->face_material[f]];
    const SurfacePoint sp = AtHit(o, d, f, t, u, v, inv_focal, sample == kCentreSample ? 1.0f : 0.6f);
    if (m.emissive) return sp.albedo;
    Vec3f colour = Lit(sp, DirectLight(sp, sample, opt.shadows && bounce == 0), opt);
    if (m.reflectance > 0 && bounce == 0) {
      const Vec3f dn = d.normalized();
      const float fresnel = Schlick(m.reflectance, -dn.dot(sp.normal));
      const Vec3f mirrored = ShadeRich(sp.shadow_origin, Reflect(dn, sp.normal, sample), inv_focal, opt, sample, 1);
      colour = (1.0f - fresnel) * colour + fresnel * mirrored;
    }
    return colour;
  }

  // A pane of glass at ray parameter t in front of what the ray sees behind
  // it (`behind`): the light let through, tinted by the glass texture (its
  // smudges), plus a faint Fresnel reflection of the room. No refraction (a
  // thin pane): the ray goes on straight.
  Vec3f GlassColour(const Vec3f& o, const Vec3f& d, int g, float t, float u, float v, const Vec3f& behind,
                    float inv_focal, const RenderOptions& opt, int sample, int bounce) const {
    const Material& m = scene->materials[scene->face_material[g]];
    const Vec3f dn = d.normalized();
    Vec3f n = scene->face_normal[g];
    if (n.dot(dn) > 0) n = -n;
    const SurfacePoint sp = AtHit(o, d, g, t, u, v, inv_focal, 1.0f);
    const Vec3f tint = sp.albedo / 255.0f;
    const float fresnel = Schlick(m.reflectance, -dn.dot(n));
    const Vec3f point = o + t * d;
    const Vec3f mirrored =
        bounce == 0 ? ShadeRich(point + n * (2e-3f + 2e-5f * t), Reflect(dn, n, sample), inv_focal, opt, sample, 1)
                    : behind;
    return (1.0f - fresnel) * m.transmittance * tint.cwiseProduct(behind) + fresnel * mirrored;
  }

  // Colour seen along one ray, all materials' optics included.
  Vec3f ShadeRich(const Vec3f& o, const Vec3f& d, float inv_focal, const RenderOptions& opt, int sample,
                  int bounce) const {
    float t, u, v;
    const int f = Cast(o, d, 0.0f, std::numeric_limits<float>::infinity(), &t, &u, &v);
    Vec3f colour = f < 0 ? Sky(d) : SurfaceColour(o, d, f, t, u, v, inv_focal, opt, sample, bounce);
    float tg, ug, vg;
    const int g = CastGlass(o, d, f < 0 ? std::numeric_limits<float>::infinity() : t, &tg, &ug, &vg);
    if (g >= 0) colour = GlassColour(o, d, g, tg, ug, vg, colour, inv_focal, opt, sample, bounce);
    return colour;
  }
};

namespace {

// An Embree scene of the faces `faces` of `mesh`.
RTCScene BuildEmbreeScene(RTCDevice device, const TriangleMesh& mesh, const std::vector<int>& faces) {
  RTCScene rtc = rtcNewScene(device);
  rtcSetSceneFlags(rtc, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(rtc, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.vertices.size()));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), faces.size()));
  if (!vertices || (!indices && !faces.empty())) {
    rtcReleaseGeometry(geom);
    rtcReleaseScene(rtc);
    throw std::runtime_error("Embree: allocating the mesh buffers failed");
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    std::memcpy(vertices + 3 * i, mesh.vertices[i].data(), 3 * sizeof(float));
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) indices[3 * i + k] = mesh.faces[faces[i]][k];
  rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(rtc, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(rtc);
  return rtc;
}

}  // namespace

Renderer::Renderer(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  impl_->scene = &scene;
  impl_->sun = scene.sun.normalized().cast<float>();
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("Embree: cannot create a device");
  impl_->rich = !scene.lights.empty();
  for (std::size_t f = 0; f < scene.mesh.faces.size(); ++f) {
    const Material& m = scene.materials[scene.face_material[f]];
    (m.transparent() ? impl_->glass_face : impl_->opaque_face).push_back(static_cast<int>(f));
    impl_->rich = impl_->rich || m.transparent() || m.reflectance > 0 || m.emissive;
  }
  impl_->rtc_scene = BuildEmbreeScene(impl_->device, scene.mesh, impl_->opaque_face);
  impl_->Check("building the scene");
  if (!impl_->glass_face.empty()) {
    impl_->glass_scene = BuildEmbreeScene(impl_->device, scene.mesh, impl_->glass_face);
    impl_->Check("building the transparent faces");
  }
}

Renderer::~Renderer() = default;

const Scene& Renderer::scene() const { return *impl_->scene; }

RenderOutput Renderer::Render(const Camera& camera, const RenderOptions& options, const Camera* odd_rows) const {
  const Intrinsics& k = camera.intrinsics;
  const int w = k.width, h = k.height;
  RenderOutput out;
  out.rgb.create(h, w, CV_32FC3);
  out.depth = DepthMap(w, h);
  out.face.create(h, w, CV_32SC1);
  out.glass.create(h, w, CV_8UC1);
  const float inv_focal = static_cast<float>(1.0 / std::sqrt(k.fx * k.fy));
  // Rotated grid: four samples, no two sharing a row or a column.
  static const float kOffsets[4][2] = {{-0.125f, -0.375f}, {0.375f, -0.125f}, {0.125f, 0.375f}, {-0.375f, 0.125f}};

  struct RayFrame {
    Vec3f origin;
    Eigen::Matrix3f Rt;  // camera → world rotation
    double fx, fy, cx, cy, skew;
    Vec3f Direction(double x, double y) const {
      const double yn = (y - cy) / fy;
      const double xn = (x - cx - skew * yn) / fx;
      return Rt * Vec3f(static_cast<float>(xn), static_cast<float>(yn), 1.0f);
    }
  };
  auto frame_of = [&](const Camera& cam) {
    RayFrame f;
    f.origin = cam.pose.Center().cast<float>();
    f.Rt = cam.pose.R.transpose().cast<float>();
    f.fx = cam.intrinsics.fx;
    f.fy = cam.intrinsics.fy;
    f.cx = cam.intrinsics.cx;
    f.cy = cam.intrinsics.cy;
    f.skew = cam.intrinsics.skew;
    return f;
  };
  const RayFrame main = frame_of(camera);
  const RayFrame odd = odd_rows ? frame_of(*odd_rows) : main;

  std::vector<std::int64_t> sky_per_row(h, 0);
  ParallelFor(0, h, [&](std::int64_t y0, std::int64_t y1) {
    for (int y = static_cast<int>(y0); y < y1; ++y) {
      const RayFrame& colour_frame = (odd_rows && (y % 2 == 1)) ? odd : main;
      auto* rgb = out.rgb.ptr<cv::Vec3f>(y);
      auto* face = out.face.ptr<std::int32_t>(y);
      auto* glass = out.glass.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        // Depth: the centre ray, direction with z_cam = 1 so that t = depth.
        const Vec3f dc = main.Direction(x, y);
        float t, u, v;
        const int f = impl_->Cast(main.origin, dc, 0.0f, std::numeric_limits<float>::infinity(), &t, &u, &v);
        out.depth.at(x, y) = f >= 0 ? t : 0.0f;
        face[x] = f;
        if (f < 0) ++sky_per_row[y];
        float tg, ug, vg;
        glass[x] = impl_->CastGlass(main.origin, dc, f >= 0 ? t : std::numeric_limits<float>::infinity(), &tg, &ug,
                                    &vg) >= 0
                       ? 255
                       : 0;
        Vec3f colour = Vec3f::Zero();
        if (impl_->rich) {
          if (options.antialias) {
            for (int i = 0; i < 4; ++i)
              colour += 0.25f * impl_->ShadeRich(colour_frame.origin,
                                                 colour_frame.Direction(x + kOffsets[i][0], y + kOffsets[i][1]),
                                                 inv_focal, options, i, 0);
          } else {
            colour = impl_->ShadeRich(colour_frame.origin, colour_frame.Direction(x, y), inv_focal, options,
                                      kCentreSample, 0);
          }
        } else if (options.antialias) {
          Vec3f dirs[4];
          for (int i = 0; i < 4; ++i) dirs[i] = colour_frame.Direction(x + kOffsets[i][0], y + kOffsets[i][1]);
          colour = impl_->Shade4(colour_frame.origin, dirs, inv_focal, options);
        } else {
          colour = impl_->Shade(colour_frame.origin, colour_frame.Direction(x, y), inv_focal, options);
        }
        rgb[x] = cv::Vec3f(colour.x(), colour.y(), colour.z());
      }
    }
  });
  for (std::int64_t n : sky_per_row) out.sky_pixels += n;
  return out;
}

Renderer::Hit Renderer::Intersect(const Vec3d& origin, const Vec3d& direction, double tnear, double tfar) const {
  Hit hit;
  float t, u, v;
  const float far = std::isfinite(tfar) ? static_cast<float>(tfar) : std::numeric_limits<float>::infinity();
  const int f = impl_->Cast(origin.cast<float>(), direction.cast<float>(), static_cast<float>(tnear), far, &t, &u, &v);
  if (f < 0) return hit;
  hit.hit = true;
  hit.t = t;
  hit.face = f;
  hit.u = u;
  hit.v = v;
  return hit;
}

bool Renderer::Visible(const Vec3d& from, const Vec3d& to, double relative_margin) const {
  const Vec3d d = to - from;
  return !impl_->Occluded(from.cast<float>(), d.cast<float>(), 0.0f, static_cast<float>(1.0 - relative_margin));
}

}  // namespace v2m::synth
