#include "offboard/mapping/map_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "offboard/mapping/mapping_test_support.h"

namespace avs::offboard::mapping {
namespace {

using ::testing::HasSubstr;

class MapIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("avs_map_io_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const std::string& bytes) const {
    std::ofstream(Path(name), std::ios::binary) << bytes;
  }
  std::string Read(const std::string& name) const {
    std::ifstream in(Path(name), std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // A valid 3 × 2 map (top row occupied, free, unknown; bottom row free) and
  // its YAML, with keys replaced by `changes` (an empty value drops the key)
  // and `extra` lines appended.
  void WriteSmallMap(const std::vector<std::pair<std::string, std::string>>& changes = {},
                     const std::string& extra = "") const {
    Write("small.pgm", EncodePgm({3, 2, 255, {0, 254, 205, 254, 254, 254}}));
    std::vector<std::pair<std::string, std::string>> keys = {{"image", "small.pgm"},         {"resolution", "0.05"},
                                                             {"origin", "[-1.0, 2.0, 0.0]"}, {"negate", "0"},
                                                             {"occupied_thresh", "0.65"},    {"free_thresh", "0.196"}};
    std::string yaml;
    for (auto& [key, value] : keys) {
      for (const auto& [k, v] : changes) {
        if (k == key) value = v;
      }
      if (!value.empty()) yaml += key + ": " + value + "\n";
    }
    Write("small.yaml", yaml + extra);
  }
  std::string LoadError() const {
    return std::string(LoadMapServerFiles(Path("small.yaml"), GridOptions{}).status().message());
  }

  std::filesystem::path dir_;
};

TEST_F(MapIoTest, RoundTripKeepsEveryCellState) {
  const OccupancyGrid grid = testing::RasterizeWorld(testing::CasFloor(), GridOptions{});
  ASSERT_TRUE(SaveMapServerFiles(grid, Path("cas.yaml")).ok());
  const std::string yaml = Read("cas.yaml");
  for (const char* key : {"image: cas.pgm", "resolution: 0.05", "origin: [", "negate: 0", "occupied_thresh: 0.65",
                          "free_thresh: 0.196", "mode: trinary"}) {
    EXPECT_THAT(yaml, HasSubstr(key));
  }
  EXPECT_EQ(Read("cas.pgm").substr(0, 3), "P5\n");

  absl::StatusOr<OccupancyGrid> loaded = LoadMapServerFiles(Path("cas.yaml"), GridOptions{});
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const CellBox& b = grid.bounds();
  int compared = 0;
  for (int y = b.min.y; y < b.max.y; ++y) {
    for (int x = b.min.x; x < b.max.x; ++x) {
      const Vec2 p = grid.CellCenter({x, y});
      ASSERT_EQ(loaded->State(loaded->CellAt(p)), grid.State({x, y})) << ToString(p);
      EXPECT_NEAR(Norm(loaded->CellCenter(loaded->CellAt(p)) - p), 0.0, 1e-9);
      ++compared;
    }
  }
  EXPECT_EQ(compared, b.width() * b.height());
  EXPECT_EQ(loaded->CountStates().occupied, grid.CountStates().occupied);
}

TEST_F(MapIoTest, ReadsPixelsTopRowFirstWithTheOriginAtTheBottomLeft) {
  WriteSmallMap();
  absl::StatusOr<OccupancyGrid> g = LoadMapServerFiles(Path("small.yaml"), GridOptions{});
  ASSERT_TRUE(g.ok()) << g.status();
  // Cell (0, 0) is the bottom-left pixel, its corner at the origin.
  EXPECT_EQ(g->CellAt({-1.0 + 0.025, 2.0 + 0.025}), (CellIndex{0, 0}));
  EXPECT_EQ(g->State({0, 1}), CellState::kOccupied);
  EXPECT_EQ(g->State({1, 1}), CellState::kFree);
  EXPECT_EQ(g->State({2, 1}), CellState::kUnknown);
  EXPECT_EQ(g->State({2, 0}), CellState::kFree);
  EXPECT_EQ(g->State({3, 0}), CellState::kUnknown);  // outside the image

  // negate: 1 reads white as occupied.
  WriteSmallMap({{"resolution", "0.1"}, {"negate", "1"}});
  g = LoadMapServerFiles(Path("small.yaml"), GridOptions{});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_DOUBLE_EQ(g->resolution_m(), 0.1);
  EXPECT_EQ(g->State({0, 1}), CellState::kFree);
  EXPECT_EQ(g->State({1, 1}), CellState::kOccupied);

  // mode: scale keeps in-between values as probabilities.
  WriteSmallMap({{"occupied_thresh", "0.9"}, {"free_thresh", "0.1"}}, "mode: scale\n");
  Write("small.pgm", EncodePgm({1, 1, 255, {100}}));
  g = LoadMapServerFiles(Path("small.yaml"), GridOptions{});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_NEAR(g->CellProbability({0, 0}), 155.0 / 255.0, 1e-5);
}

TEST_F(MapIoTest, YamlErrorsNameFileLineAndKey) {
  WriteSmallMap({{"resolution", ""}});
  EXPECT_THAT(LoadError(), HasSubstr("small.yaml"));
  EXPECT_THAT(LoadError(), HasSubstr("resolution"));

  WriteSmallMap({}, "colour: red\n");
  EXPECT_THAT(LoadError(), HasSubstr("small.yaml:7:"));
  EXPECT_THAT(LoadError(), HasSubstr("colour"));

  WriteSmallMap({{"origin", "[0, 0, 0.5]"}});
  EXPECT_THAT(LoadError(), HasSubstr("small.yaml:3:"));
  EXPECT_THAT(LoadError(), HasSubstr("origin: rotated maps are not supported"));

  WriteSmallMap({{"origin", "[0, 0]"}});
  EXPECT_THAT(LoadError(), HasSubstr("origin"));

  WriteSmallMap({{"negate", "2"}});
  EXPECT_THAT(LoadError(), HasSubstr("small.yaml:4:9: negate"));

  WriteSmallMap({{"occupied_thresh", "0.5"}, {"free_thresh", "0.6"}});
  EXPECT_THAT(LoadError(), HasSubstr("free_thresh: must be below occupied_thresh"));

  WriteSmallMap({{"image", "missing.pgm"}});
  EXPECT_THAT(LoadError(), HasSubstr("small.yaml:1:8: image: cannot open"));
  EXPECT_THAT(LoadError(), HasSubstr("missing.pgm"));

  WriteSmallMap({}, "mode: raw\n");
  EXPECT_THAT(LoadError(), HasSubstr("mode: expected one of {trinary, scale}"));

  Write("small.yaml", "image: [unclosed\n");
  EXPECT_THAT(LoadError(), HasSubstr("small.yaml:"));
  EXPECT_EQ(LoadMapServerFiles(Path("nope.yaml"), GridOptions{}).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(MapIoTest, ImageErrorsNameTheImageFile) {
  WriteSmallMap();
  Write("small.pgm", "P2\n3 2\n255\n0 0 0 0 0 0\n");
  EXPECT_THAT(LoadError(), HasSubstr("small.pgm: magic number 'P2': only binary greyscale PGM (P5)"));
  Write("small.pgm", "P5\n3 2\n65535\n");
  EXPECT_THAT(LoadError(), HasSubstr("maxval 65535: only 8-bit"));
  Write("small.pgm", "P5\n3 2\n255\n\x01\x02");
  EXPECT_THAT(LoadError(), HasSubstr("small.pgm: truncated: 3 x 2 pixels need 6 bytes, found 2"));
  Write("small.pgm", "P5\n# a comment\n3\n");
  EXPECT_THAT(LoadError(), HasSubstr("expected height"));
  Write("small.pgm", "P5 0 2 255\n");
  EXPECT_THAT(LoadError(), HasSubstr("size 0 x 2"));
  Write("small.pgm", "P5\n1 1\n100\n\xff");
  EXPECT_THAT(LoadError(), HasSubstr("pixel value 255 exceeds maxval 100"));
  // Comments and maxval < 255 are fine.
  Write("small.pgm", "P5\n# made by hand\n1 1\n# still the header\n100\n\x32");
  EXPECT_TRUE(LoadMapServerFiles(Path("small.yaml"), GridOptions{}).ok());
  // An image larger than the grid may grow is refused.
  GridOptions small;
  small.max_extent_m = 1.0;
  Write("small.pgm", EncodePgm({100, 1, 255, std::vector<uint8_t>(100, 254)}));
  EXPECT_THAT(std::string(LoadMapServerFiles(Path("small.yaml"), small).status().message()),
              HasSubstr("exceed max_extent_m"));
}

TEST_F(MapIoTest, SavingAnEmptyGridIsAnError) {
  const OccupancyGrid empty = *OccupancyGrid::Create(GridOptions{});
  EXPECT_EQ(SaveMapServerFiles(empty, Path("e.yaml")).code(), absl::StatusCode::kFailedPrecondition);
  const OccupancyGrid grid = testing::RasterizeWorld(testing::CasFloor(), GridOptions{});
  EXPECT_EQ(SaveMapServerFiles(grid, Path("no/such/dir/e.yaml")).code(), absl::StatusCode::kInternal);
}

}  // namespace
}  // namespace avs::offboard::mapping
