#include "v2m/sfm/track_reacquisition.h"

#include "v2m/core/error.h"
#include "v2m/core/types.h"
#include "v2m/sfm/test_images.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace v2m::sfm {
namespace {

using testing::NoiseTexture;

// Two pinhole views (f = 300, 320 × 240) of random points in front of both;
// the second camera is translated and rotated.
struct TwoViews {
  std::vector<cv::Point2f> a, b;
  Mat3d F;  // exact: x_b^T F x_a = 0
};

TwoViews MakeTwoViews(int n, std::uint64_t seed) {
  cv::RNG rng(seed);
  Mat3d K;
  K << 300, 0, 160, 0, 300, 120, 0, 0, 1;
  const Mat3d R = Eigen::AngleAxisd(0.1, Vec3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  const Vec3d t(-1, 0.2, 0.1);
  TwoViews v;
  for (int i = 0; i < n; ++i) {
    const Vec3d X(rng.uniform(-4.0, 4.0), rng.uniform(-3.0, 3.0), rng.uniform(6.0, 14.0));
    const Vec3d pa = K * X, pb = K * (R * X + t);
    v.a.emplace_back(pa.x() / pa.z(), pa.y() / pa.z());
    v.b.emplace_back(pb.x() / pb.z(), pb.y() / pb.z());
  }
  Mat3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  v.F = K.inverse().transpose() * tx * R * K.inverse();
  return v;
}

double EpipolarDistance(const Mat3d& F, const cv::Point2f& a, const cv::Point2f& b) {
  const Vec3d xa(a.x, a.y, 1), xb(b.x, b.y, 1);
  const Vec3d l = F * xa;
  return std::abs(xb.dot(l)) / std::hypot(l.x(), l.y());
}

TEST(EpipolarInliers, SeparatesOutliersFromAFundamentalMatrix) {
  TwoViews v = MakeTwoViews(200, 3);
  cv::RNG rng(9);
  std::vector<bool> is_outlier(v.a.size(), false);
  for (std::size_t i = 0; i < v.a.size(); i += 3) {  // a third replaced by random points
    v.b[i] = cv::Point2f(rng.uniform(0.f, 320.f), rng.uniform(0.f, 240.f));
    is_outlier[i] = true;
  }
  for (std::size_t i = 1; i < v.a.size(); i += 3)  // 0.3 px noise on the rest
    v.b[i] += cv::Point2f(rng.gaussian(0.3), rng.gaussian(0.3));
  const std::vector<bool> inlier = EpipolarInliers(v.a, v.b, 1.5, 1);
  int far_accepted = 0, far = 0;
  for (std::size_t i = 0; i < v.a.size(); ++i) {
    const double d = EpipolarDistance(v.F, v.a[i], v.b[i]);
    if (!is_outlier[i]) {
      EXPECT_TRUE(inlier[i]) << i;
    }
    if (d > 4) {
      ++far;
      far_accepted += inlier[i];
    }
  }
  // A random point that lands near its epipolar line is consistent by
  // chance; of those clearly off (> 4 px, ~60) at most 2 slip through
  // (measured: 1, where the refit F is 4 px off the exact one).
  EXPECT_GT(far, 50);
  EXPECT_LE(far_accepted, 2);
  EXPECT_EQ(inlier, EpipolarInliers(v.a, v.b, 1.5, 1));  // deterministic
  const std::vector<bool> seven =
      EpipolarInliers({v.a.begin(), v.a.begin() + 7}, {v.b.begin(), v.b.begin() + 7}, 1.5, 1);
  EXPECT_EQ(std::count(seven.begin(), seven.end(), true), 0);
}

TEST(MatchDescriptors, FindsTheSamePointsInAShiftedImage) {
  const cv::Mat canvas = NoiseTexture(300, 240, 4);
  const cv::Mat a = canvas(cv::Rect(0, 0, 240, 200)).clone(), b = canvas(cv::Rect(20, 10, 240, 200)).clone();
  std::vector<cv::Point2f> pa, pb;
  for (int y = 40; y < 160; y += 15)
    for (int x = 50; x < 190; x += 15) {
      pa.emplace_back(static_cast<float>(x), static_cast<float>(y));
      pb.emplace_back(static_cast<float>(x - 20), static_cast<float>(y - 10));
    }
  std::reverse(pb.begin(), pb.end());  // the match must be found, not the order
  std::vector<int> ia, ib;
  const cv::Mat da = DescribePoints(a, pa, &ia), db = DescribePoints(b, pb, &ib);
  ASSERT_GT(da.rows, 20);
  const std::vector<DescriptorMatch> m = MatchDescriptors(da, db, ReacquisitionOptions{});
  ASSERT_GT(m.size(), 0.8 * da.rows);
  for (const DescriptorMatch& x : m) {
    const cv::Point2f expected = pa[ia[x.query]] - cv::Point2f(20, 10);
    EXPECT_EQ(pb[ib[x.train]], expected);
  }
}

TEST(MatchDescriptors, RatioTestRejectsAmbiguousMatches) {
  const cv::Mat image = NoiseTexture(200, 200, 8);
  std::vector<int> rows;
  const cv::Mat d = DescribePoints(image, {cv::Point2f(60, 60), cv::Point2f(120, 120)}, &rows);
  ASSERT_EQ(d.rows, 2);
  cv::Mat twice;
  cv::vconcat(d.row(0), d.row(0), twice);  // two identical candidates: ambiguous
  EXPECT_TRUE(MatchDescriptors(d.row(0), twice, ReacquisitionOptions{}).empty());
  EXPECT_EQ(MatchDescriptors(d.row(0), d, ReacquisitionOptions{}).size(), 1u);
  // Points too close to the border get no descriptor.
  EXPECT_EQ(DescribePoints(image, {cv::Point2f(3, 3)}, &rows).rows, 0);
}

TEST(ReacquisitionOptions, CheckNamesTheField) {
  ReacquisitionOptions o;
  o.max_gap_frames = 0;
  try {
    o.Check();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("ReacquisitionOptions.max_gap_frames"), std::string::npos);
  }
}

}  // namespace
}  // namespace v2m::sfm
