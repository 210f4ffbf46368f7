// Automatic reset of transient communication faults: the one exception to
// "fault reset only on explicit request" (DESIGN.md §5 "Drives").
//
// Why: a master that pauses longer than the drives' heartbeat consumer time
// (0x1016, drives.drive_heartbeat_timeout_s) — a CPU hiccup, a page fault
// storm — makes every drive report EMCY 0x8130 and drop out of Operation
// Enabled. Nothing is wrong with the drives, and once our heartbeat is back
// the cause is gone; latching that fault until a person comes would leave a
// robot dead for a hiccup.
//
// Which faults (DiagnoseFault): an axis's latched fault is a communication
// fault (FaultClass::kCommunication) when
//   - every latched AxisFault bit is one of: EMCY, drive fault (statusword
//     bit 3), heartbeat lost, unexpected state change; and
//   - every EMCY code received since the fault latched is a transient
//     communication error, kTransientCommunicationEmcyCodes in
//     canopen_protocol.h: 0x8110 CAN overrun, 0x8120 error passive, 0x8130
//     heartbeat / life guard, 0x8140 recovered from bus-off; and
//   - the fault is explained: such an EMCY came with it, or — for an axis that
//     went silent, or left Operation Enabled without entering Fault — the
//     master's own consumer lost the drive's heartbeat (the master's view of
//     the same CiA 301 error 0x8130).
// Everything else needs a person (FaultClass::kNeedsOperator) and stays
// latched until RequestFaultReset(): over-current, over-temperature,
// following error, any other EMCY code (0x8100 generic communication and
// 0x8150 CAN-ID collision included), a drive in Fault with no EMCY to say why,
// a drive that rebooted (unexpected boot-up), boot and enable timeouts.
//
// When (DriveSystem): once the cause is gone — the drive's heartbeat has come
// without a gap for the hold time, our own heartbeat has gone out without a
// gap for the hold time, and the fault has been latched for the hold time (so
// an EMCY that trails the statusword is seen before deciding) — the master
// issues the fault reset through the normal CiA 402 state machine (Fault ->
// Switch on disabled -> Ready to switch on -> ... -> Operation enabled), at
// most max_fault_resets_per_min times per axis in any 60 s (ResetRateLimiter).
// The hold time is the longer of the two heartbeat consumer times
// (heartbeat_timeout_s, drive_heartbeat_timeout_s): a run of heartbeats that
// long is one neither consumer would have faulted on.
//
// What happens is reported as RecoveryEvents (plain structs, RT-safe to
// produce), worded off the RT thread by DescribeRecoveryEvent, e.g.
//   "drives: fault reset after EMCY 0x8130 on axis left (1 of 3 this minute)".
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "onboard/drivers/canopen/cia402_drive.h"

namespace avs::onboard::drivers::canopen {

enum class FaultClass : uint8_t {
  kNone,           // no fault latched
  kCommunication,  // the master may reset it once the cause is gone
  kNeedsOperator,  // latched until RequestFaultReset()
};

struct FaultDiagnosis {
  FaultClass fault_class = FaultClass::kNone;
  // The EMCY code that decided (the first since the latch for kCommunication,
  // the first non-communication one for kNeedsOperator); 0: no EMCY decided.
  uint16_t emcy_code = 0;
  // With emcy_code 0: the AxisFault bit that decided (kAxisFaultHeartbeatLost
  // for a silent drive, kAxisFaultDrive for a Fault no EMCY explains, ...).
  uint32_t fault_bit = 0;
};

// The class of the fault latched on an axis (rules above). Pure, RT-safe.
FaultDiagnosis DiagnoseFault(const AxisStatus& status) noexcept;

// At most `max_per_window` events in any `window`: a ring of the last
// max_per_window event times. The constructor allocates; the rest is
// noexcept, allocation-free and RT-safe.
class ResetRateLimiter {
 public:
  ResetRateLimiter(uint32_t max_per_window, std::chrono::nanoseconds window);

  // Events recorded in (now - window, now].
  uint32_t CountAt(std::chrono::nanoseconds now) const noexcept;
  // Records an event at `now` unless the window is full; false if it is.
  bool TryRecord(std::chrono::nanoseconds now) noexcept;
  void Clear() noexcept { used_ = 0; }
  uint32_t max_per_window() const noexcept { return static_cast<uint32_t>(times_.size()); }

 private:
  std::chrono::nanoseconds window_;
  std::vector<std::chrono::nanoseconds> times_;
  size_t next_ = 0;  // slot of the oldest event once the ring is full
  size_t used_ = 0;
};

enum class RecoveryEventKind : uint8_t {
  kResetIssued,    // an automatic fault reset was sent to the axis
  kResetDone,      // the axis is out of Fault after it; enabling follows
  kResetFailed,    // the reset did not take (a new fault, or the drive stayed in Fault)
  kNeedsOperator,  // not a communication fault: latched until an explicit reset
  kRateLimited,    // a communication fault, but this minute's resets are used up
  kAutoResetOff,   // a communication fault, but drives.auto_reset_comm_faults is false
};

// One thing the automatic recovery did or declined to do. Plain and fixed
// size: produced on the control thread, worded elsewhere.
struct RecoveryEvent {
  RecoveryEventKind kind = RecoveryEventKind::kResetIssued;
  uint8_t axis = 0;  // index into DrivesConfig::axes
  FaultDiagnosis diagnosis;
  uint32_t resets_this_minute = 0;  // including this one for kResetIssued
  uint32_t max_resets_per_minute = 0;
  std::chrono::nanoseconds at{0};
};

// "EMCY 0x8130" or, without a deciding code, the fault bit's name ("heartbeat lost").
std::string DescribeFaultCause(const FaultDiagnosis& diagnosis);
// One log line, starting "drives: ". Not RT-safe (allocates).
std::string DescribeRecoveryEvent(const RecoveryEvent& event, std::string_view axis_name);

}  // namespace avs::onboard::drivers::canopen
