#include "v2m/dense/world_plane.h"

#include "v2m/core/error.h"
#include "v2m/core/projection.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <random>

namespace v2m::dense {
namespace {

// A camera at `centre` looking along +z (world axes), focal 100 px, principal
// point at the centre of a kW × kH image.
constexpr int kW = 160, kH = 120;
Mat34d Camera(const Vec3d& centre) {
  Mat3d K;
  K << 100, 0, (kW - 1) / 2.0, 0, 100, (kH - 1) / 2.0, 0, 0, 1;
  Mat34d Rt;
  Rt << Mat3d::Identity(), -centre;
  return K * Rt;
}

// Support of a frame's plane: points of the plane of normal n through
// `anchor`, within 1 of it, with Gaussian noise `sigma` along the normal.
PlaneHypothesis Hypothesis(int frame, const Vec3d& n, const Vec3d& anchor, double sigma, std::mt19937& rng) {
  PlaneHypothesis h;
  h.frame = frame;
  h.camera = anchor + 3 * n;  // 3 in front of the plane
  h.depth = 3;
  const Vec3d u = n.unitOrthogonal(), v = n.cross(u);
  std::uniform_real_distribution<double> pos(-1, 1);
  std::normal_distribution<double> noise(0, sigma);
  for (int k = 0; k < 200; ++k) h.points.push_back(anchor + pos(rng) * u + pos(rng) * v + noise(rng) * n);
  return h;
}

double AngleDeg(const Vec3d& a, const Vec3d& b) { return std::acos(std::min(1.0, a.dot(b))) * 180 / M_PI; }

// Two walls seen by 8 frames each (tilted by up to 1° per frame, 5 mm noise)
// and a wrong plane 5° off shared by 3 neighbouring frames: the walls come
// back within 0.2° and 3 mm, facing the cameras; the wrong plane is dropped.
TEST(WorldPlanes, ClusterTheFramesPlanesAndDropThoseFewFramesFound) {
  std::mt19937 rng(3);
  std::vector<PlaneHypothesis> hyp;
  const Vec3d floor_n(0, 0, 1), wall_n(1, 0, 0);
  for (int f = 0; f < 8; ++f) {
    const double tilt = (f % 3 - 1) * 0.5 * M_PI / 180;  // ±0.5° about x, alternating
    const Vec3d n1 = Eigen::AngleAxisd(tilt, Vec3d::UnitX()) * floor_n;
    hyp.push_back(Hypothesis(f, n1, Vec3d(f * 0.5, 1, 0), 0.005, rng));
    const Vec3d n2 = Eigen::AngleAxisd(tilt, Vec3d::UnitZ()) * wall_n;
    hyp.push_back(Hypothesis(f, n2, Vec3d(2, f * 0.5, 1), 0.005, rng));
  }
  const Vec3d wrong_n = Eigen::AngleAxisd(5 * M_PI / 180, Vec3d::UnitY()) * wall_n;
  for (int f = 3; f < 6; ++f) hyp.push_back(Hypothesis(f, wrong_n, Vec3d(1.8, 2, 1), 0.002, rng));

  const std::vector<WorldPlane> planes = ClusterWorldPlanes(hyp, WorldPlaneOptions());
  ASSERT_EQ(planes.size(), 2u);
  int floors = 0, walls = 0;
  for (const WorldPlane& p : planes) {
    EXPECT_EQ(p.frames, 8);
    if (AngleDeg(p.normal, floor_n) < 0.2) {
      ++floors;
      EXPECT_NEAR(p.offset, 0, 0.003);
    }
    if (AngleDeg(p.normal, wall_n) < 0.2) {
      ++walls;
      EXPECT_NEAR(p.offset, 2, 0.003);
    }
  }
  EXPECT_EQ(floors, 1);
  EXPECT_EQ(walls, 1);
  // With min_frames 3 the wrong plane is a plane of its own, not merged.
  WorldPlaneOptions o;
  o.min_frames = 3;
  EXPECT_EQ(ClusterWorldPlanes(hyp, o).size(), 3u);
}

// Back-projected support lies where the camera saw it: at its depth, on its
// pixel's ray.
TEST(WorldPlanes, HypothesisFromSupportBackProjectsThePixels) {
  const Mat34d P = Camera(Vec3d(1, 2, -3));
  const ReferenceView ref(P);
  const std::vector<PixelDepth> support = {{10, 20, 4.f}, {100, 30, 5.f}, {50, 90, 6.f}};
  const PlaneHypothesis h = HypothesisFromSupport(7, P, support);
  ASSERT_EQ(h.points.size(), 3u);
  EXPECT_EQ(h.frame, 7);
  EXPECT_DOUBLE_EQ(h.depth, 5);
  EXPECT_NEAR((h.camera - Vec3d(1, 2, -3)).norm(), 0, 1e-9);
  for (std::size_t k = 0; k < 3; ++k) {
    const Vec3d x = P * h.points[k].homogeneous();
    EXPECT_NEAR(x.x() / x.z(), support[k].x, 1e-6);
    EXPECT_NEAR(x.y() / x.z(), support[k].y, 1e-6);
    EXPECT_NEAR(ref.Depth(h.points[k]), support[k].depth, 1e-6);
  }
  EXPECT_TRUE(HypothesisFromSupport(0, P, {{1, 1, 1.f}}).points.empty());
}

// A frame facing the wall z = 5: the left 100 columns flat grey (the wall,
// its depth right within 0.5 % except a wrong "too near" block at 3.5), the
// rest textured (an object at depth 4 in front of the wall).
struct WallScene {
  cv::Mat image = cv::Mat(kH, kW, CV_8UC3);
  DepthMap depth{kW, kH};
  Mat34d P = Camera(Vec3d::Zero());
  static bool Wrong(int x, int y) { return x >= 20 && x < 60 && y >= 30 && y < 70; }
  WallScene() {
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> grey(20, 235);
    std::uniform_real_distribution<float> noise(-0.005f, 0.005f);
    depth.confidence().assign(static_cast<std::size_t>(kW) * kH, 0.4f);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const bool wall = x < 100;
        const int g = wall ? 128 : grey(rng);
        image.at<cv::Vec3b>(y, x) = cv::Vec3b(g, g, g);
        depth.at(x, y) = wall ? (Wrong(x, y) ? 3.5f : 5.f * (1 + noise(rng))) : 4.f;
      }
  }
};

WorldPlane Wall() {
  WorldPlane p;
  p.normal = Vec3d(0, 0, -1), p.offset = -5, p.frames = 10;  // z = 5, facing the camera at the origin
  return p;
}

TEST(WorldPlanes, AFlatSegmentTakesItsWorldPlaneAndTexturedObjectsKeepTheirDepth) {
  WallScene s;
  std::vector<std::uint8_t> filled(static_cast<std::size_t>(kW) * kH, 0);
  const WorldFillStats st = ApplyWorldPlanes(s.image, s.P, {Wall()}, s.depth, WorldPlaneOptions(), PlaneFillOptions(),
                                             &filled);
  long long wrong = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      if (x >= 106) {  // textured, beyond the contrast window (11) of the edge
        EXPECT_EQ(s.depth.at(x, y), 4.f) << x << "," << y;
        EXPECT_EQ(filled[i], 0);
      } else if (x < 94) {
        EXPECT_NEAR(s.depth.at(x, y), 5.f, 1e-4) << x << "," << y;
        EXPECT_EQ(filled[i], 1);
        if (WallScene::Wrong(x, y)) {
          EXPECT_NEAR(s.depth.confidence_at(x, y), 0.5f * 0.4f, 1e-5);
          ++wrong;
        }
      }
    }
  EXPECT_EQ(st.replaced, wrong);
  EXPECT_GE(st.snapped, 94LL * kH - wrong);
  EXPECT_GE(st.assigned_segments, 1);
}

