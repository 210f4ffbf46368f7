// The words for stop reasons the control loop tests do not reach: several
// conditions at once, and causes whose figures come from outside the loop.
// (control_loop_test.cc checks the text of every watchdog stop it provokes.)
#include "onboard/control/stop_reason.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace avs::onboard::control {
namespace {

TEST(DescribeStopTest, NothingForCommandsThatWereNotStopped) { EXPECT_EQ(DescribeStop(StopReason{}), ""); }

TEST(DescribeStopTest, AHeartbeatLossListsTheOtherConditionsWithTheirFigures) {
  StopReason r;
  r.cause = StopCause::kDriveHeartbeatLost;
  r.code = 0x8130;  // CiA 301: heartbeat error
  r.also = kStopFlagDriveFault | kStopFlagLaserStale | kStopFlagLinkLost | kStopFlagLinkSilent;
  r.link_silent_wall_s = 2.346;
  r.scan_age_s = 0.7;
  EXPECT_EQ(DescribeStop(r),
            "drive heartbeat lost (an axis silent beyond drives.heartbeat_timeout_s), last EMCY 0x8130 (heartbeat or "
            "life guard error: the drive lost the master's heartbeat); also: link lost (silent 2.35 s wall), laser "
            "stale (last scan 0.7 s ago), drive fault");
}

TEST(DescribeStopTest, ALinkLossWhileTheLaserIsStillStarting) {
  StopReason r;
  r.cause = StopCause::kLinkLost;
  r.value = 2.01;
  r.limit = 2.0;
  r.also = kStopFlagLaserStale | kStopFlagBaseIoError;
  r.scan_age_s = -1;
  EXPECT_EQ(DescribeStop(r),
            "link lost: server silent 2.01 s wall (abort after 2.0 s); also: laser stale (no scan yet), base IO error");
}

TEST(DescribeStopTest, BlockedWithoutAReturnOnTheArcSaysSo) {
  StopReason r;
  r.cause = StopCause::kBlocked;
  r.value = 15.004;
  r.limit = 15;
  EXPECT_EQ(DescribeStop(r),
            "blocked 15.0 s (limit 15.0 s): no laser return on the path's arc (held by the "
            "turn-rate limit)");
  r.obstacle_found = true;
  r.obstacle_x_m = 0.3;
  r.obstacle_y_m = 0.3;
  r.keep_m = 0.4;
  r.free_path_m = 0;
  EXPECT_EQ(DescribeStop(r),
            "blocked 15.0 s (limit 15.0 s): laser return 0.42 m from the robot's centre at +45 deg "
            "(radius + margin 0.4 m), 0.0 m free along the path");
}

TEST(DescribeStopTest, DriveFaultsNameTheirEmcyCode) {
  StopReason r;
  r.cause = StopCause::kDriveFault;
  r.code = 0x2310;
  EXPECT_EQ(DescribeStop(r), "drive fault: EMCY 0x2310 (continuous over-current)");
  r.code = 0xFF01;  // manufacturer-specific: by number
  EXPECT_EQ(DescribeStop(r), "drive fault: EMCY 0xFF01");
}

TEST(DescribeStopTest, ViewFailures) {
  StopReason r;
  r.cause = StopCause::kViewNoCamera;
  EXPECT_EQ(DescribeStop(r), "no camera to capture the view");
  r.cause = StopCause::kViewCaptureFailed;
  EXPECT_EQ(DescribeStop(r), "the perception could not capture or process the view");
  r.cause = StopCause::kViewNotSettled;
  r.value = 10.01;
  r.limit = 10;
  r.code = kViewPanTiltReady;
  EXPECT_EQ(DescribeStop(r),
            "view not captured 10.01 s after arrival (limit 10.0 s): base still: no, pan-tilt in "
            "position: yes");
}

TEST(StopCauseNameTest, EveryCauseHasItsOwnName) {
  std::set<std::string> names;
  for (int i = 0; i < kStopCauseCount; ++i) {
    const std::string name = StopCauseName(static_cast<StopCause>(i));
    EXPECT_NE(name, "unknown") << i;
    EXPECT_TRUE(names.insert(name).second) << name;
  }
  EXPECT_EQ(std::string(StopCauseName(StopCause::kLaserStale)), "laser_stale");
}

}  // namespace
}  // namespace avs::onboard::control
