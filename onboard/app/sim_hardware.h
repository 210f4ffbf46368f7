// The `sim` hardware backend of avs-onboard: the robot simulated against a world
// file by tools/sim (DESIGN.md §1: the same binary as on the robot, only the
// hardware backend differs), stepped by the control loop itself so simulated
// time is the loop's time.
//
// Base: the control loop drives real CANopen code — DriveBase (CiA 402 master)
// on the configured CAN bus. With `can.transport: in_process` the simulated
// drives sit on the same in-process bus inside sim::SimRobot and are stepped
// each cycle; with `udp` they are another process (avs-sim-drives) and the body
// follows the wheel speeds they report. Either way the control loop's odometry
// comes from the drives' encoder TPDOs; the body's true motion has wheel slip
// (odometry noise per the config) and stops at obstacles (counted collisions).
// Laser: a thread at 10 Hz casts the URG-like scan (sim::LaserSim: 240°, 0.36°,
// 5.6 m, range noise) from the true pose and hands it to the loop (SPSC) and to
// the link — as a real laser driver's thread would.
//
// Thread-safety: Read/Write run on the loop thread (RT-safe: no allocation);
// the laser thread reads the true pose through an SPSC queue.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <thread>

#include "onboard/app/drive_base.h"
#include "onboard/app/robot_config.h"
#include "onboard/common/spsc_queue.h"
#include "onboard/control/hardware_interface.h"
#include "onboard/hal/can/in_process_bus.h"
#include "tools/sim/engine/sim_robot.h"
#include "tools/sim/world/laser.h"
#include "tools/sim/world/world.h"

namespace avs::onboard::app {

// The simulated robot a robot config describes: body geometry from `base`,
// drives from `drives` and `sim_drives`, laser from `laser`, noise and start pose
// from `hardware.sim` (the world's robot.start unless overridden).
sim::SimRobotOptions SimRobotOptionsFromConfig(const RobotConfig& config, const sim::World& world);
sim::LaserOptions LaserOptionsFromConfig(const RobotConfig& config);

struct TruePose {
  double stamp_s = 0;
  double x = 0, y = 0, yaw = 0;
};

class SimBase : public control::BaseInterface {
 public:
  SimBase(const RobotConfig& config, const sim::World* world);
  ~SimBase() override;
  absl::Status Configure() override;
  absl::Status Activate() override;
  control::IoResult Read(double now_s, double period_s, control::WheelFeedback* out) noexcept override;
  control::IoResult Write(double now_s, double period_s, double left_radps, double right_radps,
                          bool quick_stop) noexcept override;
  void RequestFaultReset() noexcept override;
  void Deactivate() override;

  common::SpscQueue<TruePose>& poses() { return poses_; }
  uint64_t collisions() const { return collisions_.load(); }
  const DriveBase* drive_base() const { return drive_base_.get(); }

 private:
  const RobotConfig& config_;
  const sim::World* world_;
  std::unique_ptr<hal::InProcessBus> bus_;              // in_process only
  std::unique_ptr<hal::CanBusInterface> sim_endpoint_;  // in_process only: the drives' side
  std::unique_ptr<hal::CanBusInterface> master_bus_;    // DriveBase's bus
  std::unique_ptr<DriveBase> drive_base_;
  std::unique_ptr<sim::SimRobot> robot_;
  double t0_s_ = -1;  // loop time of the first Read: simulated time 0
  std::atomic<uint64_t> collisions_{0};
  common::SpscQueue<TruePose> poses_{64};
};

class SimLaser : public control::LaserInterface {
 public:
  // `publish` receives every scan as telemetry (called on the laser thread).
  SimLaser(const RobotConfig& config, const sim::World* world, SimBase* base,
           std::function<void(const control::LaserFrame&)> publish);
  ~SimLaser() override;
  absl::Status Configure() override;
  absl::Status Activate() override;
  control::IoResult Read(double now_s, control::LaserFrame* out) noexcept override;
  void Deactivate() override;

 private:
  void Run();

  const RobotConfig& config_;
  const sim::World* world_;
  SimBase* base_;
  std::function<void(const control::LaserFrame&)> publish_;
  common::SpscQueue<control::LaserFrame> scans_{4};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace avs::onboard::app
