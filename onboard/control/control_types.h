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
