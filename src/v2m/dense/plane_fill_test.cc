#include "v2m/dense/plane_fill.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <functional>
#include <random>

namespace v2m::dense {
namespace {

constexpr int kW = 160, kH = 120;
// The textureless patch: uniform grey inside [x0, x1) × [y0, y1), random
// texture around it.
constexpr int kX0 = 40, kX1 = 120, kY0 = 30, kY1 = 90;

bool InPatch(int x, int y) { return x >= kX0 && x < kX1 && y >= kY0 && y < kY1; }

cv::Mat PatchImage() {
  cv::Mat img(kH, kW, CV_8UC3);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> grey(20, 235);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const int g = InPatch(x, y) ? 128 : grey(rng);
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(g, g, g);
    }
  return img;
}

struct Scene {
  cv::Mat image = PatchImage();
  DepthMap depth{kW, kH};
  std::vector<std::uint8_t> confirmations = std::vector<std::uint8_t>(kW * kH, 0);
};

// True inverse depth `inv` on the texture (confirmed by 2 neighbours); inside
// the patch wrong depths (uniform in [1, 5]) that nobody confirms.
Scene MakeScene(const std::function<double(int, int)>& inv) {
  Scene s;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> wrong(1.f, 5.f);
  s.depth.confidence().assign(kW * kH, 0.5f);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      if (InPatch(x, y)) {
        s.depth.depth()[i] = wrong(rng);
        s.depth.confidence()[i] = 0.05f;
      } else {
        s.depth.depth()[i] = static_cast<float>(1.0 / inv(x, y));
        s.confirmations[i] = 2;
      }
    }
  return s;
}

double PlaneInv(int x, int y) { return 0.3 + 0.001 * x + 0.0005 * y; }  // depths 1.9 … 3.3

TEST(PlaneFill, RecoversAnAnalyticPlaneOnATexturelessPatchFromItsEdges) {
  Scene s = MakeScene(PlaneInv);
  std::vector<std::uint8_t> filled;
  const PlaneFillStats st = FillPlanes(s.image, s.confirmations, s.depth, PlaneFillOptions(), &filled);
  int inside = 0, exact = 0;
  for (int y = kY0; y < kY1; ++y)
    for (int x = kX0; x < kX1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      ++inside;
      const double truth = 1.0 / PlaneInv(x, y);
      exact += std::abs(s.depth.depth()[i] - truth) <= 1e-4 * truth && filled[i] == 1;
      // A fill is an interpolation: its confidence is below the edges' (0.5).
      EXPECT_LT(s.depth.confidence()[i], 0.5f);
    }
  EXPECT_EQ(exact, inside);
  EXPECT_GE(st.filled, inside);
  EXPECT_GE(st.planar_segments, 1);
}

// The support it reports for the world planes: inliers of the plane it
// found (their depths on it), inside the image, at most the samples asked.
TEST(PlaneFill, ReportsEachPlanesSupportOnThePlane) {
  Scene s = MakeScene(PlaneInv);
  std::vector<std::vector<PixelDepth>> support;
  const PlaneFillStats st = FillPlanes(s.image, s.confirmations, s.depth, PlaneFillOptions(), nullptr, &support, 50);
  ASSERT_EQ(static_cast<long long>(support.size()), st.planes);
  ASSERT_GE(support.size(), 1u);
  for (const auto& plane : support) {
    EXPECT_GE(plane.size(), 3u);
    EXPECT_LE(plane.size(), 50u);
    for (const PixelDepth& p : plane) {
      ASSERT_TRUE(p.x >= 0 && p.x < kW && p.y >= 0 && p.y < kH);
      EXPECT_FALSE(InPatch(p.x, p.y));  // only confirmed depths are support
      EXPECT_NEAR(p.depth, 1.0 / PlaneInv(p.x, p.y), 1e-4 / PlaneInv(p.x, p.y));
    }
  }
  EXPECT_THROW(FillPlanes(s.image, s.confirmations, s.depth, PlaneFillOptions(), nullptr, &support, 0),
               InvalidArgument);
}

