// The robot's 100 Hz control loop (DESIGN.md §5): read → odometry → path following
// → obstacle avoidance → watchdogs → write.
//
// Commands: FollowPath, Stop, SetPanTilt and PROCESSVIEW (the paper's action,
// §VII-A: "the robot moves to the viewpoint, points its camera and runs the
// object detector"). A ProcessView drives to the view pose along a straight
// path (pure pursuit, obstacle avoidance active), turns to the view's yaw,
// points the pan-tilt unit, waits until base and unit have been still for
// `view_settle_s`, then posts a CaptureRequest into a preallocated SPSC queue.
// The capture and the detection run on the perception thread, never here; its
// CaptureDone (for the active command) ends the command SUCCEEDED (TIMED_OUT if
// the perception failed or `view_timeout_s` passed since arrival). A newer
// command preempts it at any phase (a late CaptureDone is ignored); link loss,
// a stale laser or a drive fault abort it like a path.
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
//  - drive heartbeat lost or drive fault → quick stop of every axis; the
//    command active then is aborted; while the base resets a transient
//    communication fault by itself (WheelFeedback::fault_recovering) later
//    commands are held at zero velocity until the drives are enabled again.
//
// Every command the loop ends BLOCKED, ABORTED_SAFETY, TIMED_OUT or FAILED
// carries a StopReason in its CommandDone (which check fired and the figures
// that decided it: numbers only, RT-safe); the link words it (DescribeStop)
// into CommandResult.message. stops() counts them by cause.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "onboard/common/spsc_queue.h"
#include "onboard/control/control_types.h"
#include "onboard/control/hardware_interface.h"
#include "onboard/control/loop_clock.h"
#include "onboard/control/loop_timing.h"
#include "onboard/control/pose_history.h"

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
  // Link silence is measured in wall-clock seconds (the server link is real even
  // when time is simulated, LoopClock); every other duration here is loop time.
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
  // Obstacle-stopped this long with the nearest return at the margin off to the side:
  // turn on the spot until a straight way is free and drive it out (a recovery, at
  // most 3 per command; ControlLoop::EscapeTurn). >= blocked_timeout_s: never.
  double escape_after_s = 3.0;
  // Local obstacle avoidance (curvature-velocity arcs checked against the laser).
  double avoidance_horizon_m = 2.0;         // arcs are checked this far ahead
  double avoidance_deviation_weight = 0.3;  // score per 1/m of curvature away from the path's
  double avoidance_clearance_weight = 0.6;  // score for a free arc over the whole horizon
  // PROCESSVIEW: base still and pan-tilt unit in position this long before the
  // capture; from arrival at the view pose to the detections at most
  // view_timeout_s, else the command ends TIMED_OUT.
  double view_settle_s = 0.5;
  double view_timeout_s = 10.0;
};

// The loop's optional connections to the camera side (all may be null: a robot
// without a pan-tilt unit or camera). Owned by the caller; they must outlive
// the loop.
struct PerceptionPorts {
  PanTiltInterface* pan_tilt = nullptr;
  common::SpscQueue<CaptureRequest>* capture_requests = nullptr;  // loop → perception
  common::SpscQueue<CaptureDone>* captures_done = nullptr;        // perception → loop
  PoseHistory* poses = nullptr;  // the loop records its odometry pose every cycle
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

  // Call before the first Step / Start.
  void AttachPerception(const PerceptionPorts& ports) { ports_ = ports; }
  // The clock Run() steps by (default: time scale 1, loop time = CLOCK_MONOTONIC);
  // its time scale also converts loop time into wall time for the link
  // watchdog. Must outlive the loop. Call before Start.
  void SetClock(const LoopClock* clock) { clock_ = clock != nullptr ? clock : &default_clock_; }

  // One control cycle at loop time `now_s`. RT-safe.
  void Step(double now_s) noexcept;

  // Starts the loop thread (monotonic clock, absolute-time sleeps). Logs once if
  // real-time scheduling or memory locking is not permitted.
  void Start();
  void Stop();

  // CLOCK_MONOTONIC seconds (the loop's time at time scale 1).
  static double Now();

