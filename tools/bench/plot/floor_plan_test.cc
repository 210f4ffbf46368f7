// The floor plan of three_rooms with two paths: every room, wall, door and
// piece of furniture of the world in the SVG; the paths in their colours in
// the PNG where they run; the world's frame mapped with y up; the legend;
// bad figures refused naming the layer.
#include "tools/bench/plot/floor_plan.h"

#include <filesystem>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "tests/support/process.h"
#include "tools/bench/plot/plot_test_util.h"
#include "tools/sim/world/world_file.h"

namespace avs::bench::plot {
namespace {

using ::testing::HasSubstr;
using testing::ColorDistance;
using testing::Count;
using testing::ParseSvg;

constexpr Color kInformed{31, 119, 180, 1.0};
constexpr Color kOracle{148, 103, 189, 1.0};

class BenchPlotFloorPlanTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<sim::World> w = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
    ASSERT_TRUE(w.ok()) << w.status();
    world_ = std::make_unique<sim::World>(*std::move(w));
  }

  FloorPlanFigure Figure() const {
    FloorPlanFigure f;
    f.title = "three_rooms: cereal_box";
    f.world = world_.get();
    f.start = sim::Pose2{{1.0, 5.0}, 0.0};
    f.target = sim::Vec2{6.1, 2.55};
    // Along the corridor, then down through the kitchen door.
    f.layers.push_back({"informed", "FOUND, 14.2 m", kInformed, {{1.0, 5.0}, {7.5, 5.0}, {7.5, 3.0}, {6.5, 3.6}},
                        sim::Vec2{6.12, 2.5}});
    f.layers.push_back({"oracle", "FOUND, 8.1 m", kOracle, {{1.0, 5.2}, {7.3, 5.2}, {7.3, 3.2}}, sim::Vec2{6.1, 2.56}});
    f.layers.push_back({"frontier", "ERROR", kBlack, {}, std::nullopt});
    return f;
  }

  std::unique_ptr<sim::World> world_;
};

TEST_F(BenchPlotFloorPlanTest, TheWorldAndThePathsInBothOutputs) {
  absl::StatusOr<FloorPlanDrawing> d = DrawFloorPlan(Figure(), 1000);
  ASSERT_TRUE(d.ok()) << d.status();
  // y up: the corridor's north wall (y = 6) is above its south wall (y = 4) on the page.
  EXPECT_LT(d->ToPixel({1, 6}).y, d->ToPixel({1, 4}).y);
  EXPECT_LT(d->ToPixel({0, 5}).x, d->ToPixel({16, 5}).x);
  // The whole floor (x 0..16) fits the width.
  EXPECT_GE(d->ToPixel({0, 0}).x, 0);
  EXPECT_LE(d->ToPixel({16, 0}).x, 1000);

  const std::vector<testing::SvgElement> els = *ParseSvg(*d->canvas.ToSvg());
  EXPECT_EQ(Count(els, "polygon", "room"), static_cast<int>(world_->rooms().size()));
  EXPECT_EQ(Count(els, "line", "wall"), static_cast<int>(world_->walls().size()));
  EXPECT_EQ(Count(els, "line", "door"), 3);  // all open
  EXPECT_EQ(Count(els, "polygon", "furniture"), static_cast<int>(world_->furniture().size()));
  EXPECT_EQ(Count(els, "polygon", "object"), static_cast<int>(world_->objects().size()));
  EXPECT_EQ(Count(els, "polyline", "path"), 2);
  EXPECT_EQ(Count(els, "text", "room-label"), 4);
  EXPECT_EQ(Count(els, "polygon", "target"), 2);  // on the plan and in the legend
  int no_trajectory = 0;
  for (const auto& e : els) no_trajectory += e.name == "text" && e.text == "ERROR (no trajectory)";
  EXPECT_EQ(no_trajectory, 1);

  const std::string dir = avs::testing::MakeTempDir();
  ASSERT_TRUE(d->canvas.WriteSvgAndPng(dir + "/trajectories").ok());
  const cv::Mat png = cv::imread(dir + "/trajectories.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 1000);
  EXPECT_EQ(png.rows, d->canvas.height_px());
  // Midway along each path's first leg: its colour (0.9 opaque over the corridor's fill).
  auto near_color = [&](sim::Vec2 p, const Color& c) {
    const Point px = d->ToPixel(p);
    return ColorDistance(png.at<cv::Vec3b>(static_cast<int>(std::lround(px.y)), static_cast<int>(std::lround(px.x))), c);
  };
  EXPECT_LE(near_color({4.0, 5.0}, kInformed), 30);
  EXPECT_LE(near_color({4.0, 5.2}, kOracle), 30);
  // Off the paths, in the middle of office2: the office fill, not a path colour.
  EXPECT_GT(near_color({14.0, 5.0}, kInformed), 60);
  std::filesystem::remove_all(dir);
}

TEST_F(BenchPlotFloorPlanTest, BadFiguresAreRefusedNamingTheLayer) {
  FloorPlanFigure no_world = Figure();
  no_world.world = nullptr;
  EXPECT_THAT(std::string(DrawFloorPlan(no_world).status().message()), HasSubstr("needs a world"));
  FloorPlanFigure nan = Figure();
  nan.layers[1].path[1].y = NAN;
  EXPECT_THAT(std::string(DrawFloorPlan(nan).status().message()), HasSubstr("path layer 'oracle': point 1 is not finite"));
  FloorPlanFigure unnamed = Figure();
  unnamed.layers[0].name.clear();
  EXPECT_THAT(std::string(DrawFloorPlan(unnamed).status().message()), HasSubstr("path layer 0 has no name"));
  FloorPlanFigure found = Figure();
  found.layers[0].found = sim::Vec2{INFINITY, 0};
  EXPECT_THAT(std::string(DrawFloorPlan(found).status().message()), HasSubstr("'informed': the found position"));
  EXPECT_THAT(std::string(DrawFloorPlan(Figure(), 50).status().message()), HasSubstr("width 50 px"));
}

}  // namespace
}  // namespace avs::bench::plot
