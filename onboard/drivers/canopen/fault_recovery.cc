#include "onboard/drivers/canopen/fault_recovery.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace avs::onboard::drivers::canopen {
namespace {

// The AxisFault bits a communication fault may consist of.
constexpr uint32_t kCommunicationFaultBits =
    kAxisFaultEmcy | kAxisFaultDrive | kAxisFaultHeartbeatLost | kAxisFaultUnexpectedState;

FaultDiagnosis NeedsOperator(uint16_t emcy_code, uint32_t fault_bit) {
  return {FaultClass::kNeedsOperator, emcy_code, fault_bit};
}

}  // namespace

FaultDiagnosis DiagnoseFault(const AxisStatus& s) noexcept {
  if (s.faults == 0) return {};
  if (const uint32_t other = s.faults & ~kCommunicationFaultBits; other != 0) {
    return NeedsOperator(0, other & (~other + 1));  // the lowest such bit
  }
  if (s.fault_emcy_non_comm_code != 0) return NeedsOperator(s.fault_emcy_non_comm_code, kAxisFaultEmcy);
  const bool comm_emcy = s.fault_emcy_code != 0;  // and, from above, every code since the latch is one
  const bool heartbeat_lost = (s.faults & kAxisFaultHeartbeatLost) != 0;
  // A Fault (or an EMCY bit) no communication EMCY explains: unknown cause.
  if ((s.faults & (kAxisFaultDrive | kAxisFaultEmcy)) != 0 && !comm_emcy) {
    return NeedsOperator(0, (s.faults & kAxisFaultDrive) != 0 ? kAxisFaultDrive : kAxisFaultEmcy);
  }
  if ((s.faults & kAxisFaultUnexpectedState) != 0 && !comm_emcy && !heartbeat_lost) {
    return NeedsOperator(0, kAxisFaultUnexpectedState);
  }
  return {FaultClass::kCommunication, s.fault_emcy_code, comm_emcy ? kAxisFaultEmcy : kAxisFaultHeartbeatLost};
}

ResetRateLimiter::ResetRateLimiter(uint32_t max_per_window, std::chrono::nanoseconds window)
    : window_(window), times_(max_per_window) {}

uint32_t ResetRateLimiter::CountAt(std::chrono::nanoseconds now) const noexcept {
  uint32_t n = 0;
  for (size_t i = 0; i < used_; ++i) {
    if (now - times_[i] < window_) ++n;
  }
  return n;
}

bool ResetRateLimiter::TryRecord(std::chrono::nanoseconds now) noexcept {
  if (times_.empty() || CountAt(now) >= times_.size()) return false;
  if (used_ < times_.size()) {
    times_[used_++] = now;
  } else {
    // Full ring, not all in the window: the oldest is outside it.
    times_[next_] = now;
    next_ = (next_ + 1) % times_.size();
  }
  return true;
}

std::string DescribeFaultCause(const FaultDiagnosis& d) {
  if (d.emcy_code != 0) return absl::StrFormat("EMCY 0x%04X", d.emcy_code);
  return std::string(AxisFaultName(d.fault_bit));
}

std::string DescribeRecoveryEvent(const RecoveryEvent& e, std::string_view axis_name) {
  const std::string axis(axis_name);
  const std::string cause = DescribeFaultCause(e.diagnosis);
  switch (e.kind) {
    case RecoveryEventKind::kResetIssued:
      return absl::StrCat("drives: fault reset after ", cause, " on axis ", axis, " (", e.resets_this_minute, " of ",
                          e.max_resets_per_minute, " this minute)");
    case RecoveryEventKind::kResetDone:
      return absl::StrCat("drives: axis ", axis, " out of fault after the reset (", cause, "), enabling again");
    case RecoveryEventKind::kResetFailed:
      return absl::StrCat("drives: fault reset on axis ", axis, " did not take (", cause,
                          "); trying again once the cause has been gone for the hold time");
    case RecoveryEventKind::kNeedsOperator: {
      std::string what = cause;
      if (e.diagnosis.emcy_code != 0) {
        absl::StrAppend(&what, " (", std::string(EmcyErrorClass(e.diagnosis.emcy_code)), ")");
      } else if (e.diagnosis.fault_bit == kAxisFaultDrive || e.diagnosis.fault_bit == kAxisFaultEmcy) {
        absl::StrAppend(&what, " with no communication EMCY to explain it");
      }
      return absl::StrCat("drives: axis ", axis, ": ", what,
                          " is not a communication fault: latched, a person must check the drive and reset it");
    }
    case RecoveryEventKind::kRateLimited:
      return absl::StrCat("drives: axis ", axis, ": ", cause, " not reset: ", e.resets_this_minute,
                          " automatic resets in the last minute already (drives.max_fault_resets_per_min: ",
                          e.max_resets_per_minute, "); latched until the minute has passed or an explicit reset");
    case RecoveryEventKind::kAutoResetOff:
      return absl::StrCat("drives: axis ", axis, ": ", cause,
                          " not reset (drives.auto_reset_comm_faults: false); latched until an explicit reset");
  }
  return "drives: unknown recovery event";
}

}  // namespace avs::onboard::drivers::canopen
