#include "onboard/drivers/canopen/drive_system.h"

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

DriveSystem::DriveSystem(DrivesConfig config, hal::CanBusInterface* bus)
    : config_(std::move(config)), bus_(bus), heartbeat_(SecondsToDuration(config_.heartbeat_period_s)) {}

absl::Status DriveSystem::Configure() {
  if (configured_) return absl::FailedPreconditionError("drive system: already configured");
  if (bus_ == nullptr) return absl::InvalidArgumentError("drive system: no CAN bus");
  AVS_RETURN_IF_ERROR(ValidateDrivesConfig(config_));
  if (config_.axes.size() > 32) return absl::InvalidArgumentError("drives.axes: at most 32 axes per bus");
  axes_.reserve(config_.axes.size());
  for (const AxisConfig& a : config_.axes) axes_.emplace_back(a, config_);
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
  const uint64_t stop_events = status_.stop_events;
  status_ = DriveSystemStatus{};
  status_.stop_events = stop_events;
  boot_sent_ = reset_pending_ = false;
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
  if (reset_pending_ && !any_fault) {
    reset_pending_ = false;
    status_.stop_latched = false;
  }
  if (any_fault && !status_.stop_latched) {
    status_.stop_latched = true;
    ++status_.stop_events;
  }
  if (status_.stop_latched) {
    for (Cia402Drive& a : axes_) {
      if (!a.faulted()) a.QuickStop();
    }
  }

  tx_->Clear();
  if (heartbeat_.Due(now)) {
    tx_->Push(MakeHeartbeat(static_cast<uint8_t>(config_.master_node_id),
                            boot_sent_ ? NmtState::kOperational : NmtState::kBootUp));
    boot_sent_ = true;
    status_.last_heartbeat_sent = now;
  }
  for (Cia402Drive& a : axes_) a.Step(now, period, tx_.get());

  DriveIoResult result = DriveIoResult::kOk;
  for (const hal::CanFrame& f : tx_->frames()) {
    const hal::CanSendResult r = bus_->Send(f);
    if (r == hal::CanSendResult::kOk) continue;
    ++status_.send_failures;
    if (r == hal::CanSendResult::kNotActive) return DriveIoResult::kNotActive;
    result = (r == hal::CanSendResult::kBusOff || r == hal::CanSendResult::kIoError) ? DriveIoResult::kBusError
                                                                                     : DriveIoResult::kTxIncomplete;
  }
  if (tx_->overflows() > 0 && result == DriveIoResult::kOk) result = DriveIoResult::kTxIncomplete;
  UpdateSummary();
  return result;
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
  if (status_.stop_latched) return false;
  bool ok = true;
  for (Cia402Drive& a : axes_) ok = a.Enable() && ok;
  return ok;
}

void DriveSystem::Disable() noexcept {
  for (Cia402Drive& a : axes_) a.Disable();
}

void DriveSystem::QuickStopAll() noexcept {
  for (Cia402Drive& a : axes_) a.QuickStop();
}

void DriveSystem::RequestFaultReset() noexcept {
  for (Cia402Drive& a : axes_) {
    if (a.faulted()) a.RequestFaultReset();
  }
  reset_pending_ = true;
}

std::optional<size_t> DriveSystem::FindAxis(std::string_view name) const {
  for (size_t i = 0; i < axes_.size(); ++i) {
    if (axes_[i].config().name == name) return i;
  }
  return std::nullopt;
}

}  // namespace avs::onboard::drivers::canopen
