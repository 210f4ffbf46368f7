// Hardware seen by the control loop: the wheel base, the laser and the
// pan-tilt unit that carries the camera. Backends
// (real CAN drives, the simulator, replay, fakes for tests) implement these.
//
// Lifecycle (STYLE.md, ros2_control): Configure() allocates, opens and validates;
// Activate() brings the device up; Read()/Write() run every control cycle and are
// noexcept, allocation-free and lock-free (RT-safe); Deactivate() brings it down.
// Times are seconds on the loop's monotonic clock.
#pragma once

#include <array>
#include <cstdint>

#include "absl/status/status.h"

namespace avs::onboard::control {

enum class IoResult : uint8_t { kOk, kNoData, kError };

// Wheel feedback, wheel frame: positive = robot moves forward.
struct WheelFeedback {
  double left_rad = 0;      // accumulated wheel angle
  double right_rad = 0;
  double left_radps = 0;    // wheel angular velocity
  double right_radps = 0;
  bool fault = false;            // any axis in fault
  // Every latched fault is a transient communication fault the base is
  // resetting by itself (or will, once its cause has been gone for a hold
  // time): `fault` stays true until the axes are clear. Commands that arrive
  // meanwhile are held at zero velocity, not aborted; the one active when the
  // fault came is aborted all the same.
  bool fault_recovering = false;
  bool heartbeat_lost = false;   // any axis' heartbeat missing
  bool enabled = false;          // every axis in Operation Enabled
  uint32_t emcy_code = 0;        // last EMCY error code, 0 if none
};

class BaseInterface {
 public:
  virtual ~BaseInterface() = default;
  virtual absl::Status Configure() = 0;
  virtual absl::Status Activate() = 0;
  virtual IoResult Read(double now_s, double period_s, WheelFeedback* out) noexcept = 0;
  // Commands wheel velocities (rad/s); `quick_stop` brakes every axis at once.
  virtual IoResult Write(double now_s, double period_s, double left_radps, double right_radps,
                         bool quick_stop) noexcept = 0;
  // Asks faulted axes to reset (only ever on an explicit operator request;
  // a base may reset transient communication faults itself, see
  // WheelFeedback::fault_recovering).
  virtual void RequestFaultReset() noexcept {}
  virtual void Deactivate() = 0;
};

// One planar scan, laser frame; +inf = no return. Fixed size: RT-safe to copy.
struct LaserFrame {
  static constexpr int kMaxRays = 1081;
  double stamp_s = 0;        // loop clock
  float angle_min_rad = 0;
  float angle_increment_rad = 0;
  float range_min_m = 0;
  float range_max_m = 0;
  float scan_time_s = 0;
  int count = 0;
  // Mount pose of the laser in base_link.
  double mount_x_m = 0, mount_y_m = 0, mount_yaw_rad = 0;
  std::array<float, kMaxRays> ranges_m{};
};

class LaserInterface {
 public:
  virtual ~LaserInterface() = default;
  virtual absl::Status Configure() = 0;
  virtual absl::Status Activate() = 0;
  // kOk with a new scan in `*out`, kNoData when none arrived since the last call.
  virtual IoResult Read(double now_s, LaserFrame* out) noexcept = 0;
  virtual void Deactivate() = 0;
};

// The pan-tilt unit's reading. Angles follow command.proto: pan positive left
// (counter-clockwise seen from above), tilt positive UP.
struct PanTiltState {
  double pan_rad = 0;
  double tilt_rad = 0;
  bool in_position = false;  // at the last commanded target, not moving
  bool fault = false;
};

class PanTiltInterface {
 public:
  virtual ~PanTiltInterface() = default;
  virtual absl::Status Configure() = 0;
  virtual absl::Status Activate() = 0;
  virtual IoResult Read(double now_s, PanTiltState* out) noexcept = 0;
  // Commands the target angles (within the unit's limits; the link validates
  // them against LinkCapabilities).
  virtual IoResult Write(double now_s, double pan_rad, double tilt_rad) noexcept = 0;
  virtual void Deactivate() = 0;
};

}  // namespace avs::onboard::control
