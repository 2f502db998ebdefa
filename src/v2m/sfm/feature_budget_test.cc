#include "v2m/sfm/feature_budget.h"

#include "v2m/core/error.h"
#include "v2m/sfm/ba_test_scene.h"

#include <gtest/gtest.h>

namespace v2m::sfm {
namespace {

std::vector<int> AllIds(const Reconstruction& rec) {
  std::vector<int> ids;
  for (const auto& [id, p] : rec.points) ids.push_back(id);
  return ids;
}

Reconstruction DenseScene() {
  testing::BaTestSceneOptions o;
  o.frames = 25;
  o.points_per_m2 = 4;
  return testing::MakeBaTestScene(o).truth;
}

TEST(FeatureBudget, NeverStarvesAnImageAndCannotDropMore) {
  const Reconstruction rec = DenseScene();
  const std::map<int, int> before = ObservationsPerFrame(rec, AllIds(rec));
  for (int n0 : {100, 500, 1000}) {
    const std::vector<int> kept = SelectPointsWithinBudget(rec, {n0, 3});
    const std::map<int, int> after = ObservationsPerFrame(rec, kept);
    int over = 0, largest = 0;
    for (const auto& [frame, count] : before) {
      ASSERT_TRUE(after.count(frame)) << "frame " << frame << " lost every point";
      EXPECT_GE(after.at(frame), std::min(n0, count)) << "frame " << frame << " n0 " << n0;
      if (after.at(frame) > n0) ++over;
      largest = std::max(largest, after.at(frame));
    }
    // Maximal: every kept point is seen by an image at or below the budget,
    // so removing it would take that image below n0. (Hence all images are
    // within the budget whenever the budget can be met without starving one.)
    for (int id : kept) {
      bool pinned = false;
      for (const Observation& o : rec.points.at(id).observations) pinned |= after.at(o.frame) <= n0;
      EXPECT_TRUE(pinned) << "point " << id << " could have been dropped (n0 " << n0 << ")";
    }
    std::printf("n0 %d: %zu of %zu points kept, %d of %zu images above n0 (largest %d)\n", n0, kept.size(),
                rec.points.size(), over, before.size(), largest);
  }
}

TEST(FeatureBudget, EveryImageAtTheBudgetWhenPointsAreNotShared) {
  // Each point seen by one frame only: the budget is met exactly.
  Reconstruction rec;
  for (int f = 0; f < 4; ++f) rec.poses[f] = Pose{};
  int id = 0;
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < 100 + 50 * f; ++k) rec.points[id++].observations = {{f, Vec2d(k, 0)}};
  const std::map<int, int> after = ObservationsPerFrame(rec, SelectPointsWithinBudget(rec, {120, 1}));
  EXPECT_EQ(after.at(0), 100);  // below the budget: untouched
  EXPECT_EQ(after.at(1), 120);
  EXPECT_EQ(after.at(2), 120);
  EXPECT_EQ(after.at(3), 120);
}

TEST(FeatureBudget, DeterministicForASeed) {
  const Reconstruction rec = DenseScene();
  const std::vector<int> a = SelectPointsWithinBudget(rec, {200, 5});
  const std::vector<int> b = SelectPointsWithinBudget(rec, {200, 5});
  const std::vector<int> c = SelectPointsWithinBudget(rec, {200, 6});
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
}

TEST(FeatureBudget, ZeroMeansEveryRegisteredPoint) {
  Reconstruction rec = DenseScene();
  rec.points[-5].observations = {{999, Vec2d(1, 1)}};  // unregistered frame only
  const std::vector<int> all = SelectPointsWithinBudget(rec, {0, 0});
  EXPECT_EQ(all.size(), rec.points.size() - 1);
  EXPECT_THROW(SelectPointsWithinBudget(rec, {-1, 0}), InvalidArgument);
}

}  // namespace
}  // namespace v2m::sfm
