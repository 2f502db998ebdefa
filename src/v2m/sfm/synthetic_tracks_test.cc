#include "v2m/sfm/synthetic_tracks.h"

#include "v2m/core/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2m::sfm {
namespace {

// One urban scene and a 20-frame orbit for every test (building the scene's
// textures takes seconds).
struct Lab {
  synth::Scene scene = synth::BuildUrbanScene(1);
  synth::Renderer renderer{scene};
  Intrinsics intrinsics = synth::MakeIntrinsics(640, 480, 60);
  std::vector<Pose> poses;
  Lab() {
    synth::FlightOptions f;
    f.frames = 20;
    poses = synth::MakeFlightPath(f, scene.hints, intrinsics);
  }
};
const Lab& TheLab() {
  static const Lab lab;
  return lab;
}

SyntheticTracks Make(const SyntheticTrackOptions& o, std::uint64_t seed, const Intrinsics* camera = nullptr) {
  const Lab& lab = TheLab();
  return MakeSyntheticTracks(lab.scene, lab.renderer, lab.poses, camera ? *camera : lab.intrinsics, o, seed);
}

TEST(SyntheticTracks, ObservationsAreNoisyProjectionsOfVisiblePoints) {
  SyntheticTrackOptions o;
  o.noise_px = 0.5;
  const SyntheticTracks st = Make(o, 1);
  const Lab& lab = TheLab();
  ASSERT_GT(st.tracks.tracks.size(), 1000u);
  ASSERT_EQ(st.points.size(), st.tracks.tracks.size());
  double sum2 = 0;
  std::int64_t n = 0, checked = 0;
  for (std::size_t t = 0; t < st.tracks.tracks.size(); ++t) {
    const auto& obs = st.tracks.tracks[t].observations;
    ASSERT_GE(obs.size(), 2u);
    for (std::size_t k = 0; k < obs.size(); ++k) {
      if (k > 0) {
        EXPECT_EQ(obs[k].frame, obs[k - 1].frame + 1);  // KLT: consecutive frames
      }
      EXPECT_TRUE(st.intrinsics.InImage(obs[k].pixel));
      if (st.outlier[t] && static_cast<int>(k) >= st.jump[t]) continue;
      const Camera cam{st.intrinsics, st.poses[obs[k].frame]};
      sum2 += (obs[k].pixel - cam.Project(st.points[t])).squaredNorm();
      ++n;
      // Visibility by an independent ray cast, for a sample.
      if (t % 50 == 0) {
        EXPECT_TRUE(cam.InFront(st.points[t]));
        EXPECT_TRUE(lab.renderer.Visible(cam.pose.Center(), st.points[t]));
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 50);
  // E|noise|² = 2σ² per observation.
  EXPECT_NEAR(std::sqrt(sum2 / n / 2), 0.5, 0.03);
}

TEST(SyntheticTracks, TrackLengthsCoverageAndOutliers) {
  SyntheticTrackOptions o;
  o.outlier_fraction = 0.1;
  const SyntheticTracks st = Make(o, 2);
  std::vector<int> per_frame(st.poses.size(), 0);
  double length = 0;
  int outliers = 0;
  for (std::size_t t = 0; t < st.tracks.tracks.size(); ++t) {
    const auto& obs = st.tracks.tracks[t].observations;
    length += static_cast<double>(obs.size());
    for (const Observation& ob : obs) ++per_frame[ob.frame];
    if (!st.outlier[t]) continue;
    ++outliers;
    // After the jump the observations are ≥ 4 px off the point's projection.
    for (std::size_t k = st.jump[t]; k < obs.size(); ++k) {
      const Camera cam{st.intrinsics, st.poses[obs[k].frame]};
      EXPECT_GT((obs[k].pixel - cam.Project(st.points[t])).norm(), 4 - 5 * o.noise_px);
    }
  }
  const double tracks = static_cast<double>(st.tracks.tracks.size());
  EXPECT_NEAR(outliers / tracks, 0.1, 0.03);
  EXPECT_GT(length / tracks, 3);   // loss 8 % per frame, cut by the field of view
  EXPECT_LT(length / tracks, 13);
  for (int c : per_frame) EXPECT_GT(c, 200);
}

TEST(SyntheticTracks, NoiseFreeWithDistortionIsExact) {
  SyntheticTrackOptions o;
  o.noise_px = 0;
  o.outlier_fraction = 0;
  Intrinsics k = TheLab().intrinsics;
  k.distortion.k1 = -0.1;
  k.distortion.k2 = 0.02;
  const SyntheticTracks st = Make(o, 3, &k);
  EXPECT_EQ(st.intrinsics.distortion.k1, -0.1);
  for (std::size_t t = 0; t < st.tracks.tracks.size(); t += 7)
    for (const Observation& ob : st.tracks.tracks[t].observations) {
      const Vec3d pc = st.poses[ob.frame].Transform(st.points[t]);
      EXPECT_LT((ob.pixel - k.Project(pc)).norm(), 1e-9);
      // The distortion moved the pixel away from the pinhole projection.
      if (std::abs(pc.x() / pc.z()) > 0.4) {
        EXPECT_GT((ob.pixel - TheLab().intrinsics.Project(pc)).norm(), 1);
      }
    }
}

TEST(SyntheticTracks, DeterministicForASeed) {
  const SyntheticTrackOptions o;
  const SyntheticTracks a = Make(o, 4), b = Make(o, 4), c = Make(o, 5);
  ASSERT_EQ(a.tracks.tracks.size(), b.tracks.tracks.size());
  for (std::size_t t = 0; t < a.tracks.tracks.size(); ++t) {
    ASSERT_EQ(a.tracks.tracks[t].observations.size(), b.tracks.tracks[t].observations.size());
    for (std::size_t k = 0; k < a.tracks.tracks[t].observations.size(); ++k)
      EXPECT_EQ(a.tracks.tracks[t].observations[k].pixel, b.tracks.tracks[t].observations[k].pixel);
  }
  EXPECT_NE(a.points.front(), c.points.front());
}

TEST(SyntheticTracks, BadOptionsThrow) {
  SyntheticTrackOptions o;
  o.outlier_fraction = 1.5;
  EXPECT_THROW(Make(o, 1), InvalidArgument);
  o = SyntheticTrackOptions();
  o.redetect_probability = 0;
  EXPECT_THROW(Make(o, 1), InvalidArgument);
  o = SyntheticTrackOptions();
  EXPECT_THROW(MakeSyntheticTracks(TheLab().scene, TheLab().renderer, {Pose{}}, TheLab().intrinsics, o, 1),
               InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
