#include "offboard/mapping/mapper.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "offboard/mapping/laser_scan.h"
#include "offboard/mapping/mapping_test_support.h"

namespace avs::offboard::mapping {
namespace {

using testing::CasFloor;
using testing::FromSim;
using ::testing::HasSubstr;
using testing::ToSim;

LaserScanSample ScanAt(sim::LaserSim* laser, const Pose2& X_map_base, double stamp_s) {
  return FromSim(laser->Scan(CasFloor(), {ToSim(X_map_base.p), X_map_base.yaw_rad}, stamp_s));
}

LaserScanSample SmallScan() {
  LaserScanSample s;
  s.angle_min_rad = -0.5;
  s.angle_increment_rad = 0.25;
  s.angle_max_rad = 0.5;
  s.range_min_m = 0.02;
  s.range_max_m = 5.6;
  s.ranges_m = {1.0f, 1.1f, 1.2f, 1.3f, 1.4f};
  return s;
}

TEST(LaserScanTest, ValidationSaysWhatIsWrong) {
  EXPECT_TRUE(ValidateScan(SmallScan()).ok());
  auto message = [](const LaserScanSample& s, int expected = 0) {
    return std::string(ValidateScan(s, expected).message());
  };
  LaserScanSample s = SmallScan();
  s.ranges_m[3] = NAN;
  EXPECT_THAT(message(s), HasSubstr("ranges[3] is NaN"));
  s = SmallScan();
  s.ranges_m.push_back(1.0f);
  s.ranges_m.push_back(1.0f);
  EXPECT_THAT(message(s), HasSubstr("7 ranges, but angle_min"));
  EXPECT_THAT(message(SmallScan(), 667), HasSubstr("5 ranges, this laser's scans have 667"));
  s = SmallScan();
  s.angle_increment_rad = 0.0;
  EXPECT_THAT(message(s), HasSubstr("angle_increment is 0"));
  s = SmallScan();
  s.range_max_m = 0.01;
  EXPECT_THAT(message(s), HasSubstr("range interval"));
  s = SmallScan();
  s.X_base_laser.yaw_rad = INFINITY;
  EXPECT_THAT(message(s), HasSubstr("sensor pose"));
  s = SmallScan();
  s.stamp_s = NAN;
  EXPECT_THAT(message(s), HasSubstr("stamp"));
  s = SmallScan();
  s.ranges_m.clear();
  EXPECT_THAT(message(s), HasSubstr("no ranges"));
  s = SmallScan();
  s.angle_min_rad = -4;
  s.angle_max_rad = 4;
  s.angle_increment_rad = 0.5;
  EXPECT_THAT(message(s), HasSubstr("full turn"));
  // Infinite ranges are legal (REP-117).
  s = SmallScan();
  s.ranges_m[0] = std::numeric_limits<float>::infinity();
  s.ranges_m[1] = -std::numeric_limits<float>::infinity();
  EXPECT_TRUE(ValidateScan(s).ok());
}

TEST(LaserScanTest, PointsAreInTheBaseFrame) {
  LaserScanSample s = SmallScan();
  s.X_base_laser = {{0.2, 0.1}, M_PI / 2};
  s.ranges_m = {0.01f, -std::numeric_limits<float>::infinity(), 2.0f, 6.0f, std::numeric_limits<float>::infinity()};
  const ScanPoints p = ScanToPoints(s, 3.0);
  ASSERT_EQ(p.hits_base.size(), 1u);         // 0.01 < range_min and -inf are dropped
  EXPECT_NEAR(p.hits_base[0].x, 0.2, 1e-9);  // straight ahead of the laser = +y of the base
  EXPECT_NEAR(p.hits_base[0].y, 2.1, 1e-9);
  EXPECT_EQ(p.no_return_base.size(), 2u);
}

class MapperTest : public ::testing::Test {
 protected:
  MapperOptions Options() const {
    MapperOptions o;
    o.initial_X_map_odom = FromSim(CasFloor().robot_start());
    return o;
  }
  sim::LaserSim laser_{sim::LaserOptions{}, 21};
};

TEST_F(MapperTest, RejectsAndCountsBadInputWithoutChangingAnything) {
  Mapper mapper = *Mapper::Create(Options());
  // A scan before any odometry.
  EXPECT_EQ(mapper.AddScan(ScanAt(&laser_, {{1, 6}, 0}, 0.0)).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(mapper.stats().scans_rejected_no_odometry, 1u);

  EXPECT_EQ(mapper.AddOdometry({NAN, {}}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(mapper.AddOdometry({0.0, {{0, INFINITY}, 0}}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(mapper.stats().odometry_rejected_invalid, 2u);
  ASSERT_TRUE(mapper.AddOdometry({1.0, {}}).ok());
  EXPECT_EQ(mapper.AddOdometry({1.0, {}}).code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(mapper.AddOdometry({0.5, {}}).code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(mapper.stats().odometry_rejected_out_of_order, 2u);

  LaserScanSample nan_scan = ScanAt(&laser_, FromSim(CasFloor().robot_start()), 1.0);
  nan_scan.ranges_m[100] = NAN;
  EXPECT_EQ(mapper.AddScan(nan_scan).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(mapper.grid().revision(), 0u);  // nothing inserted

  ASSERT_TRUE(mapper.AddScan(ScanAt(&laser_, FromSim(CasFloor().robot_start()), 1.0)).ok());
  const uint64_t revision = mapper.grid().revision();
  // Same stamp again, and an older one.
  EXPECT_EQ(mapper.AddScan(ScanAt(&laser_, FromSim(CasFloor().robot_start()), 1.0)).status().code(),
            absl::StatusCode::kOutOfRange);
  // A scan with another ray count than this laser's.
  LaserScanSample short_scan = SmallScan();
  short_scan.stamp_s = 1.05;
  EXPECT_THAT(mapper.AddScan(short_scan).status().message(), HasSubstr("this laser's scans have 667"));
  // Too far ahead of the odometry.
  EXPECT_EQ(mapper.AddScan(ScanAt(&laser_, FromSim(CasFloor().robot_start()), 5.0)).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(mapper.grid().revision(), revision);

  const MapperStats& s = mapper.stats();
  EXPECT_EQ(s.scans_rejected_invalid, 2u);
  EXPECT_EQ(s.scans_rejected_out_of_order, 1u);
  EXPECT_EQ(s.scans_rejected_no_odometry, 2u);
  EXPECT_EQ(s.scans_processed, 1u);
  EXPECT_EQ(s.scans_inserted, 1u);
  EXPECT_EQ(s.odometry_accepted, 1u);
}

TEST_F(MapperTest, InterpolatesOdometryAtTheScanStamp) {
  Mapper mapper = *Mapper::Create(Options());
  ASSERT_TRUE(mapper.AddOdometry({10.0, {{0.0, 0.0}, 0.0}}).ok());
  ASSERT_TRUE(mapper.AddOdometry({11.0, {{1.0, 0.0}, 0.2}}).ok());
  // The scan is taken where the robot really is at 10.25 s.
  const Pose2 X_map_base = FromSim(CasFloor().robot_start()) * Pose2{{0.25, 0.0}, 0.05};
  absl::StatusOr<ScanUpdate> u = mapper.AddScan(ScanAt(&laser_, X_map_base, 10.25));
  ASSERT_TRUE(u.ok()) << u.status();
  EXPECT_NEAR(u->X_odom_base.p.x, 0.25, 1e-12);
  EXPECT_NEAR(u->X_odom_base.yaw_rad, 0.05, 1e-12);
  EXPECT_EQ(u->match.outcome, MatchOutcome::kNoOverlap);  // the first scan
  EXPECT_TRUE(u->inserted);
  // Older than the buffered odometry.
  EXPECT_EQ(mapper.AddOdometry({12.0, {{2.0, 0.0}, 0.0}}).code(), absl::StatusCode::kOk);
}

// Odometry that overestimates distance by 5 % and drifts 1.1°/m to the left,
// driving 3 m through the kitchen: the published map→odom absorbs the error so
// X_map_odom · X_odom_base stays on the truth.
TEST_F(MapperTest, PublishesMapToOdomThatCorrectsBiasedOdometry) {
  const Pose2 start{{27.9, 7.7}, 0.0};
  MapperOptions o = Options();
  o.initial_X_map_odom = start;
  Mapper mapper = *Mapper::Create(o);
  Pose2 odom;  // X_odom_base as the biased wheels report it
  double worst_odometry = 0.0, worst_corrected = 0.0, worst_yaw = 0.0;
  for (int k = 0; k <= 70; ++k) {  // 0.5 m/s, 10 Hz
    const double t = 0.1 * k;
    const Pose2 truth = start * Pose2{{0.05 * k, 0.0}, 0.0};
    if (k > 0) odom = odom * Pose2{{0.0525, 0.0}, 0.001};
    ASSERT_TRUE(mapper.AddOdometry({t, odom}).ok());
    absl::StatusOr<ScanUpdate> u = mapper.AddScan(ScanAt(&laser_, truth, t));
    ASSERT_TRUE(u.ok()) << u.status();
    // The published transform and the corrected pose agree.
    const Pose2 composed = u->map_to_odom.X_map_odom * u->X_odom_base;
    EXPECT_NEAR(Norm(composed.p - u->X_map_base.p), 0.0, 1e-9);
    EXPECT_NEAR(WrapAngle(composed.yaw_rad - u->X_map_base.yaw_rad), 0.0, 1e-12);
    EXPECT_EQ(u->map_to_odom.stamp_s, t);
    worst_odometry = std::max(worst_odometry, Norm((start * odom).p - truth.p));
    worst_corrected = std::max(worst_corrected, Norm(u->X_map_base.p - truth.p));
    worst_yaw = std::max(worst_yaw, std::fabs(WrapAngle(u->X_map_base.yaw_rad - truth.yaw_rad)));
  }
  EXPECT_GT(worst_odometry, 0.2);
  EXPECT_LT(worst_corrected, 0.04);
  EXPECT_LT(worst_yaw, 1.0 * M_PI / 180);  // odometry ends 4° off
  ASSERT_TRUE(mapper.LatestX_map_base().has_value());
  EXPECT_LT(Norm(mapper.LatestX_map_base()->p - (start * Pose2{{3.5, 0.0}, 0.0}).p), 0.04);
  EXPECT_EQ(mapper.stats().matches_accepted, 70u);
  // The motion filter: one scan in every 0.4 m of travel is written into the map.
  EXPECT_LT(mapper.stats().scans_inserted, 15u);
  EXPECT_EQ(mapper.stats().scans_inserted + mapper.stats().scans_not_inserted_motion_filter, 71u);
}

TEST_F(MapperTest, RejectsAMatchThatDoesNotFitAndKeepsTheMapClean) {
  Mapper mapper = *Mapper::Create(Options());
  const Pose2 start = FromSim(CasFloor().robot_start());
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(mapper.AddOdometry({0.1 * k, {}}).ok());
    ASSERT_TRUE(mapper.AddScan(ScanAt(&laser_, start, 0.1 * k)).ok());
  }
  const Pose2 X_map_odom = mapper.map_to_odom().X_map_odom;
  const uint64_t revision = mapper.grid().revision();
  // The robot is carried off into the kitchen; odometry notices nothing.
  ASSERT_TRUE(mapper.AddOdometry({0.5, {}}).ok());
  absl::StatusOr<ScanUpdate> u = mapper.AddScan(ScanAt(&laser_, {{30.0, 10.0}, 1.0}, 0.5));
  ASSERT_TRUE(u.ok()) << u.status();
  EXPECT_EQ(u->match.outcome, MatchOutcome::kLowScore);
  EXPECT_FALSE(u->inserted);
  EXPECT_EQ(mapper.grid().revision(), revision);
  EXPECT_EQ(mapper.map_to_odom().X_map_odom.p, X_map_odom.p);
  EXPECT_EQ(mapper.stats().matches_rejected_low_score, 1u);
}

TEST_F(MapperTest, LocalisesInAKnownMapWithoutChangingIt) {
  // The known map: a ground-truth raster of the floor.
  OccupancyGrid known = testing::RasterizeWorld(CasFloor(), GridOptions{});
  const uint64_t revision = known.revision();
  MapperOptions o = Options();
  o.update_map = false;
  const Pose2 start = FromSim(CasFloor().robot_start());
  o.initial_X_map_odom = start * Pose2{{0.12, -0.08}, 0.04};  // a rough initial guess
  Mapper mapper = *Mapper::Create(o, std::move(known));
  double error = 1.0;
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(mapper.AddOdometry({0.1 * k, {}}).ok());
    absl::StatusOr<ScanUpdate> u = mapper.AddScan(ScanAt(&laser_, start, 0.1 * k));
    ASSERT_TRUE(u.ok()) << u.status();
    EXPECT_FALSE(u->inserted);
    error = Norm(u->X_map_base.p - start.p);
  }
  EXPECT_LT(error, 0.03);
  EXPECT_EQ(mapper.grid().revision(), revision);
}

TEST_F(MapperTest, KnowsThatACorridorPinsItsPoseDownOnlyAcross) {
  Mapper mapper = *Mapper::Create(Options());
  const Pose2 start = FromSim(CasFloor().robot_start());
  ScanUpdate last;
  for (int k = 0; k <= 30; ++k) {
    const Pose2 odom{{0.05 * k, 0.0}, 0.0};
    ASSERT_TRUE(mapper.AddOdometry({0.1 * k, odom}).ok());
    absl::StatusOr<ScanUpdate> u = mapper.AddScan(ScanAt(&laser_, start * odom, 0.1 * k));
    ASSERT_TRUE(u.ok()) << u.status();
    last = *u;
  }
  // Along the corridor (x) the pose is less certain than across it (y).
  const Matrix3& P = last.covariance;
  EXPECT_GT(P[0], 2 * P[4]) << "var x " << P[0] << ", var y " << P[4];
  EXPECT_GT(P[4], 0.0);
  EXPECT_GT(P[8], 0.0);
  EXPECT_LT(std::sqrt(P[0]), 0.05);
}

TEST_F(MapperTest, CountsScansThatWouldOutgrowTheMap) {
  MapperOptions o = Options();
  o.grid.max_extent_m = 4.0;  // the laser reaches 5.6 m
  Mapper mapper = *Mapper::Create(o);
  ASSERT_TRUE(mapper.AddOdometry({0.0, {}}).ok());
  absl::StatusOr<ScanUpdate> u = mapper.AddScan(ScanAt(&laser_, FromSim(CasFloor().robot_start()), 0.0));
  EXPECT_EQ(u.status().code(), absl::StatusCode::kOutOfRange);
  EXPECT_THAT(u.status().message(), HasSubstr("max_extent_m"));
  EXPECT_EQ(mapper.stats().scans_rejected_map_extent, 1u);
  EXPECT_EQ(mapper.stats().scans_inserted, 0u);
  EXPECT_TRUE(mapper.grid().bounds().empty());
}

TEST_F(MapperTest, OptionsAreValidated) {
  MapperOptions o;
  o.no_return_clear_m = -1;
  EXPECT_THAT(Mapper::Create(o).status().message(), HasSubstr("no_return_clear_m"));
  o = {};
  o.initial_X_map_odom.yaw_rad = NAN;
  EXPECT_FALSE(Mapper::Create(o).ok());
  o = {};
  o.grid.resolution_m = -0.05;
  EXPECT_THAT(Mapper::Create(o).status().message(), HasSubstr("resolution_m"));
  o = {};
  o.matcher.branch_depth = 40;
  EXPECT_THAT(Mapper::Create(o).status().message(), HasSubstr("branch_depth"));
  o = {};
  o.match_residual_stddev_m = 0.0;
  EXPECT_THAT(Mapper::Create(o).status().message(), HasSubstr("match_residual_stddev_m"));
  o = {};
  o.odometry.heading_stddev_rad_per_sqrt_m = -1;
  EXPECT_THAT(Mapper::Create(o).status().message(), HasSubstr("odometry.heading_stddev_rad_per_sqrt_m"));
  o = {};
  o.insert_min_travel_m = NAN;
  EXPECT_THAT(Mapper::Create(o).status().message(), HasSubstr("insert_min_travel_m"));
}

}  // namespace
}  // namespace avs::offboard::mapping
