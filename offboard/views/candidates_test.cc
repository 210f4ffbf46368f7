#include "offboard/views/candidates.h"

#include <cmath>
#include <set>
#include <utility>

#include "gtest/gtest.h"
#include "offboard/views/synthetic_room.h"

namespace avs::offboard::views {
namespace {

TEST(CandidatesTest, ViewsStandInReachableFreeSpaceAtCameraHeightWithEveryPanAndTilt) {
  const SyntheticRoom office = MakeCasOffice();
  const ReachableFn reachable = office.Reachability();
  CandidateOptions o;
  o.num_positions = 20;
  o.num_pans = 8;
  o.tilts_rad = {-0.6, -0.3, 0.0};
  auto views = SampleCandidateViews(office.bounds, reachable, o);
  ASSERT_TRUE(views.ok()) << views.status();
  ASSERT_EQ(views->size(), 20u * 8u * 3u);
  std::set<std::pair<double, double>> positions;
  std::set<double> yaws, tilts;
  for (const View& v : *views) {
    EXPECT_TRUE(office.Reachable(v.x_m, v.y_m)) << v.x_m << ", " << v.y_m;
    EXPECT_DOUBLE_EQ(v.z_m, 1.4);
    positions.insert({v.x_m, v.y_m});
    yaws.insert(v.yaw_rad);
    tilts.insert(v.tilt_rad);
  }
  EXPECT_EQ(positions.size(), 20u);
  EXPECT_EQ(yaws.size(), 8u);
  EXPECT_EQ(tilts.size(), 3u);
  // Headings 45° apart cover the full circle.
  const double first = *yaws.begin();
  for (double y : yaws) EXPECT_NEAR(std::remainder(y - first, kPi / 4), 0.0, 1e-9);
}

TEST(CandidatesTest, SameSeedSameViewsAndSeparationIsRespected) {
  const SyntheticRoom office = MakeCasOffice();
  const ReachableFn reachable = office.Reachability();
  CandidateOptions o;
  o.num_positions = 10;
  o.min_separation_m = 0.5;
  auto a = SampleCandidateViews(office.bounds, reachable, o);
  auto b = SampleCandidateViews(office.bounds, reachable, o);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  for (size_t i = 0; i < a->size(); ++i) EXPECT_EQ((*a)[i].x_m, (*b)[i].x_m);
  const size_t per_position = static_cast<size_t>(o.num_pans) * o.tilts_rad.size();
  for (size_t i = 0; i < a->size(); i += per_position) {
    for (size_t j = i + per_position; j < a->size(); j += per_position) {
      EXPECT_GE(std::hypot((*a)[i].x_m - (*a)[j].x_m, (*a)[i].y_m - (*a)[j].y_m), 0.5);
    }
  }
  o.seed = 2;
  auto c = SampleCandidateViews(office.bounds, reachable, o);
  ASSERT_TRUE(c.ok());
  EXPECT_NE((*a)[0].x_m, (*c)[0].x_m);
}

TEST(CandidatesTest, BadInputsAreErrors) {
  const SyntheticRoom office = MakeCasOffice();
  const ReachableFn reachable = office.Reachability();
  const auto nowhere = [](double, double) { return false; };
  CandidateOptions few;
  few.max_attempts = 500;
  EXPECT_EQ(SampleCandidateViews(office.bounds, nowhere, few).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(SampleCandidateViews(office.bounds, ReachableFn{}).status().code(), absl::StatusCode::kInvalidArgument);
  CandidateOptions zero;
  zero.num_positions = 0;
  EXPECT_EQ(SampleCandidateViews(office.bounds, reachable, zero).status().code(), absl::StatusCode::kInvalidArgument);
  CandidateOptions vertical;
  vertical.tilts_rad = {kPi / 2};
  EXPECT_EQ(SampleCandidateViews(office.bounds, reachable, vertical).status().code(),
            absl::StatusCode::kInvalidArgument);
  RoomBounds nan_bounds = office.bounds;
  nan_bounds.polygon[1].x_m = std::nan("");
  EXPECT_EQ(SampleCandidateViews(nan_bounds, reachable).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace avs::offboard::views
