// Typed configuration of the drive bus (the `drives:` section of
// firmware_config/robot.yaml; DESIGN.md §5 "Drives"): heartbeat timing, node
// ids, PDO layout, encoder resolution, gear ratio, direction and velocity
// limit per axis, and the unit conversions they imply.
//
// Units: seconds (`_s`), wheel radians per second (`_radps`), encoder counts.
// `gear_ratio` is motor revolutions per wheel revolution; the encoder sits on
// the motor, so one wheel revolution is encoder_counts_per_rev * gear_ratio
// counts. `invert` flips the sign between wheel and drive (a mirror-mounted
// motor): positive wheel velocity always means "rolls the robot forward".
//
// ParseDrivesConfig() validates everything once at start-up and names file,
// line and key on error (onboard/common/config.h); ValidateDrivesConfig()
// applies the same rules to a config built in code.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "onboard/common/config.h"
#include "onboard/drivers/canopen/pdo.h"

namespace avs::onboard::drivers::canopen {

struct AxisConfig {
  std::string name;                     // unique, e.g. "left"
  uint32_t node_id = 0;                 // CANopen node id, 1..127
  uint32_t encoder_counts_per_rev = 0;  // per motor revolution, after quadrature
  double gear_ratio = 1.0;              // motor revolutions per wheel revolution
  bool invert = false;                  // wheel forward = negative drive velocity
  double max_velocity_radps = 0.0;      // wheel; commands are clamped to +-this
  PdoLayout pdo;                        // default: DefaultPdoLayout(node_id)
};

struct DrivesConfig {
  // The master's own heartbeat (producer, 0x700 + master_node_id).
  double heartbeat_period_s = 0.1;
  // A drive whose heartbeat is silent this long is lost (master consumer).
  double heartbeat_timeout_s = 0.3;
  // A drive must be heard within this long of activation.
  double boot_timeout_s = 5.0;
  // Enabling (and fault reset) must complete within this long.
  double enable_timeout_s = 2.0;
  // What the drives are configured with: their heartbeat period (0x1017) and
  // their consumer timeout for the master's heartbeat (0x1016). The simulator
  // uses these; for real drives they document and cross-check the setup.
  double drive_heartbeat_period_s = 0.1;
  double drive_heartbeat_timeout_s = 0.3;
  uint32_t master_node_id = 127;
  // Transient communication faults (EMCY 0x8110/0x8120/0x8130/0x8140, or the
  // drive's heartbeat lost at the master; fault_recovery.h) are reset by the
  // master itself once the cause has been gone for the hold time, at most
  // max_fault_resets_per_min times per axis in any 60 s (1..60). Every other
  // fault stays latched until an explicit RequestFaultReset().
  bool auto_reset_comm_faults = true;
  uint32_t max_fault_resets_per_min = 3;
  std::vector<AxisConfig> axes;
};

// Reads the keys of the `drives:` mapping `r` into *out, validates them and
// returns r.Finish().
absl::Status ParseDrivesConfig(common::ConfigReader& r, DrivesConfig* out);
// The rules of ParseDrivesConfig for a config built in code; messages name the
// field as "axes[1].node_id".
absl::Status ValidateDrivesConfig(const DrivesConfig& config);

// Wheel <-> drive unit conversion of one axis. Pure, noexcept, RT-safe.
class AxisScaling {
 public:
  explicit AxisScaling(const AxisConfig& axis);

  // Wheel rad/s to drive counts/s, rounded to nearest and saturated to int32.
  int32_t WheelVelocityToCounts(double wheel_radps) const noexcept;
  double CountsToWheelVelocity(int32_t counts_per_s) const noexcept;
  // Accumulated encoder counts to wheel angle in radians.
  double CountsToWheelAngle(int64_t counts) const noexcept;
  double counts_per_wheel_rad() const noexcept { return counts_per_rad_; }
  int sign() const noexcept { return sign_; }

 private:
  double counts_per_rad_;
  int sign_;
};

}  // namespace avs::onboard::drivers::canopen
