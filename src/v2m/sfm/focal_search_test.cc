#include "v2m/sfm/focal_search.h"

#include "v2m/core/error.h"
#include "v2m/sfm/ba_test_scene.h"

#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

using testing::BaTestScene;
using testing::BaTestSceneOptions;
using testing::MakeBaTestScene;

// Windows of 4 frames sharing 3, each in its own random similarity with
// noise, all with the same wrong focal length (as the sub-reconstructions
// of a guess).
std::vector<Reconstruction> Windows(const BaTestScene& scene, double focal_factor) {
  std::vector<Reconstruction> parts;
  synth::Rng rng(3);
  const int frames = static_cast<int>(scene.truth.poses.size());
  for (int first = 0; first + 3 < frames; ++first) {
    Reconstruction part = testing::SubReconstruction(scene.truth, first, first + 3);
    part.intrinsics.fx = part.intrinsics.fy = focal_factor * scene.truth.intrinsics.fx;
    testing::ApplyTestSimilarity(testing::RandomSimilarity(rng), part);
    testing::Perturb(part, 0.2, 0.01, 0.03, 11 + first);
    parts.push_back(std::move(part));
  }
  return parts;
}

std::vector<std::vector<const Reconstruction*>> Chunks(const std::vector<Reconstruction>& parts, int size) {
  std::vector<std::vector<const Reconstruction*>> chunks;
  for (std::size_t i = 0; i + size <= parts.size(); i += size) {
    chunks.emplace_back();
    for (std::size_t j = i; j < i + size; ++j) chunks.back().push_back(&parts[j]);
  }
  return chunks;
}

BaTestScene Scene() {
  BaTestSceneOptions so;
  so.frames = 30;
  so.camera.distortion.k1 = so.camera.distortion.k2 = 0;
  return MakeBaTestScene(so);
}

HierarchicalSfmOptions Global() {
  HierarchicalSfmOptions o;
  o.constant_intrinsics = {"cx", "cy", "k1", "k2"};
  return o;
}

TEST(FocalSearch, APilotFindsTheFocalLengthFromAGuess30PercentOff) {
  const BaTestScene scene = Scene();
  const std::vector<Reconstruction> parts = Windows(scene, 1.3);
  const double guess = 1.3 * scene.truth.intrinsics.fx;
  FocalSearchOptions o;
  const FocalSearchResult r = SearchInitialFocal(Chunks(parts, o.chunk_runs), guess, Global(), o);
  ASSERT_EQ(r.pilots.size(), 2u);  // 27 windows: 2 chunks of 12
  EXPECT_TRUE(r.changed) << r.note;
  EXPECT_NEAR(r.focal / scene.truth.intrinsics.fx, 1.0, 0.01) << r.note;
  EXPECT_FALSE(r.ToJson()["pilots"].empty());
}

TEST(FocalSearch, KeepsAGuessThatIsRightOrWhenDisabled) {
  const BaTestScene scene = Scene();
  const std::vector<Reconstruction> parts = Windows(scene, 1.0);
  FocalSearchOptions o;
  FocalSearchResult r = SearchInitialFocal(Chunks(parts, o.chunk_runs), scene.truth.intrinsics.fx, Global(), o);
  EXPECT_FALSE(r.changed) << r.note;
  EXPECT_DOUBLE_EQ(r.focal, scene.truth.intrinsics.fx);
  o.enabled = false;
  r = SearchInitialFocal(Chunks(Windows(scene, 1.3), o.chunk_runs), 650, Global(), o);
  EXPECT_FALSE(r.changed);
  EXPECT_TRUE(r.pilots.empty());
  EXPECT_DOUBLE_EQ(r.focal, 650);
}

TEST(FocalSearch, NoChunksKeepTheGuess) {
  const FocalSearchResult r = SearchInitialFocal({}, 700, Global(), FocalSearchOptions{});
  EXPECT_FALSE(r.changed);
  EXPECT_DOUBLE_EQ(r.focal, 700);
}

TEST(FocalSearch, RejectsBadOptions) {
  FocalSearchOptions o;
  o.chunk_runs = 1;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = FocalSearchOptions{};
  o.max_relative_stddev = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
