#include "onboard/common/proto_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "avs/v1/robot_link.pb.h"

namespace avs::common {
namespace {

TEST(ProtoChecksTest, AcceptsFiniteAndInfiniteRanges) {
  avs::v1::Telemetry t;
  auto* scan = t.mutable_laser_scan();
  scan->set_range_max(5.6f);
  scan->add_ranges(1.0f);
  scan->add_ranges(std::numeric_limits<float>::infinity());
  EXPECT_TRUE(AllFinite(t));
}

TEST(ProtoChecksTest, RejectsNanDeepInside) {
  avs::v1::ConnectRequest m;
  auto* scan = m.mutable_telemetry()->mutable_laser_scan();
  scan->add_ranges(1.0f);
  scan->add_ranges(std::nanf(""));
  std::string bad;
  EXPECT_FALSE(AllFinite(m, &bad));
  EXPECT_EQ(bad, "telemetry.laser_scan.ranges[1]");
}

TEST(ProtoChecksTest, RejectsInfinityOutsideRanges) {
  avs::v1::ConnectRequest m;
  m.mutable_telemetry()->mutable_odometry()->mutable_pose()->set_yaw(std::numeric_limits<double>::infinity());
  std::string bad;
  EXPECT_FALSE(AllFinite(m, &bad));
  EXPECT_EQ(bad, "telemetry.odometry.pose.yaw");
}

TEST(ProtoChecksTest, ChecksRepeatedMessages) {
  avs::v1::Command c;
  c.mutable_follow_path()->add_waypoints()->set_x(1);
  c.mutable_follow_path()->add_waypoints()->set_y(std::nan(""));
  std::string bad;
  EXPECT_FALSE(AllFinite(c, &bad));
  EXPECT_EQ(bad, "follow_path.waypoints[1].y");
}

}  // namespace
}  // namespace avs::common
