#include "tools/sim/engine/sim_robot.h"

#include <gtest/gtest.h>

#include "onboard/app/drive_base.h"
#include "onboard/app/robot_config.h"
#include "onboard/app/sim_hardware.h"
#include "onboard/hal/can/in_process_bus.h"
#include "tools/sim/world/world_file.h"

namespace avs::sim {
namespace {

// The shipped robot in three_rooms, its drives on an in-process bus, driven by
// the onboard DriveBase (the CiA 402 master) exactly as avs-onboard drives them.
class SimRobotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto config = onboard::app::LoadRobotConfig("firmware_config/robot.yaml");
    ASSERT_TRUE(config.ok()) << config.status();
    auto world = LoadWorld("tools/sim/worlds/three_rooms.yaml");
    ASSERT_TRUE(world.ok()) << world.status();
    world_ = std::make_unique<World>(std::move(*world));
    drives_side_ = bus_.CreateEndpoint({.name = "drives"});
    master_side_ = bus_.CreateEndpoint({.name = "master"});
    ASSERT_TRUE(drives_side_->Configure().ok());
    ASSERT_TRUE(drives_side_->Activate().ok());
    options_ = onboard::app::SimRobotOptionsFromConfig(*config, *world_);
    options_.laser.rate_hz = 10;  // this robot's laser is stepped here
    auto robot = SimRobot::Create(world_.get(), options_, drives_side_.get());
    ASSERT_TRUE(robot.ok()) << robot.status();
    robot_ = std::move(*robot);
    master_ = std::make_unique<onboard::app::DriveBase>(config->drives, master_side_.get());
    ASSERT_TRUE(master_->Configure().ok());
    ASSERT_TRUE(master_->Activate().ok());
    t0_ = onboard::control::ControlLoop::Now();  // DriveBase supervises on the loop clock
  }

  // Runs `seconds` at 100 Hz with constant wheel commands; returns scans seen.
  int Drive(double seconds, double left, double right) {
    int scans = 0;
    for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
      t_ += 0.01;
      robot_->StepTo(t_);
      onboard::control::WheelFeedback feedback;
      master_->Read(t0_ + t_, 0.01, &feedback);
      master_->Write(t0_ + t_, 0.01, left, right, false);
      if (robot_->scan_ready()) {
        const LaserScan& scan = robot_->TakeScan();
        EXPECT_EQ(scan.ranges_m.size(), 667u);
        ++scans;
      }
    }
    return scans;
  }

  std::unique_ptr<World> world_;
  onboard::hal::InProcessBus bus_;
  std::unique_ptr<onboard::hal::CanBusInterface> drives_side_, master_side_;
  SimRobotOptions options_;
  std::unique_ptr<SimRobot> robot_;
  std::unique_ptr<onboard::app::DriveBase> master_;
  double t0_ = 0, t_ = 0;
};

TEST_F(SimRobotTest, DrivesOverCanMoveTheBodyAndTheLaserRunsAtItsRate) {
  const Pose2 start = robot_->X_map_base();
  const int scans = Drive(3.0, 4.0, 4.0);  // 0.4 m/s once enabled
  EXPECT_NEAR(scans, 30, 1);
  const Pose2& p = robot_->X_map_base();
  const double moved = std::hypot(p.p.x - start.p.x, p.p.y - start.p.y);
  EXPECT_GT(moved, 0.8);
  EXPECT_LT(moved, 1.25);
  EXPECT_TRUE(master_->drives().status().all_enabled);
  EXPECT_EQ(robot_->collisions(), 0);
}

TEST_F(SimRobotTest, DrivingIntoAWallIsACollisionAndStopsTheBody) {
  // Turn towards the corridor's side wall, then drive straight at it.
  Drive(1.0, -2.0, 2.0);
  Drive(20.0, 6.0, 6.0);
  EXPECT_GE(robot_->collisions(), 1);
  const Pose2 stuck = robot_->X_map_base();
  Drive(1.0, 6.0, 6.0);
  EXPECT_NEAR(robot_->X_map_base().p.x, stuck.p.x, 0.02);
  EXPECT_NEAR(robot_->X_map_base().p.y, stuck.p.y, 0.02);
}

TEST(SimRobotCamerasTest, DepthAndRgbAtTheirRatesAndThePanTiltUnitChecksItsLimits) {
  auto world = LoadWorld("tools/sim/worlds/three_rooms.yaml");
  auto config = onboard::app::LoadRobotConfig("firmware_config/robot.yaml");
  ASSERT_TRUE(world.ok() && config.ok());
  SimRobotOptions o = onboard::app::SimRobotOptionsFromConfig(*config, *world);
  o.cameras = true;
  auto robot = SimRobot::Create(&*world, o, nullptr);
  ASSERT_TRUE(robot.ok()) << robot.status();
  int depth = 0, rgb = 0;
  size_t points = 0;
  for (int i = 1; i <= 300; ++i) {  // 3 s at 100 Hz
    (*robot)->StepTo(i * 0.01, 0, 0);
    if ((*robot)->depth_ready()) {
      ++depth;
      points = std::max(points, (*robot)->TakeDepth().size());
    }
    if ((*robot)->rgb_ready()) {
      const cv::Mat& image = (*robot)->TakeRgb();
      EXPECT_EQ(image.cols, 640);
      EXPECT_EQ(image.rows, 480);
      ++rgb;
    }
  }
  EXPECT_NEAR(depth, 30, 1);
  EXPECT_NEAR(rgb, 3, 1);
  EXPECT_GT(points, 100u) << "the depth camera sees the corridor";
  EXPECT_TRUE((*robot)->SetPanTilt(0.5, 0.2).ok());
  EXPECT_FALSE((*robot)->SetPanTilt(0.0, -1.5).ok()) << "beyond the tilt limit";
  cv::Mat image;
  auto camera = (*robot)->CaptureRgb(&image);
  ASSERT_TRUE(camera.ok()) << camera.status();
  EXPECT_FALSE(image.empty());
}

TEST(SimRobotCreateTest, RejectsBadStartsAndAxisNames) {
  auto world = LoadWorld("tools/sim/worlds/three_rooms.yaml");
  ASSERT_TRUE(world.ok());
  auto config = onboard::app::LoadRobotConfig("firmware_config/robot.yaml");
  ASSERT_TRUE(config.ok());
  SimRobotOptions o;
  o.drives = config->drives;
  o.start = {{-50.0, -50.0}, 0.0};
  EXPECT_FALSE(SimRobot::Create(&*world, o, nullptr).ok());
  o.start = world->robot_start();
  EXPECT_TRUE(SimRobot::Create(&*world, o, nullptr).ok());
  o.drives.axes[0].name = "front";
  EXPECT_FALSE(SimRobot::Create(&*world, o, nullptr).ok());
}

}  // namespace
}  // namespace avs::sim
