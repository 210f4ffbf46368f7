#include "offboard/views/sensor_update.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"
#include "offboard/views/views_test_util.h"

namespace avs::offboard::views {
namespace {

using fixtures::TableRoom;

const View kFacingTable{2.0, 1.6, 1.4, kPi / 2, -0.5};

TEST(SensorUpdateTest, MissedViewScalesCoveredCellsByTheMissProbabilityAndRaisesBeta) {
  const auto& room = TableRoom();
  TargetDistribution d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.7).value();
  const std::vector<TargetCell> before(d.cells().begin(), d.cells().end());
  const ViewCoverage covered = ScoreViews(*room.tree, d, std::span(&kFacingTable, 1), CameraModel{}).value()[0];
  ASSERT_GT(covered.weight, 0.5);
  SensorModel sensor;  // miss probability 0.1 everywhere
  auto u = ApplyMissedView(*room.tree, kFacingTable, CameraModel{}, sensor, &d);
  ASSERT_TRUE(u.ok()) << u.status();
  EXPECT_EQ(u->cells_updated, static_cast<int>(covered.targets.size()));
  EXPECT_NEAR(u->removed_fraction, 0.9 * covered.weight, 1e-9);
  EXPECT_DOUBLE_EQ(u->beta_before, 0.0);
  EXPECT_NEAR(u->beta, u->removed_fraction, 1e-12);
  EXPECT_NEAR(d.searched_fraction(), u->beta, 1e-15);
  EXPECT_NEAR(d.TotalWeight(), 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(d.room_probability(), 0.7);  // the chain graph recomputes p(O) from β

  // Relative to an uncovered cell, every covered cell dropped by exactly the miss factor.
  std::vector<bool> is_covered(before.size(), false);
  for (uint32_t i : covered.targets) is_covered[i] = true;
  size_t uncovered = 0;
  while (is_covered[uncovered]) ++uncovered;
  const double renorm = d.cells()[uncovered].weight / before[uncovered].weight;
  EXPECT_NEAR(renorm, 1.0 / (1.0 - u->removed_fraction), 1e-9);
  for (size_t i = 0; i < before.size(); ++i) {
    const double factor = d.cells()[i].weight / before[i].weight / renorm;
    EXPECT_NEAR(factor, is_covered[i] ? 0.1 : 1.0, 1e-9) << "cell " << i;
  }

  // The same view again removes the same share of what is left there; β accumulates.
  auto again = ApplyMissedView(*room.tree, kFacingTable, CameraModel{}, sensor, &d);
  ASSERT_TRUE(again.ok());
  EXPECT_GT(again->beta, u->beta);
  EXPECT_NEAR(again->beta, 1.0 - (1.0 - u->beta) * (1.0 - again->removed_fraction), 1e-12);
  EXPECT_LT(again->removed_fraction, u->removed_fraction);
}

TEST(SensorUpdateTest, DistantCellsAreDiscountedLessWithARangeDependentModel) {
  const auto& room = TableRoom();
  TargetDistribution d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.7).value();
  const std::vector<TargetCell> before(d.cells().begin(), d.cells().end());
  SensorModel sensor;
  sensor.miss_probability_near = 0.05;
  sensor.miss_probability_far = 0.5;
  sensor.near_range_m = 1.0;
  EXPECT_DOUBLE_EQ(sensor.MissProbability(0.8, 2.0), 0.05);
  EXPECT_DOUBLE_EQ(sensor.MissProbability(1.5, 2.0), 0.275);
  EXPECT_DOUBLE_EQ(sensor.MissProbability(2.0, 2.0), 0.5);
  auto u = ApplyMissedView(*room.tree, kFacingTable, CameraModel{}, sensor, &d);
  ASSERT_TRUE(u.ok());
  const double renorm = 1.0 / (1.0 - u->removed_fraction);
  int checked = 0;
  for (size_t i = 0; i < before.size(); ++i) {
    const double factor = d.cells()[i].weight / before[i].weight / renorm;
    if (factor > 0.999) continue;  // not covered
    const octomap::point3d& a = before[i].aim_m;
    const double dist = std::hypot(a.x() - kFacingTable.x_m, a.y() - kFacingTable.y_m, a.z() - kFacingTable.z_m);
    EXPECT_NEAR(factor, sensor.MissProbability(dist, 2.0), 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(SensorUpdateTest, APerfectDetectorCoveringEverythingSearchesTheRoomFully) {
  const auto& room = TableRoom();
  TargetDistribution d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.7).value();
  std::vector<uint32_t> all(d.cells().size());
  for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  const std::vector<double> zero(all.size(), 0.0);
  auto delta = d.ScaleCells(all, zero);
  ASSERT_TRUE(delta.ok());
  EXPECT_NEAR(*delta, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(d.searched_fraction(), 1.0);
  EXPECT_DOUBLE_EQ(d.TotalWeight(), 0.0);
}

TEST(SensorUpdateTest, BadInputsAreErrors) {
  const auto& room = TableRoom();
  TargetDistribution d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.7).value();
  SensorModel bad;
  bad.miss_probability_far = 1.5;
  EXPECT_EQ(ApplyMissedView(*room.tree, kFacingTable, CameraModel{}, bad, &d).status().code(),
            absl::StatusCode::kInvalidArgument);
  View nan_view = kFacingTable;
  nan_view.tilt_rad = std::nan("");
  EXPECT_EQ(ApplyMissedView(*room.tree, nan_view, CameraModel{}, SensorModel{}, &d).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ApplyMissedView(*room.tree, kFacingTable, CameraModel{}, SensorModel{}, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_DOUBLE_EQ(d.searched_fraction(), 0.0);
}

}  // namespace
}  // namespace avs::offboard::views
