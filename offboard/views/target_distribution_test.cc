#include "offboard/views/target_distribution.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gtest/gtest.h"
#include "offboard/views/views_test_util.h"

namespace avs::offboard::views {
namespace {

using fixtures::OnTableTop;
using fixtures::TableRoom;
using fixtures::TableTopWeight;

TEST(TargetDistributionTest, MostProbabilityLandsOnTheTableTop) {
  const auto& room = TableRoom();
  auto d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.6);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_NEAR(d->TotalWeight(), 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(d->room_probability(), 0.6);
  EXPECT_DOUBLE_EQ(d->searched_fraction(), 0.0);
  double probability_sum = 0.0;
  for (size_t i = 0; i < d->cells().size(); ++i) probability_sum += d->CellProbability(i);
  EXPECT_NEAR(probability_sum, 0.6, 1e-9);

  // The table top is 1.2 m x 0.8 m: about 96 support cells, all in the top's voxel layer.
  int top_cells = 0;
  for (const TargetCell& c : d->cells()) {
    if (!OnTableTop(c)) continue;
    ++top_cells;
    EXPECT_NEAR(c.aim_m.z(), 0.85, 1e-6);  // the free cell above the 0.7-0.8 m layer
  }
  EXPECT_GE(top_cells, 80);
  EXPECT_LE(top_cells, 140);
  EXPECT_GT(TableTopWeight(*d), 0.6);
  EXPECT_NEAR(TableTopWeight(*d), d->WeightOf(TargetKind::kSupport), 0.02);
  // The floor and the walls carry the rest.
  EXPECT_GT(d->WeightOf(TargetKind::kFloor), 0.05);
  EXPECT_GT(d->WeightOf(TargetKind::kOther), 0.02);
  EXPECT_DOUBLE_EQ(d->WeightOf(TargetKind::kUnknown), 0.0);
}

TEST(TargetDistributionTest, UniformWeightsReproduceThePapersSpreadOverOccupiedCells) {
  const auto& room = TableRoom();
  DistributionOptions uniform;
  uniform.support_weight = uniform.floor_weight = uniform.other_weight = 1.0;
  auto d = SpreadObjectProbability(*room.tree, room.room.bounds, 1.0, uniform);
  ASSERT_TRUE(d.ok()) << d.status();
  const double w0 = d->cells().front().weight;
  for (const TargetCell& c : d->cells()) EXPECT_DOUBLE_EQ(c.weight, w0);
  // With walls and floor weighted like the table, the table top is a small share.
  EXPECT_LT(TableTopWeight(*d), 0.1);
}

TEST(TargetDistributionTest, UnknownSpaceGetsItsConfiguredShare) {
  const auto& room = TableRoom();
  DistributionOptions o;
  o.unknown_mass_fraction = 0.2;
  auto d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.5, o);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_NEAR(d->WeightOf(TargetKind::kUnknown), 0.2, 1e-9);
  EXPECT_NEAR(d->TotalWeight(), 1.0, 1e-9);
  for (const TargetCell& c : d->cells()) {
    if (c.kind != TargetKind::kUnknown) continue;
    EXPECT_TRUE(room.room.bounds.ContainsXY(c.aim_m.x(), c.aim_m.y()));
    EXPECT_LE(c.aim_m.z(), o.unknown_max_height_m);
    EXPECT_GE(c.aim_m.z(), o.unknown_min_height_m);
    EXPECT_EQ(room.tree->search(c.key), nullptr);
  }
  // Below the floor: none, however low the bounds reach.
  RoomBounds deep = room.room.bounds;
  deep.z_min_m = -0.5;
  auto below = SpreadObjectProbability(*room.tree, deep, 0.5, o);
  ASSERT_TRUE(below.ok()) << below.status();
  for (const TargetCell& c : below->cells()) {
    if (c.kind == TargetKind::kUnknown) {
      EXPECT_GE(c.aim_m.z(), 0.0);
    }
  }
  o.unknown_min_height_m = -0.5;
  auto with_below = SpreadObjectProbability(*room.tree, deep, 0.5, o);
  ASSERT_TRUE(with_below.ok()) << with_below.status();
  EXPECT_TRUE(std::any_of(with_below->cells().begin(), with_below->cells().end(),
                          [](const TargetCell& c) { return c.kind == TargetKind::kUnknown && c.aim_m.z() < 0.0; }))
      << "the check above could not fail";
  o.unknown_min_height_m = 2.5;
  EXPECT_EQ(SpreadObjectProbability(*room.tree, deep, 0.5, o).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(TargetDistributionTest, SetRoomProbabilityRescalesWithoutChangingTheShape) {
  const auto& room = TableRoom();
  auto d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.8);
  ASSERT_TRUE(d.ok());
  const double ratio = d->CellProbability(0) / d->CellProbability(1);
  ASSERT_TRUE(d->SetRoomProbability(0.2).ok());
  EXPECT_DOUBLE_EQ(d->CellProbability(0) / d->CellProbability(1), ratio);
  EXPECT_NEAR(d->CellProbability(0), 0.2 * d->cells()[0].weight, 1e-15);
  EXPECT_EQ(d->SetRoomProbability(std::numeric_limits<double>::quiet_NaN()).code(), absl::StatusCode::kInvalidArgument);
}

TEST(TargetDistributionTest, BadInputsAreErrors) {
  const auto& room = TableRoom();
  const octomap::OcTree empty(0.1);
  EXPECT_EQ(SpreadObjectProbability(empty, room.room.bounds, 0.5).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SpreadObjectProbability(*room.tree, room.room.bounds, 1.5).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SpreadObjectProbability(*room.tree, room.room.bounds, std::nan("")).status().code(),
            absl::StatusCode::kInvalidArgument);
  RoomBounds line = room.room.bounds;
  line.polygon.resize(2);
  EXPECT_EQ(SpreadObjectProbability(*room.tree, line, 0.5).status().code(), absl::StatusCode::kInvalidArgument);
  DistributionOptions negative;
  negative.floor_weight = -1.0;
  EXPECT_EQ(SpreadObjectProbability(*room.tree, room.room.bounds, 0.5, negative).status().code(),
            absl::StatusCode::kInvalidArgument);
  const RoomBounds building = RectangleBounds(0.0, 0.0, 500.0, 500.0, -0.1, 2.6);
  EXPECT_EQ(SpreadObjectProbability(*room.tree, building, 0.5).status().code(), absl::StatusCode::kInvalidArgument);
  // A room nobody has mapped: no occupied cell in its bounds.
  const RoomBounds elsewhere = RectangleBounds(20.0, 20.0, 24.0, 24.0, -0.1, 2.6);
  EXPECT_EQ(SpreadObjectProbability(*room.tree, elsewhere, 0.5).status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(TargetDistributionTest, ScaleCellsRejectsBadIndicesAndFactors) {
  const auto& room = TableRoom();
  auto d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.5);
  ASSERT_TRUE(d.ok());
  const uint32_t out_of_range[] = {static_cast<uint32_t>(d->cells().size())};
  const double q[] = {0.1};
  EXPECT_EQ(d->ScaleCells(out_of_range, q).status().code(), absl::StatusCode::kInvalidArgument);
  const uint32_t repeated[] = {0, 0};
  const double q2[] = {0.1, 0.1};
  EXPECT_EQ(d->ScaleCells(repeated, q2).status().code(), absl::StatusCode::kInvalidArgument);
  const uint32_t one[] = {0};
  const double bad_q[] = {1.5};
  EXPECT_EQ(d->ScaleCells(one, bad_q).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(d->ScaleCells(one, q2).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_DOUBLE_EQ(d->searched_fraction(), 0.0);  // nothing was applied
}

}  // namespace
}  // namespace avs::offboard::views
