#include "offboard/views/greedy_selection.h"

#include <cmath>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "offboard/views/candidates.h"
#include "offboard/views/views_test_util.h"

namespace avs::offboard::views {
namespace {

using fixtures::MappedRoom;

// Straight-line driving at 0.5 m/s plus turning at 1 rad/s.
double DriveTime(const Pose2& a, const Pose2& b) {
  return std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / 0.5 + std::abs(std::remainder(b.yaw_rad - a.yaw_rad, 2 * kPi));
}

struct Scored {
  std::vector<View> candidates;
  std::vector<ViewCoverage> coverage;
};

Scored SampleAndScore(const MappedRoom& room, const TargetDistribution& d, int positions) {
  CandidateOptions o;
  o.num_positions = positions;
  const ReachableFn reachable = room.room.Reachability();
  Scored s;
  s.candidates = SampleCandidateViews(room.room.bounds, reachable, o).value();
  s.coverage = ScoreViews(*room.tree, d, s.candidates, CameraModel{}).value();
  return s;
}

// An 8 m x 4 m room with two equal tables at its west and east ends.
const MappedRoom& TwoTableRoom() {
  static const MappedRoom* r = [] {
    auto* m = new MappedRoom{MakeRectangularRoom(0.0, 0.0, 8.0, 4.0), nullptr};
    AddTable(&m->room, "west_table", 1.5, 3.0, 1.2, 0.8, 0.75);
    AddTable(&m->room, "east_table", 6.5, 3.0, 1.2, 0.8, 0.75);
    const std::vector<Point2> survey = {{0.6, 2.0}, {2.4, 2.0}, {1.5, 1.0}, {4.0, 2.0},
                                        {5.6, 2.0}, {7.4, 2.0}, {6.5, 1.0}};
    m->tree = MapSyntheticRoom(m->room, survey).value();
    return m;
  }();
  return *r;
}

double TableShare(const TargetDistribution& d, const ViewCoverage& v, double table_x) {
  double w = 0.0;
  for (uint32_t i : v.targets) {
    const TargetCell& c = d.cells()[i];
    if (c.kind == TargetKind::kSupport && std::abs(c.aim_m.x() - table_x) < 0.6) w += c.weight;
  }
  return w;
}

TEST(GreedySelectionTest, ReachesTheThresholdWithFewViewsInATableRoom) {
  const MappedRoom& room = fixtures::TableRoom();
  const TargetDistribution d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.7).value();
  const Scored s = SampleAndScore(room, d, 42);
  const Pose2 start{1.0, 1.0, 0.0};
  // The table top (about 70 % of the mass) takes a few views; the last 10 % are thin slices of
  // floor and wall that each view sees within its 2 m range.
  for (const auto& [threshold, max_views] : {std::pair{0.8, 4u}, std::pair{0.9, 20u}}) {
    GreedyOptions o;
    o.coverage_threshold = threshold;
    auto plan = SelectViewsGreedy(s.candidates, s.coverage, d, start, DriveTime, o);
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_TRUE(plan->reached_threshold()) << StopReasonName(plan->stop_reason) << " at " << plan->covered_fraction;
    EXPECT_GE(plan->covered_fraction, threshold);
    EXPECT_LE(plan->views.size(), max_views) << "threshold " << threshold;
    // The first view looks at the table: it carries most of the probability.
    EXPECT_GT(fixtures::CoveredTableTopWeight(d, s.coverage[plan->views.front().candidate]),
              0.5 * fixtures::TableTopWeight(d));
    double cumulative = 0.0, cost = 0.0;
    Pose2 here = start;
    for (const PlannedView& v : plan->views) {
      cumulative += v.gain;
      EXPECT_NEAR(v.covered_fraction, cumulative, 1e-9);
      EXPECT_GT(v.gain, 0.0);
      EXPECT_LE(v.gain, v.view_weight + 1e-12);
      EXPECT_NEAR(v.travel_cost_s, DriveTime(here, RobotPoseForView(v.view)), 1e-9);
      EXPECT_NEAR(v.cost_s, v.travel_cost_s + o.processing_time_s, 1e-9);
      cost += v.cost_s;
      here = RobotPoseForView(v.view);
    }
    EXPECT_NEAR(plan->total_cost_s, cost, 1e-9);
  }
}

TEST(GreedySelectionTest, WithoutTravelCostGainsFollowEquation4AndNeverIncrease) {
  const MappedRoom& room = fixtures::TableRoom();
  const TargetDistribution d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.7).value();
  const Scored s = SampleAndScore(room, d, 42);
  auto plan = SelectViewsGreedy(s.candidates, s.coverage, d, Pose2{}, [](const Pose2&, const Pose2&) { return 0.0; });
  ASSERT_TRUE(plan.ok());
  ASSERT_GE(plan->views.size(), 2u);
  // The first pick is the argmax of eq. (4).
  double best = 0.0;
  for (const ViewCoverage& c : s.coverage) best = std::max(best, c.weight);
  EXPECT_NEAR(plan->views.front().view_weight, best, 1e-12);
  for (size_t k = 1; k < plan->views.size(); ++k) EXPECT_LE(plan->views[k].gain, plan->views[k - 1].gain + 1e-12);
}

