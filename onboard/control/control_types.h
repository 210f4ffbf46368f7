// Plain data exchanged between the control loop (RT) and the link (non-RT)
// through SPSC queues. Fixed-size, trivially copyable: no allocation on either side.
#pragma once

#include <array>
#include <cstdint>

namespace avs::onboard::control {

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

enum class CommandKind : uint8_t { kNone, kFollowPath, kStop, kSetPanTilt, kProcessView };

// Labels a view is processed for, as indices into the robot's detector label
// list (LinkCapabilities::detector_labels): fixed size, so commands stay
// trivially copyable.
struct LabelSet {
  static constexpr int kMax = 64;
  int count = 0;
  std::array<uint16_t, kMax> ids{};
};

// A validated command, already converted into the odom frame by the link.
// kProcessView: drive to waypoints_odom[0] (the view pose, align_yaw set),
// point the pan-tilt unit at (pan_rad, tilt_rad), settle, capture, detect.
struct ControlCommand {
  static constexpr int kMaxWaypoints = 256;
  uint64_t id = 0;
  CommandKind kind = CommandKind::kNone;
  int waypoint_count = 0;
  std::array<Pose2, kMaxWaypoints> waypoints_odom{};
  double max_speed_mps = 0;     // 0 = configured maximum
  double goal_tolerance_m = 0;  // 0 = configured default
  bool align_yaw = false;
  double pan_rad = 0, tilt_rad = 0;  // tilt positive up (command.proto)
  // kProcessView only.
  uint64_t view_id = 0;
  Pose2 odom_in_map;  // the map -> odom transform the view was planned against (pose of odom in map)
  LabelSet labels;
};

// The loop asks the perception thread for a capture (PROCESSVIEW): the robot is
// at the view pose, still and settled, the pan-tilt unit in position.
struct CaptureRequest {
  uint64_t command_id = 0;
  uint64_t view_id = 0;
  double stamp_s = 0;  // loop time of the request
  Pose2 pose_odom;     // robot pose in odom then
  double pan_rad = 0, tilt_rad = 0;  // pan-tilt angles then (tilt positive up)
  Pose2 odom_in_map;
  LabelSet labels;
};

// The perception thread's answer: the view was captured and processed (ok), or
// could not be (camera or detector error).
struct CaptureDone {
  uint64_t command_id = 0;
  bool ok = false;
};

// kFailed: the robot could not do it (a PROCESSVIEW whose capture or detection failed).
enum class CommandOutcome : uint8_t { kSucceeded, kPreempted, kBlocked, kAbortedSafety, kTimedOut, kFailed };

// Why the loop ended a command BLOCKED, ABORTED_SAFETY, TIMED_OUT or FAILED:
// which check fired, and the figures that decided it. The RT thread fills it
// with numbers only; DescribeStop() (stop_reason.h) words it off the RT thread.
enum class StopCause : uint8_t {
  kNone,                // succeeded, preempted
  kLinkLost,            // value: wall seconds the server was silent; limit: link_abort_s
  kLaserStale,          // value: loop seconds since the last scan; limit: laser_timeout_s
  kLaserNoScan,         // no scan ever: value: loop seconds since the first cycle; limit: laser_startup_grace_s
  kDriveHeartbeatLost,  // an axis' heartbeat missing (drives.heartbeat_timeout_s); code: last EMCY code
  kDriveFault,          // an axis in fault; code: last EMCY code (0: none reported)
  kBaseIoError,         // the base's Read failed (bus error) without a fault reported
  kBlocked,             // value: seconds obstacle-stopped; limit: blocked_timeout_s; obstacle_*
  kViewNotSettled,      // PROCESSVIEW not captured in time: value: seconds since arrival; limit: view_timeout_s
  kViewNoAnswer,        // PROCESSVIEW captured, the perception did not answer in time (value, limit: the same)
  kViewNoCamera,        // PROCESSVIEW without a camera to capture with
  kViewCaptureFailed,   // the perception reported the capture or detection failed
};
inline constexpr int kStopCauseCount = static_cast<int>(StopCause::kViewCaptureFailed) + 1;

// Bits of StopReason::also: conditions that held in the same cycle besides `cause`.
enum StopFlag : uint16_t {
  kStopFlagLinkSilent = 1U << 0,  // link silent beyond link_timeout_s (the robot pauses)
  kStopFlagLinkLost = 1U << 1,    // ... beyond link_abort_s
  kStopFlagLaserStale = 1U << 2,
  kStopFlagHeartbeatLost = 1U << 3,
  kStopFlagDriveFault = 1U << 4,
  kStopFlagBaseIoError = 1U << 5,
};

// Bits of StopReason::code for kViewNotSettled and kViewNoAnswer: the state at the timeout.
enum ViewStateBit : uint32_t {
  kViewBaseStill = 1U << 0,
  kViewPanTiltReady = 1U << 1,  // at the view's pan and tilt (or no unit to point)
};

struct StopReason {
  StopCause cause = StopCause::kNone;
  uint16_t also = 0;  // StopFlag bits
  double value = 0;   // the figure that decided it (units per cause, above)
  double limit = 0;   // the limit it passed
  uint32_t code = 0;  // drive causes: the drives' last EMCY error code (0: none); views: ViewStateBit
  // Context at the stop, whatever the cause.
  double link_silent_wall_s = 0;  // wall seconds since the server was last heard from
  double scan_age_s = -1;         // loop seconds since the last scan; -1: none yet
  double time_scale = 1;          // loop seconds per wall second (LoopClock)
  // kBlocked: the laser return that limits the path's arc, in base_link (none:
  // obstacle_found false, e.g. the turn-rate limit held the robot).
  bool obstacle_found = false;
  double obstacle_x_m = 0, obstacle_y_m = 0;
  double free_path_m = 0;  // how far the robot could drive along the path's arc
  double keep_m = 0;       // robot_radius_m + safety_margin_m
};

struct CommandDone {
  uint64_t id = 0;
  CommandOutcome outcome = CommandOutcome::kSucceeded;
  double stamp_s = 0;
  Pose2 pose_odom;
  StopReason reason;
};

// Snapshot published at the telemetry rate.
struct StatusSample {
  double stamp_s = 0;
  Pose2 pose_odom;
  double linear_mps = 0, angular_radps = 0;
  double distance_m = 0;
  double left_radps = 0, right_radps = 0;
  bool drives_enabled = false, drive_fault = false;
  uint32_t emcy_code = 0;
  // Safety.
  bool link_timeout = false, laser_stale = false, drive_heartbeat_lost = false, obstacle_stop = false;
  float closest_obstacle_m = 0;
  uint64_t loop_overruns = 0;
  uint64_t cycles = 0;
};

}  // namespace avs::onboard::control
