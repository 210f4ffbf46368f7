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

// A validated command, already converted into the odom frame by the link.
struct ControlCommand {
  static constexpr int kMaxWaypoints = 256;
  uint64_t id = 0;
  CommandKind kind = CommandKind::kNone;
  int waypoint_count = 0;
  std::array<Pose2, kMaxWaypoints> waypoints_odom{};
  double max_speed_mps = 0;     // 0 = configured maximum
  double goal_tolerance_m = 0;  // 0 = configured default
  bool align_yaw = false;
  double pan_rad = 0, tilt_rad = 0;
};

enum class CommandOutcome : uint8_t { kSucceeded, kPreempted, kBlocked, kAbortedSafety, kTimedOut };

struct CommandDone {
  uint64_t id = 0;
  CommandOutcome outcome = CommandOutcome::kSucceeded;
  double stamp_s = 0;
  Pose2 pose_odom;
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
