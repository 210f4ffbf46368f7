// Room appearance: category-conditional distributions, reproducible per room,
// world-file overrides honoured; surface textures well-formed.
#include "tools/sim/render/appearance.h"

#include <cmath>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "opencv2/imgproc.hpp"
#include "tools/sim/world/world_file.h"

namespace avs::sim::render {
namespace {

using sim::FloorPattern;
using sim::RoomCategory;

sim::RoomSpec Room(const std::string& id, RoomCategory category) {
  sim::RoomSpec r;
  r.id = id;
  r.category = category;
  return r;
}

double ColourDistance(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  return std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2));
}

TEST(SimRenderAppearanceTest, LooksAreReproduciblePerWorldAndRoom) {
  const sim::RoomSpec office = Room("office_03", RoomCategory::kOffice);
  EXPECT_EQ(DrawRoomLook("cas_floor", office), DrawRoomLook("cas_floor", office));
  // Another world or another room id: a different draw.
  int differ = 0;
  for (int i = 0; i < 20; ++i) {
    const sim::RoomSpec other = Room(absl::StrCat("office_", i), RoomCategory::kOffice);
    if (!(DrawRoomLook("cas_floor", other) == DrawRoomLook("cas_floor", office))) ++differ;
  }
  EXPECT_GE(differ, 19);
  EXPECT_FALSE(DrawRoomLook("cas_floor", office) == DrawRoomLook("three_rooms", office));
}

TEST(SimRenderAppearanceTest, AppearanceDependsOnTheCategory) {
  constexpr int kRooms = 300;
  std::map<RoomCategory, std::array<double, 3>> mean_wall;
  std::map<RoomCategory, std::map<FloorPattern, int>> patterns;
  std::map<RoomCategory, std::set<std::array<int, 3>>> distinct;
  for (const sim::RoomCategoryInfo& info : sim::AllRoomCategories()) {
    std::array<double, 3> sum{};
    for (int i = 0; i < kRooms; ++i) {
      const RoomLook look = DrawRoomLook("w", Room(absl::StrCat("r", i), info.category));
      for (int c = 0; c < 3; ++c) sum[static_cast<size_t>(c)] += look.wall_rgb[static_cast<size_t>(c)];
      ++patterns[info.category][look.floor_pattern];
      distinct[info.category].insert(look.wall_rgb);
      // Walls are light (palettes of light paints, a small jitter), floors darker than walls.
      for (int c : look.wall_rgb) EXPECT_GE(c, 140) << info.name;
      EXPECT_LT(look.floor_rgb[0] + look.floor_rgb[1] + look.floor_rgb[2],
                look.wall_rgb[0] + look.wall_rgb[1] + look.wall_rgb[2])
          << info.name;
    }
    for (double& s : sum) s /= kRooms;
    mean_wall[info.category] = sum;
    // The mean look is near the vocabulary's default (the palettes are centred on it).
    const std::array<int, 3> mean_rgb{static_cast<int>(sum[0]), static_cast<int>(sum[1]), static_cast<int>(sum[2])};
    EXPECT_LT(ColourDistance(mean_rgb, info.default_appearance.wall_rgb), 25.0) << info.name;
    // A distribution, not a constant.
    EXPECT_GT(distinct[info.category].size(), 50u) << info.name;
  }
  // Kitchens are yellower than offices on average; meeting rooms bluer.
  auto yellowness = [](const std::array<double, 3>& rgb) { return 0.5 * (rgb[0] + rgb[1]) - rgb[2]; };
  EXPECT_GT(yellowness(mean_wall[RoomCategory::kKitchen]), yellowness(mean_wall[RoomCategory::kOffice]) + 20);
  EXPECT_LT(yellowness(mean_wall[RoomCategory::kMeetingRoom]), yellowness(mean_wall[RoomCategory::kOffice]) - 10);
  // Floor patterns follow the category: restrooms are always tiled, offices never.
  EXPECT_EQ(patterns[RoomCategory::kRestroom][FloorPattern::kTiles], kRooms);
  EXPECT_EQ(patterns[RoomCategory::kOffice][FloorPattern::kTiles], 0);
  EXPECT_GT(patterns[RoomCategory::kOffice][FloorPattern::kCarpet], kRooms / 2);
  EXPECT_GT(patterns[RoomCategory::kOffice][FloorPattern::kWood], kRooms / 6);
}

