#include "v2m/pipeline/undistortion.h"

#include "v2m/core/error.h"
#include "v2m/io/colmap.h"
#include "v2m/io/image_io.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace v2m::pipeline {
namespace {

namespace fs = std::filesystem;

Intrinsics Lens(double k1, double k2) {
  Intrinsics k;
  k.width = 320, k.height = 240;
  k.fx = k.fy = 280, k.cx = 159.5, k.cy = 119.5;
  k.distortion.k1 = k1, k.distortion.k2 = k2;
  return k;
}

// A smooth pattern on the plane z = 1 of the camera (normalised coordinates),
// so that any camera's image of it is known exactly.
double Pattern(double x, double y) { return 128 + 60 * std::sin(9 * x) * std::cos(7 * y) + 40 * std::sin(23 * x + 5 * y); }

// The image of the pattern through `k`: each pixel's ray, found without the
// code under test (core's Unproject inverts the distortion by Newton).
cv::Mat ImageOf(const Intrinsics& k) {
  cv::Mat image(k.height, k.width, CV_32FC1);
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) {
      const Vec3d ray = k.Unproject({x, y});
      image.at<float>(y, x) = static_cast<float>(Pattern(ray.x(), ray.y()));
    }
  return image;
}

TEST(Undistortion, TheShiftAtTheCornerIsTheRadialTerm) {
  EXPECT_EQ(MaxDistortionShift(Lens(0, 0)), 0);
  const Intrinsics k = Lens(0.1, -0.02);
  // The corner pixel (0, 0): radius r in normalised coordinates, moved by f·r·(k1 r² + k2 r⁴).
  const double r = std::hypot(159.5, 119.5) / 280, r2 = r * r;
  const double corner = 280 * r * std::abs(0.1 * r2 - 0.02 * r2 * r2);
  EXPECT_NEAR(MaxDistortionShift(k), corner, 1e-6 * corner);
}

TEST(Undistortion, ThePinholeViewFitsTheFrameTightly) {
  for (const double k1 : {-0.2, 0.15}) {
    const Intrinsics lens = Lens(k1, 0.01);
    const Undistortion u = MakeUndistortion(lens, "test");
    EXPECT_TRUE(u.pinhole.distortion.IsZero());
    EXPECT_EQ(u.pinhole.cx, lens.cx);
    // Barrel distortion (k1 < 0) pulls the pinhole border inwards, so a wider
    // pinhole view (a shorter focal length) still fits; pincushion the reverse.
    if (k1 < 0) {
      EXPECT_LT(u.pinhole.fx, lens.fx);
    } else {
      EXPECT_GT(u.pinhole.fx, lens.fx);
    }
    double min_margin = 1e9;
    for (int y = 0; y < lens.height; ++y)
      for (int x = 0; x < lens.width; ++x) {
        const double sx = u.map_x.at<float>(y, x), sy = u.map_y.at<float>(y, x);
        ASSERT_TRUE(sx >= -1e-3 && sy >= -1e-3 && sx <= lens.width - 1 + 1e-3 && sy <= lens.height - 1 + 1e-3)
            << k1 << " at " << x << "," << y << " samples " << sx << "," << sy;
        min_margin = std::min({min_margin, sx, sy, lens.width - 1 - sx, lens.height - 1 - sy});
      }
    EXPECT_LT(min_margin, 0.05) << k1 << ": the view could be wider";
  }
}

TEST(Undistortion, TheUndistortedImageIsThePinholeImage) {
  const Intrinsics lens = Lens(-0.18, 0.02);
  const Undistortion u = MakeUndistortion(lens, "test");
  cv::Mat undistorted;
  cv::remap(ImageOf(lens), undistorted, u.map_x, u.map_y, cv::INTER_CUBIC, cv::BORDER_REPLICATE);
  const cv::Mat truth = ImageOf(u.pinhole);
  const cv::Rect inner(4, 4, lens.width - 8, lens.height - 8);  // cubic interpolation needs its neighbours
  EXPECT_LT(cv::norm(undistorted(inner), truth(inner), cv::NORM_INF), 2.0);
  EXPECT_LT(cv::norm(undistorted(inner), truth(inner), cv::NORM_L1) / inner.area(), 0.2);
}

