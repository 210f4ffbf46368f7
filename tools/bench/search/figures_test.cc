// avs-bench's figures: the bar chart from a summary (methods × map modes,
// lengths in metres, times in minutes, the method's colour where its bar is in
// the PNG), one episode's trajectories over the floor plan (only that episode,
// one layer per method), and clear errors for an empty summary or an unknown
// method.
#include "tools/bench/search/figures.h"

#include <filesystem>
#include <memory>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "tests/support/process.h"
#include "tools/sim/world/world_file.h"

namespace avs::bench {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TrialResult Trial(Method method, int placement, double trajectory_m, double time_s, bool found) {
  static const std::shared_ptr<const sim::World> world = [] {
    absl::StatusOr<sim::World> w = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
    EXPECT_TRUE(w.ok()) << w.status();
    return std::make_shared<const sim::World>(*std::move(w));
  }();
  TrialResult r;
  r.spec.method = method;
  r.spec.world = "three_rooms";
  r.spec.base_world = world;
  r.spec.target = "cereal_box";
  r.spec.start = world->robot_start();
  r.spec.placement_index = placement;
  r.spec.placement.on = "k_table";
  r.spec.seed = 100 + placement;
  r.target_position = {6.1, 2.55, 0.9};
  r.outcome = found ? "FOUND" : "TIMED_OUT";
  r.found = r.correct = found;
  if (found) r.found_position = std::array<double, 3>{6.12, 2.5, 0.9};
  r.trajectory_m = trajectory_m;
  r.time_s = time_s;
  r.trajectory = {{1.0, 5.0}, {7.5, 5.0}, {7.5, 3.0 + 0.1 * placement}};
  return r;
}

std::vector<TrialResult> Results() {
  std::vector<TrialResult> results;
  for (int k = 0; k < 3; ++k) {
    results.push_back(Trial(Method::kInformed, k, 20 + 2 * k, 300 + 30 * k, true));
    results.push_back(Trial(Method::kUninformed, k, 60 + 4 * k, 900 + 60 * k, k != 1));
    results.push_back(Trial(Method::kOracle, k, 8 + k, 30 + 3 * k, true));
  }
  return results;
}

TEST(BenchFiguresTest, BarChartFromTheSummary) {
  const std::vector<GroupSummary> groups = Summarize(Results());
  absl::StatusOr<plot::BarChart> chart = SummaryBarChart(groups, "quick");
  ASSERT_TRUE(chart.ok()) << chart.status();
  EXPECT_THAT(chart->categories, ElementsAre("informed", "uninformed", "oracle"));
  EXPECT_THAT(chart->series, ElementsAre("unknown map"));
  ASSERT_EQ(chart->panels.size(), 2u);
  const plot::Estimate& informed_length = chart->panels[0].values[0][0];
  EXPECT_EQ(informed_length.n, 3);
  EXPECT_DOUBLE_EQ(informed_length.mean, 22.0);
  const plot::Estimate& uninformed_time = chart->panels[1].values[1][0];
  EXPECT_EQ(uninformed_time.n, 2);  // successful trials only
  EXPECT_DOUBLE_EQ(uninformed_time.mean, (900.0 + 1020.0) / 2 / 60);  // minutes
  EXPECT_LT(chart->panels[1].values[2][0].ci_low, chart->panels[1].values[2][0].mean);
  EXPECT_EQ(chart->category_colors[2], MethodColor(Method::kOracle));

  const std::string dir = avs::testing::MakeTempDir();
  ASSERT_TRUE(WriteSummaryBars(groups, "quick", dir + "/bars").ok());
  ASSERT_TRUE(std::filesystem::exists(dir + "/bars.svg"));
  const cv::Mat png = cv::imread(dir + "/bars.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 960);
  EXPECT_EQ(png.rows, 440);
  // Where the uninformed trajectory bar is: its colour.
  absl::StatusOr<plot::BarChartDrawing> d = plot::DrawBarChart(*chart);
  ASSERT_TRUE(d.ok());
  const plot::DrawnBar& bar = d->bars[1];
  ASSERT_EQ(bar.category, 1);
  const cv::Vec3b px = png.at<cv::Vec3b>(static_cast<int>(bar.y + 0.8 * bar.height), static_cast<int>(bar.x + 0.2 * bar.width));
  const plot::Color c = MethodColor(Method::kUninformed);
  EXPECT_NEAR(px[2], c.r, 2);
  EXPECT_NEAR(px[1], c.g, 2);
  EXPECT_NEAR(px[0], c.b, 2);
  std::filesystem::remove_all(dir);
}

TEST(BenchFiguresTest, TrajectoriesOfOneEpisode) {
  const std::vector<TrialResult> results = Results();
  absl::StatusOr<plot::FloorPlanFigure> f = EpisodeTrajectoryFigure(results, 3);  // placement 1
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->layers.size(), 3u);
  EXPECT_EQ(f->layers[0].name, "informed");
  EXPECT_EQ(f->layers[2].name, "oracle");
  EXPECT_EQ(f->layers[2].color, MethodColor(Method::kOracle));
  EXPECT_NEAR(f->layers[0].path.back().y, 3.1, 1e-9);  // placement 1's paths only
  EXPECT_TRUE(f->layers[0].found.has_value());
  EXPECT_FALSE(f->layers[1].found.has_value());  // uninformed timed out there
  EXPECT_THAT(f->layers[1].note, HasSubstr("TIMED_OUT"));
  EXPECT_THAT(f->title, HasSubstr("three_rooms: cereal_box on k_table"));

  const std::string dir = avs::testing::MakeTempDir();
  ASSERT_TRUE(WriteEpisodeTrajectories(results, 0, dir + "/trajectories").ok());
  const cv::Mat png = cv::imread(dir + "/trajectories.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 1200);
  EXPECT_GT(std::filesystem::file_size(dir + "/trajectories.svg"), 1000u);
  std::filesystem::remove_all(dir);
}

TEST(BenchFiguresTest, BadInputsGiveClearErrors) {
  EXPECT_THAT(std::string(SummaryBarChart({}, "x").status().message()), HasSubstr("the summary has no groups"));
  std::vector<GroupSummary> groups = Summarize(Results());
  groups[1].method = "random_walk";
  EXPECT_THAT(std::string(SummaryBarChart(groups, "x").status().message()),
              HasSubstr("summary group 1: unknown method 'random_walk' (informed, uninformed, frontier, oracle)"));
  const std::string dir = avs::testing::MakeTempDir();
  EXPECT_FALSE(WriteSummaryBars({}, "x", dir + "/bars").ok());
  EXPECT_FALSE(std::filesystem::exists(dir + "/bars.svg"));
  EXPECT_FALSE(EpisodeTrajectoryFigure(Results(), 99).ok());
  std::vector<TrialResult> no_world = Results();
  no_world[0].spec.base_world = nullptr;
  EXPECT_THAT(std::string(EpisodeTrajectoryFigure(no_world, 0).status().message()), HasSubstr("no world"));
  EXPECT_FALSE(WriteSummaryBars(Summarize(Results()), "x", dir + "/no/such/dir/bars").ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace avs::bench
