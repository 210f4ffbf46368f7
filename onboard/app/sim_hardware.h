// The `sim` hardware backend of avs-onboard: the robot's base and laser simulated
// in-process against a world file (tools/sim/world), stepped by the control loop
// itself so simulated time is the loop's time.
//
// Base: wheel velocities follow the command at the configured acceleration limits;
// the true pose integrates them; the robot's body (a circle) colliding with a wall,
// a closed door or furniture stops it and is counted; the encoders report the true
// wheel angles with multiplicative noise (odometry drift, per the config).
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

#include "onboard/app/robot_config.h"
#include "onboard/common/spsc_queue.h"
#include "onboard/control/hardware_interface.h"
#include "tools/sim/world/world.h"

namespace avs::onboard::app {

struct TruePose {
  double stamp_s = 0;
  double x = 0, y = 0, yaw = 0;
};

class SimBase : public control::BaseInterface {
 public:
  SimBase(const RobotConfig& config, const sim::World* world);
  absl::Status Configure() override;
  absl::Status Activate() override;
  control::IoResult Read(double now_s, double period_s, control::WheelFeedback* out) noexcept override;
  control::IoResult Write(double now_s, double period_s, double left_radps, double right_radps,
                          bool quick_stop) noexcept override;
  void Deactivate() override {}

  common::SpscQueue<TruePose>& poses() { return poses_; }
  uint64_t collisions() const { return collisions_.load(); }

 private:
  const RobotConfig& config_;
  const sim::World* world_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  double x_ = 0, y_ = 0, yaw_ = 0;
  double left_cmd_ = 0, right_cmd_ = 0;
  double left_radps_ = 0, right_radps_ = 0;
  double left_enc_rad_ = 0, right_enc_rad_ = 0;
  double last_s_ = -1;
  bool in_collision_ = false;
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
