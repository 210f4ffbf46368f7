#include "offboard/views/view_planner.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"
#include "offboard/views/sensor_update.h"
#include "offboard/views/views_test_util.h"

namespace avs::offboard::views {
namespace {

double DriveTime(const Pose2& a, const Pose2& b) { return std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / 0.5; }

// CALCULATEVIEWS in cas_floor's office_01, then processing the views without a detection: β
// climbs towards the covered share and the remaining mass moves to what the views did not see.
TEST(ViewPlannerTest, PlansAnOfficeAndProcessingTheViewsSearchesIt) {
  const auto& office = fixtures::CasOffice();
  TargetDistribution d = SpreadObjectProbability(*office.tree, office.room.bounds, 0.4).value();
  const ReachableFn reachable = office.room.Reachability();
  const Pose2 door{0.8, 7.4, kPi / 2};
  ViewPlannerOptions options;
  auto r = PlanViews(*office.tree, d, office.room.bounds, door, reachable, DriveTime, options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->num_candidates, 42 * 8 * 3);
  const ViewPlan& plan = r->plan;
  EXPECT_TRUE(plan.reached_threshold()) << StopReasonName(plan.stop_reason) << " " << plan.covered_fraction;
  EXPECT_LE(plan.views.size(), 20u);
  for (const PlannedView& v : plan.views) {
    EXPECT_TRUE(office.room.Reachable(v.view.x_m, v.view.y_m));
    EXPECT_DOUBLE_EQ(v.view.z_m, 1.4);
  }
  // Both desks are looked at.
  int desk_a = 0, desk_b = 0;
  for (const PlannedView& v : plan.views) {
    const ViewCoverage c = ScoreViews(*office.tree, d, std::span(&v.view, 1), options.camera).value()[0];
    for (uint32_t i : c.targets) {
      const TargetCell& cell = d.cells()[i];
      if (cell.kind != TargetKind::kSupport || std::abs(cell.aim_m.z() - 0.85) > 0.02) continue;
      if (std::abs(cell.aim_m.x() - 1.15) < 0.8 && cell.aim_m.y() > 11.1) ++desk_a;
      if (std::abs(cell.aim_m.x() - 3.35) < 0.8 && cell.aim_m.y() > 11.1) ++desk_b;
    }
  }
  EXPECT_GT(desk_a, 20);
  EXPECT_GT(desk_b, 20);

  double beta = 0.0;
  for (const PlannedView& v : plan.views) {
    auto u = ApplyMissedView(*office.tree, v.view, options.camera, SensorModel{}, &d);
    ASSERT_TRUE(u.ok()) << u.status();
    EXPECT_GT(u->beta, beta);
    beta = u->beta;
  }
  // With a 10 % miss rate, covering >= 90 % of the mass removes most of it.
  EXPECT_GT(beta, 0.75);
  EXPECT_LT(beta, 1.0);
  // Replanning on the updated distribution still works and finds what is left.
  auto again = PlanViews(*office.tree, d, office.room.bounds, door, reachable, DriveTime, options);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_FALSE(again->plan.views.empty());
}

TEST(ViewPlannerTest, BadInputsAreErrors) {
  const auto& office = fixtures::CasOffice();
  const TargetDistribution d = SpreadObjectProbability(*office.tree, office.room.bounds, 0.4).value();
  const ReachableFn reachable = office.room.Reachability();
  EXPECT_EQ(
      PlanViews(*office.tree, d, office.room.bounds, Pose2{std::nan(""), 7.4, 0}, reachable, DriveTime).status().code(),
      absl::StatusCode::kInvalidArgument);
  const auto nowhere = [](double, double) { return false; };
  ViewPlannerOptions few;
  few.candidates.max_attempts = 200;
  EXPECT_EQ(PlanViews(*office.tree, d, office.room.bounds, Pose2{0.8, 7.4, 0}, nowhere, DriveTime, few).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(
      PlanViews(*office.tree, d, office.room.bounds, Pose2{0.8, 7.4, 0}, reachable, TravelCostFn{}).status().code(),
      absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace avs::offboard::views
