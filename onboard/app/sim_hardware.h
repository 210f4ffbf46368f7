// The `sim` hardware backend of avs-onboard: the robot's base and laser simulated
// against a world file (tools/sim/world), stepped by the control loop itself so
// simulated time is the loop's time.
//
// Base: the control loop drives real CANopen code — DriveBase (CiA 402 master)
// on the configured CAN bus. With `can.transport: in_process` the simulated
// drives (tools/sim/drives) sit on the same in-process bus and are stepped here
// each cycle; with `udp` they are another process (avs-sim-drives). Either way
// the robot's true motion (sim::DiffDriveRobot: body collisions counted, wheel
// slip as odometry noise per the config) follows the wheel speeds the drives
// report, and the control loop's odometry comes from the drives' encoder TPDOs.
// Laser: a thread at 10 Hz casts the URG-like scan (240°, 0.36°, 5.6 m) from the
// true pose at the laser's height and hands it to the loop (SPSC) and the link.
//
// Thread-safety: Read/Write run on the loop thread (RT-safe: no allocation);
// the laser thread reads the true pose through an SPSC queue.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <random>
#include <thread>

#include "onboard/app/drive_base.h"
#include "onboard/app/robot_config.h"
#include "onboard/common/spsc_queue.h"
#include "onboard/control/hardware_interface.h"
#include "onboard/hal/can/in_process_bus.h"
#include "tools/sim/drives/sim_drive_group.h"
#include "tools/sim/world/diff_drive.h"
#include "tools/sim/world/world.h"

namespace avs::onboard::app {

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
  // The simulated drives when they run in-process, else null.
  sim::SimDriveGroup* sim_drives() { return sim_drives_.get(); }
  const DriveBase* drive_base() const { return drive_base_.get(); }

 private:
  const RobotConfig& config_;
  const sim::World* world_;
  std::unique_ptr<hal::InProcessBus> bus_;               // in_process only
  std::unique_ptr<hal::CanBusInterface> sim_endpoint_;   // in_process only: the drives' side
  std::unique_ptr<sim::SimDriveGroup> sim_drives_;       // in_process only
  std::unique_ptr<hal::CanBusInterface> master_bus_;     // DriveBase's bus
  std::unique_ptr<DriveBase> drive_base_;
  std::unique_ptr<sim::DiffDriveRobot> robot_;
  double last_s_ = -1;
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
