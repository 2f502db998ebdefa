// The interior scene and what the renderer does with its optics: the glossy
// floor breaks photo-consistency while the depth stays exact, the depth maps
// see through the glass, the room is closed and the walk stays inside it.
#include "v2m/core/parallel.h"
#include "v2m/synth/dataset_writer.h"
#include "v2m/synth/point_sampling.h"
#include "v2m/synth/renderer.h"
#include "v2m/synth/scene.h"
#include "v2m/synth/test_geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace v2m::synth {
namespace {

int MaterialNamed(const Scene& scene, const std::string& name) {
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    if (scene.materials[m].name == name) return static_cast<int>(m);
  return -1;
}

// The default walk at a small size.
std::vector<Camera> Walk(const Scene& scene, int w, int h) {
  SynthOptions o;
  o.scene = SceneKind::kInterior;
  const Intrinsics k = MakeIntrinsics(w, h, DefaultsFor(SceneKind::kInterior).fov_deg);
  std::vector<Camera> cams;
  for (const Pose& p : MakeFlightPath(o.ResolvedFlight(), scene.hints, k)) cams.push_back({k, p});
  return cams;
}

Vec3d BackProject(const Camera& c, int x, int y, double z) {
  return c.pose.Center() + c.pose.R.transpose() * (c.intrinsics.Unproject(Vec2d(x, y)) * z);
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double ShareAbove(const std::vector<double>& v, double threshold) {
  return static_cast<double>(std::count_if(v.begin(), v.end(), [&](double d) { return d > threshold; })) /
         static_cast<double>(v.size());
}

// For the floor pixels of frame a that frame b sees at the same point (b's
// depth there agrees within 0.5 %), the mean absolute colour difference
// between the two frames; `consistent` counts those pixels.
std::vector<double> FloorColourDifferences(const Scene& scene, const Camera& a, const Camera& b, int floor,
                                           int* consistent) {
  const Renderer renderer(scene);
  RenderOptions plain;
  plain.antialias = false;  // one ray: no footprint averaging over the pixel
  const RenderOutput ra = renderer.Render(a, plain), rb = renderer.Render(b, plain);
  std::vector<double> diffs;
  *consistent = 0;
  const int w = a.intrinsics.width, h = a.intrinsics.height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int f = ra.face.at<std::int32_t>(y, x);
      if (f < 0 || scene.face_material[f] != floor) continue;
      const Vec3d X = BackProject(a, x, y, ra.depth.at(x, y));
      if (!b.InFront(X)) continue;
      const Vec2d p = b.Project(X);
      const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
      if (u < 0 || v < 0 || u >= w || v >= h) continue;
      // The depth of b's pixel centre at the point: its ray meets the floor plane z = 0.
      const Vec3d ray = b.pose.R.transpose() * b.intrinsics.Unproject(Vec2d(u, v));
      const double expected = -b.pose.Center().z() / ray.z();
      const int fb = rb.face.at<std::int32_t>(v, u);
      if (fb < 0 || scene.face_material[fb] != floor) continue;                 // the rug, a table leg
      if (std::abs(rb.depth.at(u, v) - expected) > 0.005 * expected) continue;  // occluded in b
      ++*consistent;
      const cv::Vec3f ca = ra.rgb.at<cv::Vec3f>(y, x), cb = rb.rgb.at<cv::Vec3f>(v, u);
      diffs.push_back((std::abs(ca[0] - cb[0]) + std::abs(ca[1] - cb[1]) + std::abs(ca[2] - cb[2])) / 3.0);
    }
  return diffs;
}

TEST(InteriorScene, GlossyFloorChangesColourWithTheViewWhileItsDepthAgrees) {
  const Scene glossy = BuildInteriorScene(1);
  const int floor = MaterialNamed(glossy, "polished_floor");
  ASSERT_GE(floor, 0);
  ASSERT_GT(glossy.materials[floor].reflectance, 0);
  ASSERT_TRUE(glossy.materials[floor].weak);
  Scene matte = glossy;
  matte.materials[floor].reflectance = 0;
  const auto cams = Walk(glossy, 192, 108);
  int pairs = 0;
  for (const auto& [i, j] : {std::pair{10, 16}, std::pair{40, 47}, std::pair{70, 76}}) {
    SCOPED_TRACE("frames " + std::to_string(i) + ", " + std::to_string(j));
    int consistent_glossy = 0, consistent_matte = 0;
    const auto dg = FloorColourDifferences(glossy, cams[i], cams[j], floor, &consistent_glossy);
    const auto dm = FloorColourDifferences(matte, cams[i], cams[j], floor, &consistent_matte);
    // The depth maps are the geometry's, whatever the optics.
    EXPECT_EQ(consistent_glossy, consistent_matte);
    ASSERT_GT(consistent_glossy, 1000);
    // A Lambertian floor looks the same from both frames (up to texture
    // filtering and rounding to the nearest pixel); the glossy one does not
    // where it mirrors something with structure (furniture, books, door
    // frames), although most of it mirrors plain walls.
    const double matte_changed = ShareAbove(dm, 3.0), glossy_changed = ShareAbove(dg, 3.0);
    EXPECT_LT(Median(dm), 1.0);
    EXPECT_LT(matte_changed, 0.01);
    EXPECT_GT(glossy_changed, 0.05);
    EXPECT_GT(glossy_changed, 5 * matte_changed);
    ++pairs;
  }
  EXPECT_EQ(pairs, 3);
}

TEST(InteriorScene, DepthSeesThroughTheGlassToTheBackRoom) {
  const Scene scene = BuildInteriorScene(1);
  const int glass = MaterialNamed(scene, "glass_pane");
  ASSERT_GE(glass, 0);
  ASSERT_TRUE(scene.materials[glass].transparent());
  const Renderer renderer(scene);
  const auto cams = Walk(scene, 160, 90);
  std::int64_t through = 0;
  for (int f = 0; f < static_cast<int>(cams.size()); f += 3) {
    const RenderOutput out = renderer.Render(cams[f], RenderOptions{false, false});
    for (int y = 0; y < 90; ++y)
      for (int x = 0; x < 160; ++x) {
        if (!out.glass.at<std::uint8_t>(y, x)) continue;
        ++through;
        const int face = out.face.at<std::int32_t>(y, x);
        ASSERT_GE(face, 0);
        EXPECT_FALSE(scene.materials[scene.face_material[face]].transparent());
        // The point lies beyond the pane (y = 6.06: the back half of the reveals or the back room), on its face.
        const Vec3d X = BackProject(cams[f], x, y, out.depth.at(x, y));
        EXPECT_GT(X.y(), 6.06);
        EXPECT_LT(test::DistanceToFace(scene.mesh, face, X), 1e-4);
      }
  }
  EXPECT_GT(through, 500) << "the walk should look through the window";
  // No dense ground-truth point lies on the glass.
  const SurfaceSamples s = SampleSurface(scene, 20000, std::vector<double>(scene.materials.size(), 1.0), scene.roi, 3);
  for (std::int32_t f : s.face) ASSERT_NE(scene.face_material[f], glass);
}

TEST(InteriorScene, ClosedRoomAndTheWalkStaysInsideIt) {
  const Scene scene = BuildInteriorScene(1);
  const Renderer renderer(scene);
  const auto cams = Walk(scene, 64, 36);
  ASSERT_EQ(cams.size(), 100u);
  double longest_step = 0, min_clearance = 1e9;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const Vec3d c = cams[i].pose.Center();
    EXPECT_GT(c.x(), 0.5);
    EXPECT_LT(c.x(), 7.5);
    EXPECT_GT(c.y(), 0.5);
    EXPECT_LT(c.y(), 5.5);
    for (int k = 0; k < 16; ++k) {  // nothing within reach around the camera
      const double a = 2 * 3.14159265358979 * k / 16;
      for (double dz : {-0.6, 0.0})
        min_clearance = std::min(min_clearance,
                                 renderer.Intersect(c, Vec3d(std::cos(a), std::sin(a), dz).normalized()).t);
    }
    if (i > 0) longest_step = std::max(longest_step, (c - cams[i - 1].pose.Center()).norm());
    // Closed: every pixel sees a surface.
    EXPECT_EQ(renderer.Render(cams[i], RenderOptions{false, false}).sky_pixels, 0) << "frame " << i;
  }
  EXPECT_GT(min_clearance, 0.5);
  EXPECT_LT(longest_step, 0.2);  // a walk: about 12 cm between frames
  // Through the doorway from the room's middle: the back room's cabinet or wall.
  const Renderer::Hit door = renderer.Intersect(Vec3d(5.8, 3.0, 1.0), Vec3d(0, 1, 0));
  ASSERT_TRUE(door.hit);
  EXPECT_GT(3.0 + door.t, 7.5);
}

TEST(InteriorScene, RenderingIsIndependentOfTheThreadCount) {
  const Scene scene = BuildInteriorScene(2);
  const Renderer renderer(scene);
  const auto cams = Walk(scene, 96, 54);
  SetThreadCount(1);
  const RenderOutput a = renderer.Render(cams[7], RenderOptions{});
  SetThreadCount(2);
  const RenderOutput b = renderer.Render(cams[7], RenderOptions{});
  SetThreadCount(0);
  EXPECT_EQ(0, std::memcmp(a.rgb.data, b.rgb.data, a.rgb.total() * a.rgb.elemSize()));
  EXPECT_EQ(a.depth.depth(), b.depth.depth());
}

}  // namespace
}  // namespace v2m::synth