// Without fill_holes the fill only corrects depths: the patch's pixels with
// no depth stay empty, those with a wrong one take the plane; with it (the
// default) both take the plane.
TEST(PlaneFill, WithoutFillHolesPixelsWithoutDepthStayEmpty) {
  for (const bool fill_holes : {false, true}) {
    Scene s = MakeScene(PlaneInv);
    const auto hole = [](int x, int y) { return InPatch(x, y) && x < (kX0 + kX1) / 2; };
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        if (hole(x, y)) s.depth.depth()[static_cast<std::size_t>(y) * kW + x] = 0;
    PlaneFillOptions o;
    o.fill_holes = fill_holes;
    FillPlanes(s.image, s.confirmations, s.depth, o);
    int holes = 0, empty = 0, wrong = 0, corrected = 0;
    for (int y = kY0; y < kY1; ++y)
      for (int x = kX0; x < kX1; ++x) {
        const float d = s.depth.depth()[static_cast<std::size_t>(y) * kW + x];
        const double truth = 1.0 / PlaneInv(x, y);
        if (hole(x, y)) {
          ++holes;
          empty += d == 0;
        } else {
          ++wrong;
        }
        corrected += std::abs(d - truth) <= 1e-4 * truth;
      }
    EXPECT_EQ(empty, fill_holes ? 0 : holes) << fill_holes;
    EXPECT_EQ(corrected, fill_holes ? holes + wrong : wrong) << fill_holes;
  }
}

TEST(PlaneFill, ConfirmedStructureOffThePlaneKeepsItsDepth) {
  Scene s = MakeScene(PlaneInv);
  // A small confirmed object in front of the plane, inside the patch.
  for (int y = 50; y < 55; ++y)
    for (int x = 60; x < 65; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      s.depth.depth()[i] = 1.0f;
      s.confirmations[i] = 3;
    }
  PlaneFillOptions o;
  o.keep_off_plane = true;
  FillPlanes(s.image, s.confirmations, s.depth, o);
  for (int y = 50; y < 55; ++y)
    for (int x = 60; x < 65; ++x) EXPECT_EQ(s.depth.at(x, y), 1.0f) << x << "," << y;
  const double truth = 1.0 / PlaneInv(100, 80);
  EXPECT_NEAR(s.depth.at(100, 80), truth, 1e-4 * truth);
}

TEST(PlaneFill, LeavesANonPlanarRegionAlone) {
  // A strongly curved surface (inverse depth 0.3 … 0.9 over the frame): no
  // plane explains half of the patch's rim within 1 %.
  const auto bowl = [](int x, int y) { return 0.3 + 0.0002 * ((x - 80.0) * (x - 80.0) + (y - 60.0) * (y - 60.0)); };
  Scene s = MakeScene(bowl);
  const std::vector<float> before = s.depth.depth();
  std::vector<std::uint8_t> filled;
  FillPlanes(s.image, s.confirmations, s.depth, PlaneFillOptions(), &filled);
  for (int y = kY0; y < kY1; ++y)
    for (int x = kX0; x < kX1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      ASSERT_EQ(s.depth.depth()[i], before[i]) << x << "," << y;
      ASSERT_EQ(filled[i], 0);
    }
}

TEST(PlaneFill, IndependentOfTheThreadCount) {
  const auto run = [](int threads) {
    SetThreadCount(threads);
    cv::setNumThreads(threads);
    Scene s = MakeScene(PlaneInv);
    // Noise on the texture's depths, so the RANSAC's choices matter.
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.f, 0.003f);
    for (float& d : s.depth.depth()) d *= 1 + noise(rng);
    FillPlanes(s.image, s.confirmations, s.depth, PlaneFillOptions());
    return s.depth;
  };
  const DepthMap one = run(1), two = run(2), four = run(4);
  SetThreadCount(0);
  cv::setNumThreads(-1);
  EXPECT_EQ(one.depth(), two.depth());
  EXPECT_EQ(one.depth(), four.depth());
  EXPECT_EQ(one.confidence(), four.confidence());
}

TEST(PlaneFill, RejectsBadInput) {
  Scene s = MakeScene(PlaneInv);
  EXPECT_THROW(FillPlanes(cv::Mat(10, 10, CV_8UC3), s.confirmations, s.depth, PlaneFillOptions()), InvalidArgument);
  EXPECT_THROW(FillPlanes(s.image, std::vector<std::uint8_t>(5), s.depth, PlaneFillOptions()), InvalidArgument);
  PlaneFillOptions o;
  o.min_share = 0;
  EXPECT_THROW(FillPlanes(s.image, s.confirmations, s.depth, o), InvalidArgument);
  o = PlaneFillOptions();
  o.min_inliers = 2;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace v2m::dense
