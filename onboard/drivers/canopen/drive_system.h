// The drives of one CAN bus as the control loop sees them (DESIGN.md §5
// "Drives", "Control loop: read -> ... -> write"): N CiA 402 axes
// (cia402_drive.h) plus the master's heartbeat producer, with one rule on top:
// any fault stops every axis. A fault on one axis (or a bus-off) latches a
// system stop that quick-stops all other axes; Enable() is refused until
// RequestFaultReset() has cleared every axis.
//
// Lifecycle (STYLE.md): Configure() validates the config and allocates;
// Activate(now) starts supervision (the bus must already be active);
// Read(now) drains received frames into the axes (call first in the cycle);
// Write(now, period) runs the axes and sends NMT, RPDOs and the master
// heartbeat (call last); Deactivate() sends a final quick stop.
//
// RT-safety: Read(), Write(), SetWheelVelocities() and the command methods are
// noexcept, allocate nothing and take no lock. Single-threaded (control loop).
// The master's heartbeat (0x700 + master_node_id) is a boot-up message on the
// first Write() and then NMT state Operational every heartbeat_period_s.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "onboard/drivers/canopen/cia402_drive.h"
#include "onboard/drivers/canopen/drives_config.h"
#include "onboard/drivers/canopen/heartbeat.h"
#include "onboard/hal/can/can_bus_interface.h"
#include "onboard/hal/can/can_frame_buffer.h"

namespace avs::onboard::drivers::canopen {

enum class DriveIoResult : uint8_t {
  kOk,
  kNotActive,     // not activated (or the bus is not active)
  kBusError,      // the bus reported an I/O error or is bus-off
  kTxIncomplete,  // some frames could not be queued (counted in send_failures)
};

struct DriveSystemStatus {
  bool stop_latched = false;  // every axis held in quick stop until RequestFaultReset()
  bool all_enabled = false;   // every axis in AxisState::kOperationEnabled
  uint32_t faulted_axes = 0;  // bit i: axis i has a latched fault
  hal::CanBusState bus_state = hal::CanBusState::kStopped;
  uint64_t stop_events = 0;                          // times the system stop latched
  std::chrono::nanoseconds last_heartbeat_sent{-1};  // time of the master's last heartbeat (-1: none)
  uint64_t frames_received = 0;
  uint64_t unknown_frames = 0;  // received frames no axis claimed
  uint64_t send_failures = 0;
};

std::string_view ToString(DriveIoResult result);

class DriveSystem {
 public:
  // `bus` must outlive this object; its lifecycle is the caller's.
  DriveSystem(DrivesConfig config, hal::CanBusInterface* bus);

  absl::Status Configure();
  absl::Status Activate(std::chrono::nanoseconds now);
  absl::Status Deactivate();

  DriveIoResult Read(std::chrono::nanoseconds now) noexcept;
  DriveIoResult Write(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept;

  // One wheel velocity per axis in config order, rad/s. False (nothing
  // changed) if the size differs from axis_count(); non-finite entries
  // command 0 for that axis and make the call return false.
  bool SetWheelVelocities(std::span<const double> wheel_radps) noexcept;
  // Requests Operation Enabled on every axis; false while the stop is latched.
  bool Enable() noexcept;
  void Disable() noexcept;
  void QuickStopAll() noexcept;
  // Resets every faulted axis and, once all are clear, the system stop.
  void RequestFaultReset() noexcept;

  size_t axis_count() const noexcept { return axes_.size(); }
  const Cia402Drive& axis(size_t i) const { return axes_[i]; }
  const AxisStatus& axis_status(size_t i) const { return axes_[i].status(); }
  // Index of the axis called `name` (not RT-safe).
  std::optional<size_t> FindAxis(std::string_view name) const;
  const DriveSystemStatus& status() const noexcept { return status_; }
  const DrivesConfig& config() const noexcept { return config_; }

 private:
  void UpdateSummary() noexcept;

  DrivesConfig config_;
  hal::CanBusInterface* bus_;
  std::vector<Cia402Drive> axes_;
  std::unique_ptr<hal::CanFrameBuffer> tx_;
  HeartbeatProducer heartbeat_;
  DriveSystemStatus status_;
  size_t max_rx_per_read_ = 0;
  bool configured_ = false;
  bool active_ = false;
  bool boot_sent_ = false;
  bool reset_pending_ = false;
  std::chrono::nanoseconds last_now_{0};
};

}  // namespace avs::onboard::drivers::canopen