// One plain segment across a corner: the wall z = 5 left of the image's
// centre column, the wall X + z = 5 right of it. The left wall's depths are
// right, the right wall's only on 10 columns next to the corner, wrong (3)
// beyond: every pixel ends on the wall of the nearest agreeing depths, not
// on the segment's best plane extended past the corner.
TEST(WorldPlanes, ASegmentAcrossACornerTakesTheWallOfItsNearestSupport) {
  const Mat34d P = Camera(Vec3d::Zero());
  const cv::Mat image(kH, kW, CV_8UC3, cv::Scalar(128, 128, 128));
  const auto right_wall = [](int x) { return 5 / (1 + (x - (kW - 1) / 2.0) / 100); };
  DepthMap depth(kW, kH);
  depth.confidence().assign(static_cast<std::size_t>(kW) * kH, 0.4f);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) depth.at(x, y) = x < 80 ? 5.f : x < 90 ? static_cast<float>(right_wall(x)) : 3.f;
  WorldPlane b;
  b.normal = -Vec3d(1, 0, 1).normalized(), b.offset = -5 / std::sqrt(2.0), b.frames = 10;
  ApplyWorldPlanes(image, P, {Wall(), b}, depth, WorldPlaneOptions(), PlaneFillOptions());
  // Next to the corner both walls agree within the tolerance (2 %): either.
  for (int y = 0; y < kH; y += 7)
    for (int x = 0; x < kW; ++x) {
      const double truth = x < 80 ? 5.0 : right_wall(x);
      EXPECT_NEAR(depth.at(x, y), truth, (x >= 78 && x < 84 ? 0.02 : 1e-4) * truth) << x << "," << y;
    }
}