TEST(Undistortion, AFoldingLensIsRefused) {
  // At the narrowest view tried (focal × 4, radius 0.18) 1 + k1 r² < 0: the image folds over.
  EXPECT_THROW(MakeUndistortion(Lens(-80, 0), "camera 1"), GeometryError);
}

// A model of two images of four points, with its frames on disk.
struct ModelOnDisk {
  testing::ScratchDir dir;
  SparseModel model;
  fs::path sparse() const { return dir.path() / "sparse"; }
  fs::path frames() const { return dir.path() / "frames"; }
};

void Write(ModelOnDisk& m, const Intrinsics& lens) {
  SparseCamera camera{1, CameraModel::kOpenCV, lens};
  m.model.cameras[1] = camera;
  const Vec3d points[] = {{-1, -0.7, 5}, {1.2, 0.8, 6}, {0.3, -0.2, 4}, {-0.9, 0.6, 7}};
  for (std::uint32_t i = 1; i <= 2; ++i) {
    SparseImage image;
    image.id = i, image.camera_id = 1, image.name = "frame_000" + std::to_string(i) + ".png";
    image.set_pose(Pose{Mat3d::Identity(), Vec3d(0.2 * i, 0, 0)});
    for (std::uint64_t p = 0; p < 4; ++p) {
      image.points2d.push_back(Camera{lens, image.pose()}.Project(points[p]));
      image.point3d_ids.push_back(p + 1);
    }
    m.model.images[i] = image;
  }
  for (std::uint64_t p = 0; p < 4; ++p) {
    SparsePoint point;
    point.id = p + 1, point.xyz = points[p], point.track = {{1, static_cast<std::uint32_t>(p)}, {2, static_cast<std::uint32_t>(p)}};
    m.model.points[p + 1] = point;
  }
  io::WriteColmapModel(m.model, m.sparse(), io::ColmapFormat::kText);
  fs::create_directories(m.frames());
  cv::Mat grey;
  ImageOf(lens).convertTo(grey, CV_8UC1);
  for (const auto& [id, image] : m.model.images) io::WriteImage(m.frames() / image.name, grey);
}

TEST(Undistortion, TheSparseModelBecomesPinholeAndItsPointsStayOnTheirProjections) {
  ModelOnDisk m;
  Write(m, Lens(-0.15, 0.03));
  ASSERT_TRUE(UndistortSparseModel(m.sparse(), m.frames()));
  const SparseModel pinhole = io::ReadColmapModel(m.sparse());
  ASSERT_EQ(pinhole.cameras.size(), 1u);
  EXPECT_TRUE(pinhole.cameras.at(1).intrinsics.distortion.IsZero());
  for (const auto& [id, image] : pinhole.images) {
    const Camera camera = pinhole.CameraOf(id);
    for (std::size_t i = 0; i < image.points2d.size(); ++i)
      EXPECT_LT((camera.Project(pinhole.points.at(image.point3d_ids[i]).xyz) - image.points2d[i]).norm(), 1e-6);
    EXPECT_TRUE(fs::exists(m.sparse() / kUndistortedImagesFolder / image.name)) << image.name;
  }
  // The model as it was is kept, and later stages read the undistorted frames.
  EXPECT_EQ(io::ReadColmapModel(m.sparse() / "distorted").cameras.at(1).intrinsics.distortion.k1, -0.15);
  EXPECT_EQ(KeyframeImages(m.sparse(), m.frames()), m.sparse() / kUndistortedImagesFolder);
}

TEST(Undistortion, ASmallDistortionLeavesTheModelAlone) {
  ModelOnDisk m;
  Write(m, Lens(1e-7, 0));  // well under 0.1 px at the corner
  EXPECT_FALSE(UndistortSparseModel(m.sparse(), m.frames()));
  EXPECT_FALSE(fs::exists(m.sparse() / kUndistortedImagesFolder));
  EXPECT_EQ(KeyframeImages(m.sparse(), m.frames()), m.frames());
}

TEST(Undistortion, AMissingKeyframeIsNamed) {
  ModelOnDisk m;
  Write(m, Lens(-0.15, 0));
  fs::remove(m.frames() / "frame_0002.png");
  try {
    UndistortSparseModel(m.sparse(), m.frames());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_0002.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace v2m::pipeline
