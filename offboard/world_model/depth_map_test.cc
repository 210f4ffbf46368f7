#include "offboard/world_model/depth_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

namespace avs::offboard::world_model {
namespace {

// camera_optical looking along odom +x (optical z = +x, optical x = -y, optical y = -z),
// as (w, x, y, z).
constexpr double kLookAlongX[4] = {0.5, -0.5, 0.5, -0.5};

avs::v1::DepthPoints Frame(double stamp_s, const std::vector<float>& xyz, double px, double py, double pz,
                           const double q[4] = kLookAlongX, float range_max = 4.0f) {
  avs::v1::DepthPoints f;
  f.mutable_header()->mutable_stamp()->set_seconds(static_cast<int64_t>(std::floor(stamp_s)));
  f.mutable_header()->mutable_stamp()->set_nanos(static_cast<int32_t>((stamp_s - std::floor(stamp_s)) * 1e9));
  f.mutable_header()->set_frame_id("camera_optical");
  auto* pose = f.mutable_sensor_pose_odom();
  pose->mutable_position()->set_x(px);
  pose->mutable_position()->set_y(py);
  pose->mutable_position()->set_z(pz);
  pose->mutable_orientation()->set_w(q[0]);
  pose->mutable_orientation()->set_x(q[1]);
  pose->mutable_orientation()->set_y(q[2]);
  pose->mutable_orientation()->set_z(q[3]);
  f.set_points(std::string(reinterpret_cast<const char*>(xyz.data()), xyz.size() * sizeof(float)));
  f.set_point_count(static_cast<uint32_t>(xyz.size() / 3));
  f.set_range_max(range_max);
  return f;
}

// A wall patch `depth` ahead of the camera, 0.8 m wide and 0.6 m tall, a point every 2 cm.
std::vector<float> WallAhead(float depth) {
  std::vector<float> xyz;
  for (float u = -0.4f; u <= 0.4f; u += 0.02f) {
    for (float v = -0.3f; v <= 0.3f; v += 0.02f) xyz.insert(xyz.end(), {u, v, depth});
  }
  return xyz;
}

// A patch `depth` ahead, half_width to either side and half_height up and down, a point
// every 1.5 cm.
std::vector<float> PatchAhead(float depth, float half_width, float half_height) {
  std::vector<float> xyz;
  for (float u = -half_width; u <= half_width; u += 0.015f) {
    for (float v = -half_height; v <= half_height; v += 0.015f) xyz.insert(xyz.end(), {u, v, depth});
  }
  return xyz;
}

enum class Cell { kUnknown, kFree, kOccupied };
Cell At(const octomap::OcTree& tree, double x, double y, double z) {
  const octomap::OcTreeNode* n = tree.search(x, y, z);
  if (n == nullptr) return Cell::kUnknown;
  return tree.isNodeOccupied(n) ? Cell::kOccupied : Cell::kFree;
}

TEST(DepthMapTest, PointsLandWhereTheCameraLooksWithFreeSpaceInFront) {
  auto map = DepthMap::Create({});
  ASSERT_TRUE(map.ok());
  EXPECT_EQ(map->tree(), nullptr);
  auto r = map->Add(Frame(10.0, WallAhead(2.0f), 0, 0, 1.0), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(*r, DepthFrameOutcome::kIntegrated);
  const octomap::OcTree& t = *map->tree();
  EXPECT_DOUBLE_EQ(t.getResolution(), 0.1);
  EXPECT_EQ(At(t, 2.05, 0.0, 1.0), Cell::kOccupied);
  EXPECT_EQ(At(t, 2.05, 0.35, 0.75), Cell::kOccupied);
  EXPECT_EQ(At(t, 1.0, 0.0, 1.0), Cell::kFree);
  EXPECT_EQ(At(t, 3.0, 0.0, 1.0), Cell::kUnknown);   // behind the wall
  EXPECT_EQ(At(t, 2.05, 0.0, 1.6), Cell::kUnknown);  // above the patch
  EXPECT_EQ(map->stats().points_inserted, WallAhead(2.0f).size() / 3);
  EXPECT_EQ(map->revision(), 1u);
}

// ObstacleCells: the grid cells under occupied cells in the height band, each once; the
// floor below it, free cells and cells above it are not obstacles.
TEST(DepthMapTest, ObstacleCellsAreTheGridCellsUnderOccupiedCellsInTheHeightBand) {
  auto map = DepthMap::Create({});
  ASSERT_TRUE(map.ok());
  const mapping::OccupancyGrid grid = *mapping::OccupancyGrid::Create(mapping::GridOptions{});  // 5 cm cells
  EXPECT_TRUE(map->ObstacleCells(grid, 0.15, 1.5).empty()) << "no frame yet";
  // From 1.0 m up, a patch 2 m ahead spanning heights 0.7 to 1.3 m (WallAhead).
  ASSERT_TRUE(map->Add(Frame(10.0, WallAhead(2.0f), 0, 0, 1.0), {}).ok());
  const std::vector<mapping::CellIndex> cells = map->ObstacleCells(grid, 0.15, 1.5);
  ASSERT_FALSE(cells.empty());
  for (size_t k = 0; k < cells.size(); ++k) {
    const mapping::Vec2 c = grid.CellCenter(cells[k]);
    // Under the patch's cells: x in [2.0, 2.1), y in [-0.4, 0.4], give or take a cell.
    EXPECT_GE(c.x, 1.9);
    EXPECT_LT(c.x, 2.1);
    EXPECT_LE(std::abs(c.y), 0.5);
    if (k > 0) {
      const mapping::CellIndex& p = cells[k - 1];
      EXPECT_TRUE(p.y < cells[k].y || (p.y == cells[k].y && p.x < cells[k].x)) << "ascending, once each";
    }
  }
  // Two grid cells across (10 cm map cells over 5 cm grid cells) and about 16 along.
  EXPECT_GE(cells.size(), 2u * 16u);
  // The band excludes it: below the patch, or above it.
  EXPECT_TRUE(map->ObstacleCells(grid, 0.0, 0.6).empty());
  EXPECT_TRUE(map->ObstacleCells(grid, 1.45, 2.0).empty());
  EXPECT_TRUE(map->ObstacleCells(grid, 1.0, 0.5).empty()) << "an empty range";
}

// TrackedObstacleCells reads the map again only where frames changed it, and gives what
// ObstacleCells gives over the whole map: cells added, cells cleared by later beams, cells
// elsewhere kept.
TEST(DepthMapTest, TrackedObstacleCellsFollowTheMapAsFramesClearAndAddObstacles) {
  auto map = DepthMap::Create({});
  ASSERT_TRUE(map.ok());
  const mapping::OccupancyGrid grid = *mapping::OccupancyGrid::Create(mapping::GridOptions{});
  auto same = [&](const char* when) {
    const std::vector<mapping::CellIndex> full = map->ObstacleCells(grid, 0.15, 1.5);
    const std::vector<mapping::CellIndex>& tracked = map->TrackedObstacleCells(grid, 0.15, 1.5);
    EXPECT_EQ(tracked, full) << when;
    return full;
  };
  EXPECT_TRUE(same("before any frame").empty());
  ASSERT_TRUE(map->Add(Frame(10.0, WallAhead(2.0f), 0, 0, 1.0), {}).ok());
  const std::vector<mapping::CellIndex> first = same("after the first patch");
  ASSERT_FALSE(first.empty());
  // Far away (x 10 m): a second patch; the first one's cells stay.
  ASSERT_TRUE(map->Add(Frame(11.0, WallAhead(2.0f), 10.0, 0, 1.0), {}).ok());
  const std::vector<mapping::CellIndex> both = same("after a patch elsewhere");
  EXPECT_GT(both.size(), first.size());
  EXPECT_TRUE(std::includes(both.begin(), both.end(), first.begin(), first.end(),
                            [](const mapping::CellIndex& p, const mapping::CellIndex& q) {
                              return p.y != q.y ? p.y < q.y : p.x < q.x;
                            }));
  // The first patch moved away: beams through where it was (a wider patch at 3 m) clear
  // it, frame after frame.
  for (int k = 0; k < 6; ++k) {
    ASSERT_TRUE(map->Add(Frame(12.0 + k, PatchAhead(3.0f, 0.75f, 0.55f), 0.06 * (k % 2), 0, 1.0), {}).ok());
  }
  const std::vector<mapping::CellIndex> moved = same("after the first patch moved to 3 m");
  for (const mapping::CellIndex& c : moved) {
    const mapping::Vec2 p = grid.CellCenter(c);
    EXPECT_FALSE(p.x > 1.85 && p.x < 2.15) << "still an obstacle at (" << p.x << ", " << p.y << ")";
  }
  EXPECT_NE(moved, both);
}

TEST(DepthMapTest, MapToOdomPlacesTheFrameInTheMap) {
  auto map = DepthMap::Create({});
  ASSERT_TRUE(map.ok());
  // odom sits at (1, 2) in the map, turned 90°: the camera looking along odom +x looks along map +y.
  const mapping::Pose2 X_map_odom{{1.0, 2.0}, std::numbers::pi / 2};
  ASSERT_TRUE(map->Add(Frame(10.0, WallAhead(2.0f), 0, 0, 1.0), X_map_odom).ok());
  const octomap::OcTree& t = *map->tree();
  EXPECT_EQ(At(t, 1.05, 4.05, 1.0), Cell::kOccupied);
  EXPECT_EQ(At(t, 1.05, 3.0, 1.0), Cell::kFree);
  EXPECT_EQ(At(t, 2.05, 0.0, 1.0), Cell::kUnknown);
}

TEST(DepthMapTest, BeamsStopAtRangeMaxAndNonFinitePointsAreSkipped) {
  auto map = DepthMap::Create({});
  ASSERT_TRUE(map.ok());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> xyz = {0.0f, 0.0f, 6.0f, nan, 0.0f, 1.0f, 0.0f, std::numeric_limits<float>::infinity(), 1.0f};
  ASSERT_TRUE(map->Add(Frame(10.0, xyz, 0, 0, 1.0, kLookAlongX, 3.0f), {}).ok());
  const octomap::OcTree& t = *map->tree();
  EXPECT_EQ(At(t, 2.5, 0.0, 1.0), Cell::kFree);
  EXPECT_EQ(At(t, 3.5, 0.0, 1.0), Cell::kUnknown);
  EXPECT_EQ(At(t, 6.05, 0.0, 1.0), Cell::kUnknown);
  EXPECT_EQ(map->stats().points_skipped_non_finite, 2u);
  EXPECT_EQ(map->stats().points_inserted, 1u);
}

TEST(DepthMapTest, MotionFilterSkipsFramesFromTheSamePose) {
  DepthMapOptions options;
  options.max_interval_s = 1.0;
  auto map = DepthMap::Create(options);
  ASSERT_TRUE(map.ok());
  const std::vector<float> wall = WallAhead(2.0f);
  EXPECT_EQ(*map->Add(Frame(10.0, wall, 0, 0, 1.0), {}), DepthFrameOutcome::kIntegrated);
  EXPECT_EQ(*map->Add(Frame(10.1, wall, 0.01, 0, 1.0), {}), DepthFrameOutcome::kSkippedNoMotion);
  EXPECT_EQ(*map->Add(Frame(10.2, wall, 0.1, 0, 1.0), {}), DepthFrameOutcome::kIntegrated);  // moved
  EXPECT_EQ(*map->Add(Frame(10.3, wall, 0.1, 0, 1.0), {{0, 0}, 0.1}), DepthFrameOutcome::kIntegrated);  // turned
  EXPECT_EQ(*map->Add(Frame(11.5, wall, 0.1, 0, 1.0), {{0, 0}, 0.1}), DepthFrameOutcome::kIntegrated);  // aged
  EXPECT_EQ(map->stats().frames, 5u);
  EXPECT_EQ(map->stats().frames_integrated, 4u);
  EXPECT_EQ(map->revision(), 4u);
}

TEST(DepthMapTest, MalformedFramesAreRejectedAndChangeNothing) {
  auto map = DepthMap::Create({});
  ASSERT_TRUE(map.ok());
  const std::vector<float> wall = WallAhead(2.0f);
  ASSERT_TRUE(map->Add(Frame(10.0, wall, 0, 0, 1.0), {}).ok());
  auto code = [&](const avs::v1::DepthPoints& f, mapping::Pose2 X = {}) { return map->Add(f, X).status().code(); };
  avs::v1::DepthPoints f = Frame(11.0, wall, 0.5, 0, 1.0);
  f.set_point_count(f.point_count() + 1);
  EXPECT_EQ(code(f), absl::StatusCode::kInvalidArgument);  // bytes != 12 * count
  f = Frame(11.0, wall, 0.5, 0, 1.0);
  f.mutable_points()->pop_back();
  EXPECT_EQ(code(f), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(Frame(11.0, wall, 0.5, 0, 1.0, kLookAlongX, 0.0f)), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(Frame(11.0, wall, 0.5, 0, 1.0, kLookAlongX, -1.0f)), absl::StatusCode::kInvalidArgument);
  const double zero[4] = {0, 0, 0, 0}, doubled[4] = {1.0, -1.0, 1.0, -1.0};
  EXPECT_EQ(code(Frame(11.0, wall, 0.5, 0, 1.0, zero)), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(Frame(11.0, wall, 0.5, 0, 1.0, doubled)), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(Frame(11.0, wall, std::nan(""), 0, 1.0)), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(Frame(11.0, wall, 0.5, 0, 1.0), {{std::nan(""), 0}, 0}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(Frame(10.0, wall, 0.5, 0, 1.0)), absl::StatusCode::kOutOfRange);  // same stamp
  EXPECT_EQ(code(Frame(9.0, wall, 0.5, 0, 1.0)), absl::StatusCode::kOutOfRange);
  DepthMapOptions small;
  small.max_points = 10;
  auto limited = DepthMap::Create(small);
  ASSERT_TRUE(limited.ok());
  EXPECT_EQ(limited->Add(Frame(10.0, wall, 0, 0, 1.0), {}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(map->stats().frames, 1u);
  EXPECT_EQ(map->revision(), 1u);
  // A slightly off unit quaternion (float rounding on the robot) is fine.
  const double almost[4] = {0.5005, -0.5, 0.5, -0.5};
  EXPECT_TRUE(map->Add(Frame(11.0, wall, 0.5, 0, 1.0, almost), {}).ok());
}

TEST(DepthMapTest, UnpackReadsLittleEndianFloat32) {
  avs::v1::DepthPoints f;
  // 1.5f = 0x3FC00000, -2.0f = 0xC0000000, 0.25f = 0x3E800000, little-endian.
  f.set_points(std::string("\x00\x00\xC0\x3F\x00\x00\x00\xC0\x00\x00\x80\x3E", 12));
  f.set_point_count(1);
  auto xyz = UnpackDepthPoints(f);
  ASSERT_TRUE(xyz.ok());
  EXPECT_EQ(*xyz, (std::vector<float>{1.5f, -2.0f, 0.25f}));
  f.set_point_count(2);
  EXPECT_EQ(UnpackDepthPoints(f).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(DepthMapTest, BadOptionsAreRejected) {
  DepthMapOptions o;
  o.octree.resolution_m = 0;
  EXPECT_FALSE(DepthMap::Create(o).ok());
  o = {};
  o.min_travel_m = -1;
  EXPECT_FALSE(DepthMap::Create(o).ok());
  o = {};
  o.max_points = 0;
  EXPECT_FALSE(DepthMap::Create(o).ok());
}

}  // namespace
}  // namespace avs::offboard::world_model
