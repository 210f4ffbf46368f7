#include "onboard/drivers/canopen/drive_system.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::onboard::drivers::canopen {

std::string_view ToString(DriveIoResult result) {
  switch (result) {
    case DriveIoResult::kOk: return "ok";
    case DriveIoResult::kNotActive: return "not active";
    case DriveIoResult::kBusError: return "bus error";
    case DriveIoResult::kTxIncomplete: return "tx incomplete";
  }
  return "invalid";
}

namespace {
constexpr std::chrono::seconds kResetWindow(60);
// Per axis and Write(): at most a done/failed and an issued/declined event.
constexpr size_t kEventsPerAxis = 2;
}  // namespace

DriveSystem::DriveSystem(DrivesConfig config, hal::CanBusInterface* bus)
    : config_(std::move(config)),
      bus_(bus),
      heartbeat_(SecondsToDuration(config_.heartbeat_period_s)),
      own_heartbeat_(SecondsToDuration(config_.drive_heartbeat_timeout_s)),
      hold_(SecondsToDuration(std::max(config_.heartbeat_timeout_s, config_.drive_heartbeat_timeout_s))) {}

absl::Status DriveSystem::Configure() {
  if (configured_) return absl::FailedPreconditionError("drive system: already configured");
  if (bus_ == nullptr) return absl::InvalidArgumentError("drive system: no CAN bus");
  AVS_RETURN_IF_ERROR(ValidateDrivesConfig(config_));
  if (config_.axes.size() > 32) return absl::InvalidArgumentError("drives.axes: at most 32 axes per bus");
  axes_.reserve(config_.axes.size());
  for (const AxisConfig& a : config_.axes) axes_.emplace_back(a, config_);
  recovery_.reserve(axes_.size());
  for (size_t i = 0; i < axes_.size(); ++i) {
    recovery_.emplace_back(ResetRateLimiter(config_.max_fault_resets_per_min, kResetWindow));
  }
  events_.resize(axes_.size() * kEventsPerAxis);
  // Per cycle: NMT start + up to 4 RPDOs per axis, and the master heartbeat.
  tx_ = std::make_unique<hal::CanFrameBuffer>(axes_.size() * 5 + 4);
  // Per axis and cycle a drive sends at most a few TPDOs, a heartbeat and an
  // EMCY; leave generous room for bursts but bound the work per Read().
  max_rx_per_read_ = 64 + axes_.size() * 32;
  configured_ = true;
  return absl::OkStatus();
}

absl::Status DriveSystem::Activate(std::chrono::nanoseconds now) {
  if (!configured_) return absl::FailedPreconditionError("drive system: Activate() before Configure()");
  for (Cia402Drive& a : axes_) a.Start(now);
  heartbeat_.Reset();
  own_heartbeat_.Reset();
  for (size_t i = 0; i < recovery_.size(); ++i) {
    AxisRecovery& r = recovery_[i];
    r.limiter.Clear();
    r.diagnosis = {};
    r.latched = r.resetting = r.reported = false;
    r.failures_seen = axes_[i].status().fault_reset_failures;
    r.hold_from = now;
  }
  event_count_ = 0;
  DriveSystemStatus fresh;
  fresh.stop_events = status_.stop_events;
  fresh.auto_fault_resets = status_.auto_fault_resets;
  fresh.auto_fault_reset_failures = status_.auto_fault_reset_failures;
  fresh.faults_left_latched = status_.faults_left_latched;
  fresh.recovery_events_dropped = status_.recovery_events_dropped;
  status_ = fresh;
  boot_sent_ = reset_pending_ = auto_recovery_ = enable_wanted_ = false;
  last_now_ = now;
  active_ = true;
  return absl::OkStatus();
}

absl::Status DriveSystem::Deactivate() {
  if (!active_) return absl::OkStatus();
  QuickStopAll();
  const DriveIoResult r = Write(last_now_, std::chrono::nanoseconds(0));
  active_ = false;
  if (r != DriveIoResult::kOk) {
    return absl::UnavailableError(
        absl::StrCat("drive system: final quick stop not sent (", std::string(ToString(r)), ")"));
  }
  return absl::OkStatus();
}

DriveIoResult DriveSystem::Read(std::chrono::nanoseconds now) noexcept {
  if (!active_) return DriveIoResult::kNotActive;
  last_now_ = now;
  DriveIoResult result = DriveIoResult::kOk;
  hal::CanFrame frame;
  for (size_t i = 0; i < max_rx_per_read_; ++i) {
    const hal::CanReceiveResult r = bus_->Receive(&frame);
    if (r == hal::CanReceiveResult::kEmpty) break;
    if (r == hal::CanReceiveResult::kNotActive) {
      result = DriveIoResult::kNotActive;
      break;
    }
    if (r == hal::CanReceiveResult::kIoError) {
      result = DriveIoResult::kBusError;
      break;
    }
    ++status_.frames_received;
    bool claimed = false;
    for (Cia402Drive& a : axes_) {
      if (a.OnFrame(frame, now)) {
        claimed = true;
        break;
      }
    }
    if (!claimed) ++status_.unknown_frames;
  }
  status_.bus_state = bus_->state();
  if (status_.bus_state == hal::CanBusState::kBusOff && result == DriveIoResult::kOk) result = DriveIoResult::kBusError;
  return result;
}

