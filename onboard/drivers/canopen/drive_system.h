// The drives of one CAN bus as the control loop sees them (DESIGN.md §5
// "Drives", "Control loop: read -> ... -> write"): N CiA 402 axes
// (cia402_drive.h) plus the master's heartbeat producer, with one rule on top:
// any fault stops every axis. A fault on one axis (or a bus-off) latches a
// system stop that quick-stops all other axes; Enable() is refused until
// every axis is clear again.
//
// Clearing: RequestFaultReset() (a person's decision) resets every faulted
// axis. Transient communication faults — e.g. EMCY 0x8130 after the master
// paused longer than the drives' heartbeat consumer time — are reset by the
// system itself once the cause is gone (rules and hold time in
// fault_recovery.h; drives.auto_reset_comm_faults, max_fault_resets_per_min
// per axis in any 60 s), and only when every faulted axis has such a fault;
// anything else stays latched for a person. While such a recovery is under
// way status().recovering is true. When it clears the stop, every velocity
// command is set to 0 (the command that was active when the fault came is
// over) and, if Enable() was the last thing asked for (no Disable() or
// QuickStopAll() since), the axes are enabled again through the normal state
// machine. What the recovery did or declined is in recovery_events() (the
// events of the last Write()), worded by DescribeRecoveryEvent().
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
#include "onboard/drivers/canopen/fault_recovery.h"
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
  bool stop_latched = false;  // every axis held in quick stop until the faults are reset
  // The stop is latched by transient communication faults only and the system
  // is resetting them itself (or will, once the cause has been gone for the
  // hold time): the drive is alive, our heartbeat goes out, the rate limit
  // allows it. False when a person is needed or the drive stays silent.
  bool recovering = false;
  bool all_enabled = false;   // every axis in AxisState::kOperationEnabled
  uint32_t faulted_axes = 0;  // bit i: axis i has a latched fault
  hal::CanBusState bus_state = hal::CanBusState::kStopped;
  uint64_t stop_events = 0;                          // times the system stop latched
  uint64_t auto_fault_resets = 0;                    // automatic fault resets issued (all axes)
  uint64_t auto_fault_reset_failures = 0;            // ... that did not take
  uint64_t faults_left_latched = 0;      // fault latches the recovery declined (needs a person, rate limit, off)
  uint64_t recovery_events_dropped = 0;  // more events in one Write() than recovery_events() holds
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
  // Requests Operation Enabled on every axis; false (the axes untouched) while
  // the stop is latched — the request still stands for an automatic recovery.
  bool Enable() noexcept;
  void Disable() noexcept;
  void QuickStopAll() noexcept;
  // Resets every faulted axis and, once all are clear, the system stop. For
  // a person (or a client acting for one): any fault, no rate limit.
  void RequestFaultReset() noexcept;

  // What the automatic recovery did or declined in the last Write() (fixed
  // capacity; overflow counted in status().recovery_events_dropped).
  std::span<const RecoveryEvent> recovery_events() const noexcept { return {events_.data(), event_count_}; }
  // The hold time of fault_recovery.h (the longer heartbeat consumer time).
  std::chrono::nanoseconds recovery_hold() const noexcept { return hold_; }

  size_t axis_count() const noexcept { return axes_.size(); }
  const Cia402Drive& axis(size_t i) const { return axes_[i]; }
  const AxisStatus& axis_status(size_t i) const { return axes_[i].status(); }
  // Index of the axis called `name` (not RT-safe).
  std::optional<size_t> FindAxis(std::string_view name) const;
  const DriveSystemStatus& status() const noexcept { return status_; }
  const DrivesConfig& config() const noexcept { return config_; }

 private:
  // Per-axis state of the automatic recovery.
  struct AxisRecovery {
    explicit AxisRecovery(ResetRateLimiter l) : limiter(std::move(l)) {}
    ResetRateLimiter limiter;
    FaultDiagnosis diagnosis;               // this cycle's, while faulted
    bool latched = false;                   // faulted at the last Write()
    bool resetting = false;                 // our automatic reset is in progress
    bool reported = false;                  // a "left latched" event went out for this fault
    uint64_t failures_seen = 0;             // AxisStatus::fault_reset_failures seen so far
    std::chrono::nanoseconds hold_from{0};  // the hold runs from the latch (or the last failed reset)
  };

  void UpdateSummary() noexcept;
  // Bookkeeping and decisions of the automatic recovery at `now`; true when
  // every faulted axis has a communication fault the recovery is handling.
  bool AutoRecover(std::chrono::nanoseconds now, bool bus_off) noexcept;
  void Emit(RecoveryEventKind kind, size_t axis, std::chrono::nanoseconds now) noexcept;

  DrivesConfig config_;
  hal::CanBusInterface* bus_;
  std::vector<Cia402Drive> axes_;
  std::vector<AxisRecovery> recovery_;
  std::vector<RecoveryEvent> events_;  // sized in Configure()
  size_t event_count_ = 0;
  std::unique_ptr<hal::CanFrameBuffer> tx_;
  HeartbeatProducer heartbeat_;
  // Our own heartbeat as the drives' consumers see it (drive_heartbeat_timeout_s),
  // fed with every heartbeat the bus accepted.
  HeartbeatConsumer own_heartbeat_;
  std::chrono::nanoseconds hold_{0};
  DriveSystemStatus status_;
  size_t max_rx_per_read_ = 0;
  bool configured_ = false;
  bool active_ = false;
  bool boot_sent_ = false;
  bool reset_pending_ = false;
  bool auto_recovery_ = false;  // the pending reset is the recovery's (not a person's)
  bool enable_wanted_ = false;  // Enable() was the last demand (no Disable()/QuickStopAll() since)
  std::chrono::nanoseconds last_now_{0};
};

}  // namespace avs::onboard::drivers::canopen
