#include "offboard/mapping/scan_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "offboard/mapping/laser_scan.h"
#include "offboard/mapping/mapper.h"
#include "offboard/mapping/mapping_test_support.h"

namespace avs::offboard::mapping {
namespace {

using testing::CasFloor;
using testing::FromSim;
using testing::ToSim;

constexpr double kDeg = M_PI / 180.0;

// Robot poses clear of obstacles, spread over cas_floor.
std::vector<Pose2> FreePoses(int n, uint64_t seed) {
  const sim::World& world = CasFloor();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(world.bounds().min.x, world.bounds().max.x);
  std::uniform_real_distribution<double> y(world.bounds().min.y, world.bounds().max.y);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  std::vector<Pose2> poses;
  while (static_cast<int>(poses.size()) < n) {
    const Vec2 p{x(rng), y(rng)};
    if (world.RoomAt(ToSim(p)) < 0 || world.obstacles().CircleCollision(ToSim(p), 0.3, {0.0, 1.5})) continue;
    poses.push_back({p, yaw(rng)});
  }
  return poses;
}

ScanPoints PointsAt(sim::LaserSim* laser, const Pose2& X_map_base) {
  return ScanToPoints(FromSim(laser->Scan(CasFloor(), {ToSim(X_map_base.p), X_map_base.yaw_rad}, 0.0)), 4.0);
}

// The map the mapper would build with perfect poses: scans from 600 poses
// inserted at their true pose.
const OccupancyGrid& MapFromTruePoses() {
  static const OccupancyGrid* map = [] {
    auto* grid = new OccupancyGrid(*OccupancyGrid::Create(GridOptions{}));
    sim::LaserSim laser(sim::LaserOptions{}, 99);
    for (const Pose2& X : FreePoses(600, 77)) {
      EXPECT_TRUE(InsertScan(X, FromSim(sim::LaserMount{}.X_base_laser).p, PointsAt(&laser, X), grid).ok());
    }
    return grid;
  }();
  return *map;
}

struct Errors {
  double rms_m = 0.0;
  double max_m = 0.0;
  double max_yaw_rad = 0.0;
  int matched = 0;
};

// Matches fresh scans (other noise) at `n` poses, predicted off by up to
// ±offset_m and ±turn_rad.
Errors MatchAtRandomPoses(ScanMatcher* matcher, int n, double offset_m, double turn_rad) {
  sim::LaserSim laser(sim::LaserOptions{}, 3);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> offset(-offset_m, offset_m);
  std::uniform_real_distribution<double> turn(-turn_rad, turn_rad);
  Errors e;
  double sum_sq = 0.0;
  for (const Pose2& truth : FreePoses(n, 5)) {
    const Pose2 predicted{truth.p + Vec2{offset(rng), offset(rng)}, truth.yaw_rad + turn(rng)};
    const MatchResult m = matcher->Match(MapFromTruePoses(), predicted, PointsAt(&laser, truth).hits_base);
    EXPECT_EQ(m.outcome, MatchOutcome::kMatched) << ToString(truth) << " score " << m.score;
    if (m.outcome != MatchOutcome::kMatched) continue;
    ++e.matched;
    const double d = Norm(m.X_map_base.p - truth.p);
    sum_sq += d * d;
    e.max_m = std::max(e.max_m, d);
    e.max_yaw_rad = std::max(e.max_yaw_rad, std::fabs(WrapAngle(m.X_map_base.yaw_rad - truth.yaw_rad)));
  }
  e.rms_m = std::sqrt(sum_sq / std::max(1, e.matched));
  std::printf("%d matched: rms %.4f m, max %.4f m, max yaw error %.3f deg\n", e.matched, e.rms_m, e.max_m,
              e.max_yaw_rad / kDeg);
  return e;
}

TEST(ScanMatcherTest, RecoversPosesFifteenCentimetresAndSixDegreesOff) {
  // The prior would hold the pose towards the (deliberately wrong) prediction.
  ScanMatcherOptions options;
  options.translation_prior_weight = 0.0;
  options.rotation_prior_weight = 0.0;
  ScanMatcher matcher = *ScanMatcher::Create(options);
  const Errors e = MatchAtRandomPoses(&matcher, 200, 0.15, 6 * kDeg);
  EXPECT_EQ(e.matched, 200);
  EXPECT_LT(e.rms_m, 0.01);
  EXPECT_LT(e.max_m, 0.03);
  EXPECT_LT(e.max_yaw_rad, 0.6 * kDeg);
}

TEST(ScanMatcherTest, DefaultsAreAccurateFromAnOdometryGradePrediction) {
  ScanMatcher matcher = *ScanMatcher::Create(ScanMatcherOptions{});
  const Errors e = MatchAtRandomPoses(&matcher, 200, 0.01, 0.5 * kDeg);
  EXPECT_EQ(e.matched, 200);
  EXPECT_LT(e.rms_m, 0.008);
  EXPECT_LT(e.max_yaw_rad, 0.6 * kDeg);
}

TEST(ScanMatcherTest, RejectsAScanFromElsewhere) {
  ScanMatcher matcher = *ScanMatcher::Create(ScanMatcherOptions{});
  sim::LaserSim laser(sim::LaserOptions{}, 4);
  // Taken in the kitchen, predicted in the middle of the meeting room.
  const std::vector<Vec2> points = PointsAt(&laser, {{30.0, 10.5}, 0.3}).hits_base;
  const MatchResult m = matcher.Match(MapFromTruePoses(), {{16.5, 4.2}, 0.3}, points);
  EXPECT_EQ(m.outcome, MatchOutcome::kLowScore) << "score " << m.score;
  EXPECT_LT(m.score, ScanMatcherOptions{}.min_score);
  EXPECT_EQ(m.X_map_base.p, (Vec2{16.5, 4.2}));  // the prediction, unchanged
}

TEST(ScanMatcherTest, SkipsWhenTheMapDoesNotOverlapTheScan) {
  ScanMatcher matcher = *ScanMatcher::Create(ScanMatcherOptions{});
  sim::LaserSim laser(sim::LaserOptions{}, 4);
  const std::vector<Vec2> points = PointsAt(&laser, {{3.0, 6.0}, 0.0}).hits_base;
  const OccupancyGrid empty = *OccupancyGrid::Create(GridOptions{});
  MatchResult m = matcher.Match(empty, {{3.0, 6.0}, 0.0}, points);
  EXPECT_EQ(m.outcome, MatchOutcome::kNoOverlap);
  EXPECT_EQ(m.points_observed, 0);
  EXPECT_GT(m.points, 100);
  // Far outside the mapped floor.
  m = matcher.Match(MapFromTruePoses(), {{80.0, 80.0}, 0.0}, points);
  EXPECT_EQ(m.outcome, MatchOutcome::kNoOverlap);
  // No points at all, and non-finite points, are not an error either.
  EXPECT_EQ(matcher.Match(MapFromTruePoses(), {{3.0, 6.0}, 0.0}, {}).outcome, MatchOutcome::kNoOverlap);
  EXPECT_EQ(matcher.Match(MapFromTruePoses(), {{3.0, 6.0}, 0.0}, {{NAN, 1.0}, {INFINITY, 0.0}}).outcome,
            MatchOutcome::kNoOverlap);
}

TEST(ScanMatcherTest, OptionsAreValidated) {
  ScanMatcherOptions o;
  o.linear_window_m = -1;
  EXPECT_FALSE(ScanMatcher::Create(o).ok());
  o = {};
  o.min_score = 1.5;
  EXPECT_FALSE(ScanMatcher::Create(o).ok());
  o = {};
  o.score_sigma_m = NAN;
  absl::StatusOr<ScanMatcher> m = ScanMatcher::Create(o);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("score_sigma_m"), std::string::npos) << m.status();
}

}  // namespace
}  // namespace avs::offboard::mapping
