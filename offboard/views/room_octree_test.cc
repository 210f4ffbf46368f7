#include "offboard/views/room_octree.h"

#include <cmath>
#include <limits>
#include <vector>

#include "gtest/gtest.h"
#include "offboard/views/octree_util.h"
#include "offboard/views/views_test_util.h"

namespace avs::offboard::views {
namespace {

using fixtures::TableRoom;

CellState StateAt(const octomap::OcTree& tree, double x, double y, double z) {
  return CellStateAt(tree, tree.coordToKey(x, y, z));
}

TEST(RoomOcTreeTest, SurveyMapsSurfacesFreeSpaceAndLeavesHiddenSpaceUnknown) {
  const octomap::OcTree& tree = *TableRoom().tree;
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.1);
  // The table top (0.71-0.75 m) is occupied, the space above it free.
  EXPECT_EQ(StateAt(tree, 2.0, 3.0, 0.75), CellState::kOccupied);
  EXPECT_EQ(StateAt(tree, 2.0, 3.0, 0.85), CellState::kFree);
  EXPECT_EQ(StateAt(tree, 2.0, 3.0, 1.2), CellState::kFree);
  // Floor and wall surfaces are occupied, open floor space free.
  EXPECT_EQ(StateAt(tree, 1.0, 1.5, 0.05), CellState::kOccupied);
  EXPECT_EQ(StateAt(tree, 1.0, 1.5, 0.5), CellState::kFree);
  EXPECT_EQ(StateAt(tree, 0.05, 2.0, 1.0), CellState::kOccupied);
  // Behind the wall and below the floor nothing was seen.
  EXPECT_EQ(StateAt(tree, -0.5, 2.0, 1.0), CellState::kUnknown);
  EXPECT_EQ(StateAt(tree, 2.0, 2.0, -0.15), CellState::kUnknown);
}

TEST(RoomOcTreeTest, NonFinitePointsAreSkippedAndCounted) {
  DepthScan scan;
  scan.sensor_origin_m = octomap::point3d(0.f, 0.f, 1.f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  scan.points_m.push_back(1.f, 0.f, 1.f);
  scan.points_m.push_back(nan, 0.f, 1.f);
  scan.points_m.push_back(std::numeric_limits<float>::infinity(), 0.f, 1.f);
  InsertStats stats;
  auto tree = BuildRoomOcTree(std::vector<DepthScan>{scan}, OcTreeOptions{}, &stats);
  ASSERT_TRUE(tree.ok()) << tree.status();
  EXPECT_EQ(stats.points_inserted, 1);
  EXPECT_EQ(stats.points_skipped_non_finite, 2);
  EXPECT_EQ(StateAt(**tree, 1.0, 0.0, 1.0), CellState::kOccupied);
  EXPECT_EQ(StateAt(**tree, 0.5, 0.0, 1.0), CellState::kFree);
}

TEST(RoomOcTreeTest, BadScansAreErrors) {
  DepthScan bad_origin;
  bad_origin.sensor_origin_m = octomap::point3d(std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f);
  bad_origin.points_m.push_back(1.f, 0.f, 1.f);
  DepthScan good;
  good.sensor_origin_m = octomap::point3d(0.f, 0.f, 1.f);
  good.points_m.push_back(1.f, 0.f, 1.f);
  auto r = BuildRoomOcTree(std::vector<DepthScan>{good, bad_origin}, OcTreeOptions{});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("scan 1"), std::string::npos) << r.status();

  DepthScan only_nan;
  only_nan.sensor_origin_m = octomap::point3d(0.f, 0.f, 1.f);
  only_nan.points_m.push_back(std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f);
  EXPECT_EQ(BuildRoomOcTree(std::vector<DepthScan>{only_nan}, OcTreeOptions{}).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(BuildRoomOcTree({}, OcTreeOptions{}).status().code(), absl::StatusCode::kFailedPrecondition);

  OcTreeOptions bad;
  bad.resolution_m = 0.0;
  EXPECT_EQ(BuildRoomOcTree(std::vector<DepthScan>{good}, bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = {};
  bad.prob_hit = 0.4;
  EXPECT_EQ(BuildRoomOcTree(std::vector<DepthScan>{good}, bad).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(InsertDepthScan(good, 4.0, nullptr).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace avs::offboard::views