TEST(GreedySelectionTest, VisitsTheNearTableFirst) {
  const MappedRoom& room = TwoTableRoom();
  const TargetDistribution d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.5).value();
  const Scored s = SampleAndScore(room, d, 60);
  for (const auto& [start_x, near_x, far_x] : {std::tuple{0.8, 1.5, 6.5}, std::tuple{7.2, 6.5, 1.5}}) {
    auto plan = SelectViewsGreedy(s.candidates, s.coverage, d, Pose2{start_x, 1.0, kPi / 2}, DriveTime);
    ASSERT_TRUE(plan.ok()) << plan.status();
    ASSERT_GE(plan->views.size(), 2u);
    const ViewCoverage& first = s.coverage[plan->views.front().candidate];
    EXPECT_GT(TableShare(d, first, near_x), 0.0) << "start x " << start_x;
    EXPECT_DOUBLE_EQ(TableShare(d, first, far_x), 0.0) << "start x " << start_x;
    // Both tables are covered in the end.
    double near = 0.0, far = 0.0;
    for (const PlannedView& v : plan->views) {
      near += TableShare(d, s.coverage[v.candidate], near_x);
      far += TableShare(d, s.coverage[v.candidate], far_x);
    }
    EXPECT_GT(near, 0.0);
    EXPECT_GT(far, 0.0);
  }
}

TEST(GreedySelectionTest, StopsAtTheViewCapAndSkipsUnreachableViews) {
  const MappedRoom& room = fixtures::TableRoom();
  const TargetDistribution d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.7).value();
  const Scored s = SampleAndScore(room, d, 42);
  GreedyOptions capped;
  capped.max_views = 2;
  auto plan = SelectViewsGreedy(s.candidates, s.coverage, d, Pose2{}, DriveTime, capped);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->views.size(), 2u);
  EXPECT_EQ(plan->stop_reason, StopReason::kViewCap);
  // Only views west of x = 2 can be reached: all picks are there.
  const auto west_only = [](const Pose2& a, const Pose2& b) {
    return b.x_m < 2.0 ? DriveTime(a, b) : std::numeric_limits<double>::infinity();
  };
  auto west = SelectViewsGreedy(s.candidates, s.coverage, d, Pose2{}, west_only);
  ASSERT_TRUE(west.ok());
  ASSERT_FALSE(west->views.empty());
  for (const PlannedView& v : west->views) EXPECT_LT(v.view.x_m, 2.0);
}

TEST(GreedySelectionTest, BadInputsAreErrors) {
  const MappedRoom& room = fixtures::TableRoom();
  const TargetDistribution d = SpreadObjectProbability(*room.tree, room.room.bounds, 0.7).value();
  const Scored s = SampleAndScore(room, d, 4);
  EXPECT_EQ(SelectViewsGreedy({}, {}, d, Pose2{}, DriveTime).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SelectViewsGreedy(s.candidates, std::span(s.coverage).first(1), d, Pose2{}, DriveTime).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SelectViewsGreedy(s.candidates, s.coverage, d, Pose2{std::nan(""), 0, 0}, DriveTime).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SelectViewsGreedy(s.candidates, s.coverage, d, Pose2{}, TravelCostFn{}).status().code(),
            absl::StatusCode::kInvalidArgument);
  auto nan_cost =
      SelectViewsGreedy(s.candidates, s.coverage, d, Pose2{}, [](const Pose2&, const Pose2&) { return std::nan(""); });
  EXPECT_EQ(nan_cost.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(nan_cost.status().message().find("travel cost to candidate"), std::string::npos);
  GreedyOptions bad;
  bad.coverage_threshold = 0.0;
  EXPECT_EQ(SelectViewsGreedy(s.candidates, s.coverage, d, Pose2{}, DriveTime, bad).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::vector<ViewCoverage> wrong = s.coverage;
  wrong[0].targets.push_back(static_cast<uint32_t>(d.cells().size()));
  EXPECT_EQ(SelectViewsGreedy(s.candidates, wrong, d, Pose2{}, DriveTime).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace avs::offboard::views