DriveIoResult DriveSystem::Write(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept {
  if (!active_) return DriveIoResult::kNotActive;
  last_now_ = now;
  status_.bus_state = bus_->state();
  const bool bus_off = status_.bus_state == hal::CanBusState::kBusOff;

  bool any_fault = bus_off;
  for (Cia402Drive& a : axes_) {
    a.Supervise(now);
    any_fault = any_fault || a.faulted();
  }
  own_heartbeat_.CheckTimeout(now);
  event_count_ = 0;
  const bool recovery_owns_faults = AutoRecover(now, bus_off);
  if (reset_pending_ && !any_fault) {
    reset_pending_ = false;
    status_.stop_latched = false;
    if (auto_recovery_) {
      auto_recovery_ = false;
      // The command that was active when the fault came is over: nothing
      // moves until the caller commands again.
      for (Cia402Drive& a : axes_) a.SetVelocity(0.0);
      if (enable_wanted_) {
        for (Cia402Drive& a : axes_) a.Enable();
      }
    }
  }
  if (any_fault && !status_.stop_latched) {
    status_.stop_latched = true;
    ++status_.stop_events;
  }
  status_.recovering = status_.stop_latched && recovery_owns_faults;
  if (status_.stop_latched) {
    for (Cia402Drive& a : axes_) {
      if (!a.faulted()) a.QuickStop();
    }
  }

  tx_->Clear();
  const bool heartbeat_due = heartbeat_.Due(now);
  if (heartbeat_due) {
    tx_->Push(MakeHeartbeat(static_cast<uint8_t>(config_.master_node_id),
                            boot_sent_ ? NmtState::kOperational : NmtState::kBootUp));
    boot_sent_ = true;
    status_.last_heartbeat_sent = now;
  }
  for (Cia402Drive& a : axes_) a.Step(now, period, tx_.get());

  DriveIoResult result = DriveIoResult::kOk;
  const std::span<const hal::CanFrame> frames = tx_->frames();
  for (size_t i = 0; i < frames.size(); ++i) {
    const hal::CanSendResult r = bus_->Send(frames[i]);
    if (r == hal::CanSendResult::kOk) {
      if (i == 0 && heartbeat_due) own_heartbeat_.OnHeartbeat(now);
      continue;
    }
    ++status_.send_failures;
    if (r == hal::CanSendResult::kNotActive) return DriveIoResult::kNotActive;
    result = (r == hal::CanSendResult::kBusOff || r == hal::CanSendResult::kIoError) ? DriveIoResult::kBusError
                                                                                     : DriveIoResult::kTxIncomplete;
  }
  if (tx_->overflows() > 0 && result == DriveIoResult::kOk) result = DriveIoResult::kTxIncomplete;
  UpdateSummary();
  return result;
}

void DriveSystem::Emit(RecoveryEventKind kind, size_t axis, std::chrono::nanoseconds now) noexcept {
  switch (kind) {
    case RecoveryEventKind::kResetIssued: ++status_.auto_fault_resets; break;
    case RecoveryEventKind::kResetFailed: ++status_.auto_fault_reset_failures; break;
    case RecoveryEventKind::kNeedsOperator:
    case RecoveryEventKind::kRateLimited:
    case RecoveryEventKind::kAutoResetOff: ++status_.faults_left_latched; break;
    case RecoveryEventKind::kResetDone: break;
  }
  if (event_count_ == events_.size()) {
    ++status_.recovery_events_dropped;
    return;
  }
  const AxisRecovery& r = recovery_[axis];
  RecoveryEvent& e = events_[event_count_++];
  e.kind = kind;
  e.axis = static_cast<uint8_t>(axis);
  e.diagnosis = r.diagnosis;
  e.resets_this_minute = r.limiter.CountAt(now);
  e.max_resets_per_minute = r.limiter.max_per_window();
  e.at = now;
}

bool DriveSystem::AutoRecover(std::chrono::nanoseconds now, bool bus_off) noexcept {
  // Bookkeeping: new latches, resets that took or failed, this cycle's diagnosis.
  bool any = false, all_comm = true;
  for (size_t i = 0; i < axes_.size(); ++i) {
    const AxisStatus& s = axes_[i].status();
    AxisRecovery& r = recovery_[i];
    if (!axes_[i].faulted()) {
      if (r.resetting) Emit(RecoveryEventKind::kResetDone, i, now);
      r.latched = r.resetting = r.reported = false;
      r.failures_seen = s.fault_reset_failures;
      continue;
    }
    any = true;
    if (!r.latched) {
      r.latched = true;
      r.reported = false;
      r.hold_from = s.fault_since;
    }
    r.diagnosis = DiagnoseFault(s);
    if (s.fault_reset_failures != r.failures_seen) {
      r.failures_seen = s.fault_reset_failures;
      if (r.resetting) {
        r.resetting = false;
        r.reported = false;
        r.hold_from = now;  // the cause has to be gone for the hold time again
        Emit(RecoveryEventKind::kResetFailed, i, now);
      }
    }
    if (r.diagnosis.fault_class != FaultClass::kCommunication) all_comm = false;
  }
  if (!any) return false;

  // Decisions. Reports of a fault left latched wait for the hold time, so an
  // EMCY that trails the statusword is part of the diagnosis.
  const bool enabled = config_.auto_reset_comm_faults;
  const bool own_heartbeat_steady = own_heartbeat_.SteadyFor(now, hold_);
  bool handling = all_comm && enabled && !bus_off && own_heartbeat_.alive();
  for (size_t i = 0; i < axes_.size(); ++i) {
    Cia402Drive& a = axes_[i];
    AxisRecovery& r = recovery_[i];
    if (!a.faulted() || r.resetting) continue;
    const bool settled = now - r.hold_from >= hold_;
    if (r.diagnosis.fault_class != FaultClass::kCommunication) {
      if (settled && !r.reported) {
        r.reported = true;
        Emit(RecoveryEventKind::kNeedsOperator, i, now);
      }
      continue;
    }
    if (!enabled) {
      if (settled && !r.reported) {
        r.reported = true;
        Emit(RecoveryEventKind::kAutoResetOff, i, now);
      }
      continue;
    }
    // Another axis needs a person, or our bus is off: the stop stays anyway.
    if (!all_comm || bus_off) continue;
    if (!a.heartbeat().alive()) handling = false;  // a silent drive: nothing to wait for
    if (r.limiter.CountAt(now) >= r.limiter.max_per_window()) {
      handling = false;
      if (!r.reported) {
        r.reported = true;
        Emit(RecoveryEventKind::kRateLimited, i, now);
      }
      continue;
    }
    if (!settled || !own_heartbeat_steady || !a.heartbeat().SteadyFor(now, hold_)) continue;
    r.limiter.TryRecord(now);
    r.resetting = true;
    a.RequestFaultReset();
    reset_pending_ = true;
    auto_recovery_ = true;
    Emit(RecoveryEventKind::kResetIssued, i, now);
  }
  return handling;
}

void DriveSystem::UpdateSummary() noexcept {
  status_.faulted_axes = 0;
  status_.all_enabled = !axes_.empty();
  for (size_t i = 0; i < axes_.size(); ++i) {
    if (axes_[i].faulted()) status_.faulted_axes |= 1U << i;
    if (axes_[i].status().state != AxisState::kOperationEnabled) status_.all_enabled = false;
  }
}

bool DriveSystem::SetWheelVelocities(std::span<const double> wheel_radps) noexcept {
  if (wheel_radps.size() != axes_.size()) return false;
  bool ok = true;
  for (size_t i = 0; i < axes_.size(); ++i) {
    const uint64_t rejected = axes_[i].status().rejected_commands;
    axes_[i].SetVelocity(wheel_radps[i]);
    ok = ok && axes_[i].status().rejected_commands == rejected;
  }
  return ok;
}

bool DriveSystem::Enable() noexcept {
  enable_wanted_ = true;
  if (status_.stop_latched) return false;
  bool ok = true;
  for (Cia402Drive& a : axes_) ok = a.Enable() && ok;
  return ok;
}

void DriveSystem::Disable() noexcept {
  enable_wanted_ = false;
  for (Cia402Drive& a : axes_) a.Disable();
}

void DriveSystem::QuickStopAll() noexcept {
  enable_wanted_ = false;
  for (Cia402Drive& a : axes_) a.QuickStop();
}

void DriveSystem::RequestFaultReset() noexcept {
  for (Cia402Drive& a : axes_) {
    if (a.faulted()) a.RequestFaultReset();
  }
  reset_pending_ = true;
  auto_recovery_ = false;  // a person's reset: the caller enables again
}

std::optional<size_t> DriveSystem::FindAxis(std::string_view name) const {
  for (size_t i = 0; i < axes_.size(); ++i) {
    if (axes_[i].config().name == name) return i;
  }
  return std::nullopt;
}

}  // namespace avs::onboard::drivers::canopen
