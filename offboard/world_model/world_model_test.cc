#include "offboard/world_model/world_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "onboard/app/robot_config.h"
#include "onboard/app/sim_hardware.h"
#include "tools/sim/engine/sim_robot.h"
#include "tools/sim/world/world_file.h"

namespace avs::offboard::world_model {
namespace {

google::protobuf::Timestamp Stamp(double s) {
  google::protobuf::Timestamp t;
  t.set_seconds(static_cast<int64_t>(std::floor(s)));
  t.set_nanos(static_cast<int32_t>((s - std::floor(s)) * 1e9));
  return t;
}

// The simulated robot (odometry noise on) drives corridor → kitchen in
// three_rooms; its telemetry, as avs-onboard would send it, feeds the model.
class WorldModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto world = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
    auto config = onboard::app::LoadRobotConfig("firmware_config/robot.yaml");
    ASSERT_TRUE(world.ok() && config.ok());
    world_ = std::make_unique<sim::World>(std::move(*world));
    sim::SimRobotOptions o = onboard::app::SimRobotOptionsFromConfig(*config, *world_);
    o.laser.rate_hz = 10;
    auto robot = sim::SimRobot::Create(world_.get(), o, nullptr);
    ASSERT_TRUE(robot.ok());
    robot_ = std::move(*robot);
    auto knowledge = knowledge::LoadKnowledge();
    ASSERT_TRUE(knowledge.ok()) << knowledge.status();
    auto model = WorldModel::Create({}, std::move(*knowledge));
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = std::make_unique<WorldModel>(std::move(*model));
  }

  // Drives to `goal` (map frame, ground truth steering) at 0.4 m/s.
  void DriveTo(double gx, double gy) {
    const double r = robot_->body().options().wheel_radius_m, b = robot_->body().options().track_width_m;
    for (int i = 0; i < 6000; ++i) {
      const sim::Pose2& p = robot_->X_map_base();
      const double dx = gx - p.p.x, dy = gy - p.p.y;
      if (std::hypot(dx, dy) < 0.1) return;
      const double err = std::remainder(std::atan2(dy, dx) - p.yaw_rad, 2 * M_PI);
      const double v = std::abs(err) > 0.3 ? 0.0 : 0.4, w = std::clamp(2.0 * err, -1.0, 1.0);
      t_ += 0.01;
      robot_->StepTo(t_, (v - w * b / 2) / r, (v + w * b / 2) / r);
      if (i % 5 == 0) Odometry();
      if (robot_->scan_ready()) Scan(robot_->TakeScan());
    }
  }
  void Odometry() {
    avs::v1::Telemetry t;
    *t.mutable_odometry()->mutable_header()->mutable_stamp() = Stamp(t0_ + t_);
    const sim::Pose2& o = robot_->body().X_odom_base();
    t.mutable_odometry()->mutable_pose()->set_x(o.p.x);
    t.mutable_odometry()->mutable_pose()->set_y(o.p.y);
    t.mutable_odometry()->mutable_pose()->set_yaw(o.yaw_rad);
    ASSERT_TRUE(model_->Add(t).ok());
  }
  void Scan(const sim::LaserScan& s) {
    avs::v1::Telemetry t;
    auto* l = t.mutable_laser_scan();
    *l->mutable_header()->mutable_stamp() = Stamp(t0_ + s.stamp_s);
    l->mutable_sensor_pose()->set_x(s.mount.X_base_laser.p.x);
    l->mutable_sensor_pose()->set_y(s.mount.X_base_laser.p.y);
    l->set_angle_min(static_cast<float>(s.angle_min_rad));
    l->set_angle_increment(static_cast<float>(s.angle_increment_rad));
    l->set_angle_max(static_cast<float>(s.AngleRad(s.ranges_m.size() - 1)));
    l->set_range_min(static_cast<float>(s.range_min_m));
    l->set_range_max(static_cast<float>(s.range_max_m));
    for (float r : s.ranges_m) l->add_ranges(r);
    auto result = model_->Add(t);
    ASSERT_TRUE(result.ok()) << result.status();
    if (result->has_value()) ++corrections_;
  }

  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::SimRobot> robot_;
  std::unique_ptr<WorldModel> model_;
  double t_ = 0, t0_ = 1.7e9;
  int corrections_ = 0;
};

TEST_F(WorldModelTest, TelemetryBecomesAPlaceMapWithRoomsDoorsAndBeliefs) {
  DriveTo(7.5, 5.0);
  DriveTo(7.5, 2.8);
  DriveTo(8.2, 1.5);
  const avs::v1::PlaceMap& map = model_->place_map();
  EXPECT_GE(model_->stats().scans, 150u);
  EXPECT_GT(model_->stats().scans_matched, model_->stats().scans / 2);
  EXPECT_GT(corrections_, 0) << "map->odom corrections for the robot";
  ASSERT_GE(map.places_size(), 8);
  ASSERT_EQ(map.rooms_size(), 2) << map.DebugString();
  bool kitchen_door = false;
  for (const auto& d : map.doors()) {
    // The map frame is the odom frame at the start (1, 5) facing +x: the kitchen door (7.5, 4) is at (6.5, -1).
    kitchen_door |= std::hypot(d.pose().x() - 6.5, d.pose().y() + 1.0) < 0.35 && d.probability() >= 0.5;
  }
  EXPECT_TRUE(kitchen_door);
  for (const auto& room : map.rooms()) {
    double sum = 0;
    for (const auto& c : room.category()) sum += c.probability();
    EXPECT_NEAR(sum, 1.0, 1e-6) << "room " << room.id();
    EXPECT_GT(room.objects_size(), 0);
  }
  ASSERT_GT(map.placeholders_size(), 0);
  for (const auto& h : map.placeholders()) {
    EXPECT_GE(h.new_room_probability(), 0.0);
    EXPECT_LE(h.new_room_probability(), 1.0);
    EXPECT_GT(h.new_room_category_size(), 0);
  }
}

TEST_F(WorldModelTest, MalformedAndOutOfOrderTelemetryIsRejectedAndCounted) {
  DriveTo(3.0, 5.0);
  const uint64_t scans = model_->stats().scans;
  avs::v1::Telemetry nan;
  nan.mutable_odometry()->mutable_pose()->set_x(std::nan(""));
  EXPECT_FALSE(model_->Add(nan).ok());
  avs::v1::Telemetry old;
  *old.mutable_odometry()->mutable_header()->mutable_stamp() = Stamp(t0_ + 0.5);  // before the last
  EXPECT_FALSE(model_->Add(old).ok());
  avs::v1::Telemetry empty_scan;
  *empty_scan.mutable_laser_scan()->mutable_header()->mutable_stamp() = Stamp(t0_ + t_ + 1);
  EXPECT_FALSE(model_->Add(empty_scan).ok());
  EXPECT_EQ(model_->stats().rejected, 3u);
  EXPECT_EQ(model_->stats().scans, scans);
}

}  // namespace
}  // namespace avs::offboard::world_model
