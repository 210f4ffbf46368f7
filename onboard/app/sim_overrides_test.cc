#include "onboard/app/sim_overrides.h"

#include <gtest/gtest.h>

#include "tools/sim/world/world_file.h"

namespace avs::onboard::app {
namespace {

TEST(SimOverridesTest, ParsesAStartPoseAndAPlacementThatTheWorldAccepts) {
  auto start = ParseStartPose("7.5,3.2,-1.5708");
  ASSERT_TRUE(start.ok()) << start.status();
  EXPECT_DOUBLE_EQ((*start)[1], 3.2);
  auto spec = ParseObjectPlacement("cereal_box@k_table:0.35:0:1.5708");
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->on, "k_table");
  EXPECT_DOUBLE_EQ(spec->offset.x, 0.35);
  EXPECT_DOUBLE_EQ(spec->yaw_rad, 1.5708);
  auto world = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
  ASSERT_TRUE(world.ok());
  auto with = sim::WithObjects(*world, {*spec});
  ASSERT_TRUE(with.ok()) << with.status();
  EXPECT_GE(with->FindObject(spec->id), 0);
  // On furniture the world does not have: the world's validation says so.
  auto nowhere = ParseObjectPlacement("cereal_box@no_such_table");
  ASSERT_TRUE(nowhere.ok());
  EXPECT_FALSE(sim::WithObjects(*world, {*nowhere}).ok());
}

TEST(SimOverridesTest, BadTextNamesTheFlag) {
  for (const char* bad : {"1,2", "1,2,x", "1,2,3,4", "", "1,,3"}) {
    auto s = ParseStartPose(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.status().message().find("--start"), std::string::npos);
  }
  for (const char* bad : {"cereal_box", "@k_table", "cereal_box@", "unicorn@k_table", "cereal_box@k_table:1",
                          "cereal_box@k_table:a:b", "cereal_box@k_table:1:2:3:4"}) {
    auto s = ParseObjectPlacement(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.status().message().find("--place-object"), std::string::npos);
  }
}

}  // namespace
}  // namespace avs::onboard::app