TEST(SimRenderAppearanceTest, WorldFileOverridesWinKeyByKey) {
  const absl::StatusOr<sim::World> world = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
  ASSERT_TRUE(world.ok()) << world.status();
  const int office2 = world->FindRoom("office2");
  ASSERT_GE(office2, 0);
  const RoomLook look = DrawRoomLook(*world, office2);
  // three_rooms.yaml: appearance: {floor_pattern: wood, floor_rgb: [150, 110, 70]}
  EXPECT_EQ(look.floor_pattern, FloorPattern::kWood);
  EXPECT_EQ(look.floor_rgb, (std::array<int, 3>{150, 110, 70}));
  // The wall colour is not overridden: drawn as for any office.
  sim::RoomSpec plain = world->spec().rooms[static_cast<size_t>(office2)];
  plain.floor_pattern.reset();
  plain.floor_rgb.reset();
  EXPECT_EQ(look.wall_rgb, DrawRoomLook(world->name(), plain).wall_rgb);
  EXPECT_EQ(look.wall_finish, DrawRoomLook(world->name(), plain).wall_finish);
}

TEST(SimRenderAppearanceTest, SurfaceTexturesTileAndShowTheirPattern) {
  RoomLook look;
  look.floor_rgb = {150, 150, 150};
  look.texture_seed = 3;
  std::map<FloorPattern, double> edges;
  for (FloorPattern p : {FloorPattern::kPlain, FloorPattern::kTiles, FloorPattern::kCarpet, FloorPattern::kWood}) {
    look.floor_pattern = p;
    const cv::Mat floor = FloorTexture(look);
    ASSERT_EQ(floor.rows, kSurfaceTexturePx);
    ASSERT_EQ(floor.cols, kSurfaceTexturePx);
    EXPECT_EQ(cv::norm(floor, FloorTexture(look), cv::NORM_INF), 0.0);
    // Mean colour stays near the floor colour whatever the pattern.
    const cv::Scalar m = cv::mean(floor);
    EXPECT_NEAR((m[0] + m[1] + m[2]) / 3, 150, 25) << Name(p);
    cv::Mat gray, grad;
    cv::cvtColor(floor, gray, cv::COLOR_BGR2GRAY);
    cv::Laplacian(gray, grad, CV_32F);
    edges[p] = cv::mean(cv::abs(grad))[0];
  }
  // Patterned floors have more structure than plain ones.
  EXPECT_GT(edges[FloorPattern::kTiles], edges[FloorPattern::kPlain]);
  EXPECT_GT(edges[FloorPattern::kWood], edges[FloorPattern::kPlain]);

  // Walls: the skirting board (bottom 8 cm) is darker than the wall above.
  look.wall_rgb = {236, 231, 220};
  look.accent_rgb = {60, 60, 66};
  for (WallFinish f : {WallFinish::kPaint, WallFinish::kWallpaper, WallFinish::kTiles, WallFinish::kWainscot}) {
    look.wall_finish = f;
    const cv::Mat wall = WallTexture(look, 2.5);
    const double bottom = cv::mean(wall.rowRange(kSurfaceTexturePx - 4, kSurfaceTexturePx))[1];
    const double top = cv::mean(wall.rowRange(0, 20))[1];
    EXPECT_LT(bottom, top - 60) << Name(f);
    EXPECT_NEAR(top, 231, 30) << Name(f);  // the paint above
  }
  for (sim::FurnitureType type : {sim::FurnitureType::kDesk, sim::FurnitureType::kCounter,
                                  sim::FurnitureType::kCabinet, sim::FurnitureType::kSofa}) {
    std::set<double> means;
    for (int v = 0; v < kFurnitureVariants; ++v) means.insert(cv::mean(FurnitureTexture(type, v))[1]);
    EXPECT_EQ(means.size(), static_cast<size_t>(kFurnitureVariants)) << sim::Name(type);
  }
  EXPECT_EQ(CeilingTexture(1).cols, kSurfaceTexturePx);
  EXPECT_EQ(DoorTexture(1).rows, 256);
}

}  // namespace
}  // namespace avs::sim::render
