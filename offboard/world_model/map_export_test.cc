#include "offboard/world_model/map_export.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include "offboard/mapping/map_io.h"

namespace avs::offboard::world_model {
namespace {

std::string TempDir() {
  std::string dir = (std::filesystem::temp_directory_path() / "map_export_test_XXXXXX").string();
  return mkdtemp(dir.data()) != nullptr ? dir : std::string();
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A room 2 m x 1 m of free cells with an occupied rim, off the lattice origin and
// at negative cell indices, inside a stored rectangle padded with unknown cells.
mapping::OccupancyGrid RoomGrid() {
  auto grid = mapping::OccupancyGrid::Create({}, {0.013, -0.02});
  EXPECT_TRUE(grid.ok());
  for (int y = -30; y <= -10; ++y) {
    for (int x = -5; x <= 35; ++x) {
      const bool rim = y == -30 || y == -10 || x == -5 || x == 35;
      EXPECT_TRUE(grid->SetProbability({x, y}, rim ? 0.95 : 0.1).ok());
    }
  }
  grid->SetUnknown({10, -20});  // a hole of unknown inside
  return std::move(*grid);
}

TEST(OccupancyGridExportTest, CropsToObservedCellsBottomRowFirst) {
  const mapping::OccupancyGrid grid = RoomGrid();
  google::protobuf::Timestamp stamp;
  stamp.set_seconds(42);
  auto proto = OccupancyGridToProto(grid, stamp);
  ASSERT_TRUE(proto.ok()) << proto.status();
  EXPECT_EQ(proto->width(), 41u);
  EXPECT_EQ(proto->height(), 21u);
  EXPECT_EQ(proto->header().stamp().seconds(), 42);
  EXPECT_EQ(proto->header().frame_id(), "map");
  EXPECT_DOUBLE_EQ(proto->resolution_m(), 0.05);
  EXPECT_NEAR(proto->origin().x(), 0.013 - 5 * 0.05, 1e-12);
  EXPECT_NEAR(proto->origin().y(), -0.02 - 30 * 0.05, 1e-12);
  ASSERT_TRUE(ValidateOccupancyGrid(*proto).ok());
  auto at = [&](int i, int j) { return static_cast<uint8_t>(proto->cells()[static_cast<size_t>(j) * 41 + i]); };
  EXPECT_EQ(at(0, 0), kGridOccupied);   // corner of the rim, smallest x and y
  EXPECT_EQ(at(1, 1), kGridFree);
  EXPECT_EQ(at(15, 10), kGridUnknown);  // cell (10, -20)
  EXPECT_EQ(at(40, 20), kGridOccupied);

  auto empty = mapping::OccupancyGrid::Create({});
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(OccupancyGridToProto(*empty, stamp).status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(OccupancyGridExportTest, MapServerFilesLoadBackCellForCell) {
  const mapping::OccupancyGrid grid = RoomGrid();
  auto proto = OccupancyGridToProto(grid, {});
  ASSERT_TRUE(proto.ok());
  const std::string dir = TempDir();
  ASSERT_FALSE(dir.empty());
  ASSERT_TRUE(WriteMapServerFiles(*proto, dir + "/floor.v2").ok());
  const std::string yaml = ReadAll(dir + "/floor.v2.yaml");
  EXPECT_NE(yaml.find("image: floor.v2.pgm\n"), std::string::npos) << yaml;
  EXPECT_EQ(ReadAll(dir + "/floor.v2.pgm").rfind("P5\n41 21\n255\n", 0), 0u);
  // The map_server reader of offboard/mapping sees the same cells at the same places.
  auto loaded = mapping::LoadMapServerFiles(dir + "/floor.v2.yaml", {});
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  int compared = 0;
  for (int y = -32; y <= -8; ++y) {
    for (int x = -7; x <= 37; ++x) {
      const mapping::Vec2 p = grid.CellCenter({x, y});
      EXPECT_EQ(loaded->State(loaded->CellAt(p)), grid.State({x, y})) << x << ", " << y;
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
  std::filesystem::remove_all(dir);
}

TEST(OccupancyGridExportTest, BadGridsAndUnwritableFilesAreErrors) {
  auto proto = OccupancyGridToProto(RoomGrid(), {});
  ASSERT_TRUE(proto.ok());
  avs::v1::OccupancyGrid bad = *proto;
  bad.mutable_cells()->pop_back();
  EXPECT_EQ(ValidateOccupancyGrid(bad).code(), absl::StatusCode::kInvalidArgument);
  bad = *proto;
  (*bad.mutable_cells())[7] = 50;
  EXPECT_EQ(ToMapServerFiles(bad, "x.pgm").status().code(), absl::StatusCode::kInvalidArgument);
  bad = *proto;
  bad.set_resolution_m(0);
  EXPECT_FALSE(ValidateOccupancyGrid(bad).ok());
  bad = *proto;
  bad.mutable_origin()->set_yaw(0.1);
  EXPECT_FALSE(ValidateOccupancyGrid(bad).ok());
  const absl::Status unwritable = WriteMapServerFiles(*proto, "/nonexistent-dir/map");
  EXPECT_EQ(unwritable.code(), absl::StatusCode::kInternal);
  EXPECT_NE(unwritable.message().find("/nonexistent-dir/map.pgm"), std::string::npos) << unwritable;
}

using KeySet = std::set<std::tuple<int, int, int>>;
KeySet Leaves(const octomap::OcTree& tree, bool occupied) {
  KeySet out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it) != occupied) continue;
    const octomap::OcTreeKey k = it.getKey();
    out.insert({k[0], k[1], k[2]});
  }
  return out;
}

TEST(OctoMapExportTest, BinaryRoundTripKeepsEveryCell) {
  octomap::OcTree tree(0.1);
  octomap::Pointcloud wall;
  for (float y = -1.0f; y <= 1.0f; y += 0.05f) {
    for (float z = 0.0f; z <= 1.5f; z += 0.05f) wall.push_back(2.0f, y, z);
  }
  tree.insertPointCloud(wall, octomap::point3d(0, 0, 0.8f), 4.0);
  const OcTreeCellCounts counts = CountOcTreeCells(tree);
  ASSERT_GT(counts.occupied, 250u);
  ASSERT_GT(counts.free, counts.occupied);
  auto bytes = OcTreeToBinary(tree);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(bytes->rfind("# Octomap OcTree binary file", 0), 0u);
  auto back = OcTreeFromBinary(*bytes);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_DOUBLE_EQ((*back)->getResolution(), 0.1);
  const OcTreeCellCounts back_counts = CountOcTreeCells(**back);
  EXPECT_EQ(back_counts.occupied, counts.occupied);
  EXPECT_EQ(back_counts.free, counts.free);
  (*back)->expand();
  octomap::OcTree expanded(tree);
  expanded.expand();
  EXPECT_EQ(Leaves(**back, true), Leaves(expanded, true));
  EXPECT_EQ(Leaves(**back, false), Leaves(expanded, false));

  EXPECT_EQ(OcTreeFromBinary("not an octree").status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace avs::offboard::world_model