// A plane the camera sees from behind, or one that explains too little of
// the segment, changes nothing.
TEST(WorldPlanes, BackFacingOrUnsupportedPlanesAreNotUsed) {
  WorldPlane behind = Wall();
  behind.normal = -behind.normal, behind.offset = -behind.offset;
  WorldPlane elsewhere = Wall();
  elsewhere.offset = -7;  // z = 7: no depth within 2 %
  for (const WorldPlane& p : {behind, elsewhere}) {
    WallScene s;
    const DepthMap before = s.depth;
    const WorldFillStats st = ApplyWorldPlanes(s.image, s.P, {p}, s.depth, WorldPlaneOptions(), PlaneFillOptions());
    EXPECT_EQ(st.assigned_segments, 0);
    EXPECT_EQ(s.depth.depth(), before.depth());
  }
}

TEST(WorldPlanes, WithoutFillHolesPixelsWithoutDepthStayEmpty) {
  WallScene s;
  for (int y = 80; y < 100; ++y)
    for (int x = 10; x < 30; ++x) s.depth.at(x, y) = 0;
  PlaneFillOptions seg;
  seg.fill_holes = false;
  ApplyWorldPlanes(s.image, s.P, {Wall()}, s.depth, WorldPlaneOptions(), seg);
  EXPECT_EQ(s.depth.at(20, 90), 0.f);
  EXPECT_NEAR(s.depth.at(40, 50), 5.f, 1e-4);  // the wrong block is still corrected
}

TEST(WorldPlanes, RejectBadInput) {
  WallScene s;
  EXPECT_THROW(ApplyWorldPlanes(cv::Mat(10, 10, CV_8UC3), s.P, {Wall()}, s.depth, WorldPlaneOptions(),
                                PlaneFillOptions()),
               InvalidArgument);
  std::vector<std::uint8_t> small(5);
  EXPECT_THROW(ApplyWorldPlanes(s.image, s.P, {Wall()}, s.depth, WorldPlaneOptions(), PlaneFillOptions(), &small),
               InvalidArgument);
  WorldPlaneOptions o;
  o.max_angle_deg = 0;
  EXPECT_THROW(ClusterWorldPlanes({}, o), InvalidArgument);
  o = WorldPlaneOptions();
  o.min_share = 1.5;
  EXPECT_THROW(o.Check(), InvalidArgument);
  EXPECT_TRUE(ClusterWorldPlanes({}, WorldPlaneOptions()).empty());
}

}  // namespace
}  // namespace v2m::dense