  const Pose2& pose_odom() const { return pose_; }
  uint64_t overruns() const { return overruns_.load(); }
  // Commands ended with this cause so far (any thread).
  uint64_t stops(StopCause cause) const { return stops_[static_cast<int>(cause)].load(std::memory_order_relaxed); }
  // How late each cycle of Run() woke against its deadline.
  LatencyHistogram::Summary wake_latency() const { return wake_latency_.Summarize(); }

 private:
  enum class ViewPhase : uint8_t { kDrive, kSettle, kCapture };

  void Odometry(const WheelFeedback& feedback);
  void Activate(const ControlCommand& command) noexcept;
  void Follow(double now_s, double* v, double* w) noexcept;
  // Pure pursuit along the active command's waypoints; true (and zero
  // velocity) once at the goal, aligned to its yaw if align_yaw.
  bool Track(double* v, double* w) noexcept;
  void ProcessView(double now_s, double* v, double* w) noexcept;
  void ReceiveCaptures(double now_s) noexcept;
  bool Still() const noexcept;
  bool PanTiltReady() const noexcept;
  void ScanToPoints() noexcept;
  void PointsToBase() noexcept;
  // `blocker` (may be null): index into points_ of the return that limits the
  // arc, -1 if none does.
  // With `yaw_rad`, for the robot turned on the spot by that much first.
  double FreeArcLength(double curvature, int* blocker = nullptr, double yaw_rad = 0.0) const noexcept;
  // Boxed in ahead: the turn rate on the spot that frees a way (see Avoid).
  double EscapeTurn(double w_des, double now_s) noexcept;
  // While escaping: on the spot at half the turn-rate limit, to escape_dir_'s side.
  double EscapeTurnRate() const noexcept { return 0.5 * config_.max_angular_radps * escape_dir_; }
  // Along the active command's waypoints from the current pose (m).
  double RemainingPathM() const noexcept;
  double SafeSpeed(double free_m) const noexcept;
  void Avoid(double v_des, double w_des, double now_s, double* v, double* w) noexcept;
  void Finish(CommandOutcome outcome, double now_s, const StopReason& reason = {}) noexcept;
  // A reason with the context every stop carries (link silence, scan age, time scale).
  StopReason ReasonAt(StopCause cause, double now_s) const noexcept;
  // Wall seconds since the server was last heard from (LoopClock).
  double LinkSilentWallS(double now_s) const noexcept;
  // BLOCKED: what limits the arc of the path follower's (v_des, w_des).
  StopReason BlockedReason(double now_s, double v_des, double w_des) const noexcept;
  void Run();

  const ControlConfig config_;
  BaseInterface* const base_;
  LaserInterface* const laser_;
  LinkHealth* const link_;
  common::SpscQueue<ControlCommand>* const commands_;
  common::SpscQueue<CommandDone>* const done_;
  common::SpscQueue<StatusSample>* const status_;
  PerceptionPorts ports_;
  LoopClock default_clock_;
  const LoopClock* clock_ = &default_clock_;

  ControlCommand active_{};
  ControlCommand incoming_{};
  bool have_active_ = false;
  int next_waypoint_ = 0;
  bool turning_in_place_ = false;
  // Escaping a return at the margin beside the robot (EscapeTurn): the side it turns to
  // (+1 left, -1 right; 0: not turning), then the straight drive still to go, and the
  // escapes begun for the active command (at most 3, control_loop.cc).
  int escape_dir_ = 0;
  double escape_drive_m_ = 0;
  int escapes_ = 0;
  double blocked_since_s_ = -1;
  // PROCESSVIEW and the pan-tilt unit.
  ViewPhase view_phase_ = ViewPhase::kDrive;
  double view_arrived_s_ = 0;
  double settled_since_s_ = -1;
  double pan_target_ = 0, tilt_target_ = 0;
  PanTiltState pan_tilt_state_{};
  IoResult pan_tilt_io_ = IoResult::kNoData;
  CaptureDone capture_{};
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
  bool drive_stop_prev_ = false;  // last cycle's quick stop (drive fault or heartbeat lost)
  uint64_t cycles_ = 0;
  std::atomic<uint64_t> overruns_{0};
  std::array<std::atomic<uint64_t>, kStopCauseCount> stops_{};
  LatencyHistogram wake_latency_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace avs::onboard::control
