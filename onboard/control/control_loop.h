// The robot's 100 Hz control loop (DESIGN.md §5): read → odometry → path following
// → obstacle avoidance → watchdogs → write.
//
// `Step()` is one cycle: noexcept, no allocation, no locks, no logging — it talks to
// other threads only through SPSC queues and atomics. `Run()` drives Step from a
// dedicated thread at the configured rate (SCHED_FIFO and mlockall where permitted).
//
// Safety invariants, whatever the server commands:
//  - the robot never drives towards a laser return closer than the safety margin:
//    it steers around obstacles on arcs near its path (curvature-velocity method)
//    and on the arc it drives, never faster than it can stop before the margin;
//  - server link silent beyond `link_timeout_s` → zero velocity in the same cycle
//    (the path resumes if the link returns within `link_abort_s`, else it aborts);
//  - laser older than `laser_timeout_s` → stop;
//  - drive heartbeat lost or drive fault → quick stop of every axis.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "onboard/common/spsc_queue.h"
#include "onboard/control/control_types.h"
#include "onboard/control/hardware_interface.h"
#include "onboard/control/loop_timing.h"

namespace avs::onboard::control {

struct ControlConfig {
  double rate_hz = 100;
  double telemetry_rate_hz = 20;
  int realtime_priority = 50;  // SCHED_FIFO priority; 0 = do not ask
  // Geometry.
  double wheel_radius_m = 0.1;
  double track_width_m = 0.45;
  double robot_radius_m = 0.3;
  // Limits.
  double max_linear_mps = 0.5;
  double max_angular_radps = 1.0;
  double max_linear_accel_mps2 = 0.8;
  double max_angular_accel_radps2 = 3.0;
  // Safety.
  double safety_margin_m = 0.15;
  double link_timeout_s = 0.25;  // server silent this long → zero velocity (the path pauses)
  double link_abort_s = 2.0;     // ... this long → the active path is aborted
  double laser_timeout_s = 0.5;
  double laser_startup_grace_s = 5.0;  // no scan yet: hold commands this long before aborting them
  // Path following (pure pursuit).
  double lookahead_m = 0.5;
  double goal_tolerance_m = 0.15;
  double yaw_tolerance_rad = 0.1;
  double heading_gain = 2.0;
  double turn_in_place_rad = 0.3;  // once turning on the spot (error > 60°), turn until within this
  double blocked_timeout_s = 15.0;  // obstacle-stopped this long → command BLOCKED
  // Local obstacle avoidance (curvature-velocity arcs checked against the laser).
  double avoidance_horizon_m = 2.0;         // arcs are checked this far ahead
  double avoidance_deviation_weight = 0.3;  // score per 1/m of curvature away from the path's
  double avoidance_clearance_weight = 0.6;  // score for a free arc over the whole horizon
};

// Shared with the link thread: when the server was last heard from (loop clock).
struct LinkHealth {
  std::atomic<double> last_server_message_s{-1e9};
};

class ControlLoop {
 public:
  ControlLoop(const ControlConfig& config, BaseInterface* base, LaserInterface* laser, LinkHealth* link,
              common::SpscQueue<ControlCommand>* commands, common::SpscQueue<CommandDone>* done,
              common::SpscQueue<StatusSample>* status);

  // One control cycle at loop time `now_s`. RT-safe.
  void Step(double now_s) noexcept;

  // Starts the loop thread (monotonic clock, absolute-time sleeps). Logs once if
  // real-time scheduling or memory locking is not permitted.
  void Start();
  void Stop();

  // The loop's clock: CLOCK_MONOTONIC seconds.
  static double Now();

  const Pose2& pose_odom() const { return pose_; }
  uint64_t overruns() const { return overruns_.load(); }
  // How late each cycle of Run() woke against its deadline.
  LatencyHistogram::Summary wake_latency() const { return wake_latency_.Summarize(); }

 private:
  void Odometry(const WheelFeedback& feedback);
  void Follow(double now_s, double* v, double* w) noexcept;
  void ScanToPoints() noexcept;
  void PointsToBase() noexcept;
  double FreeArcLength(double curvature) const noexcept;
  double SafeSpeed(double free_m) const noexcept;
  void Avoid(double v_des, double w_des, double* v, double* w) const noexcept;
  void Finish(CommandOutcome outcome, double now_s) noexcept;
  void Run();

  const ControlConfig config_;
  BaseInterface* const base_;
  LaserInterface* const laser_;
  LinkHealth* const link_;
  common::SpscQueue<ControlCommand>* const commands_;
  common::SpscQueue<CommandDone>* const done_;
  common::SpscQueue<StatusSample>* const status_;

  ControlCommand active_{};
  ControlCommand incoming_{};
  bool have_active_ = false;
  int next_waypoint_ = 0;
  bool turning_in_place_ = false;
  double blocked_since_s_ = -1;
  LaserFrame scan_{};
  struct Point {
    double x, y;
  };
  std::array<Point, LaserFrame::kMaxRays> scan_points_{};  // last scan's nearby returns, odom frame
  int scan_point_count_ = 0;
  std::array<Point, LaserFrame::kMaxRays> points_{};  // the same in base_link at this cycle's pose
  int point_count_ = 0;
  double scan_received_s_ = -1e9;
  double first_cycle_s_ = -1;
  bool have_wheels_ = false;
  double last_left_rad_ = 0, last_right_rad_ = 0;
  Pose2 pose_{};
  double distance_m_ = 0;
  double v_cmd_ = 0, w_cmd_ = 0;
  double v_meas_ = 0, w_meas_ = 0;
  double last_status_s_ = -1e9;
  StatusSample sample_{};
  WheelFeedback feedback_{};
  uint64_t cycles_ = 0;
  std::atomic<uint64_t> overruns_{0};
  LatencyHistogram wake_latency_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace avs::onboard::control
