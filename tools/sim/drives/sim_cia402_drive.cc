#include "tools/sim/drives/sim_cia402_drive.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace avs::sim {

using canopen::Cia402Command;
using canopen::Cia402State;
using canopen::NmtCommand;
using canopen::NmtState;

absl::Status ParseSimDriveDynamics(common::ConfigReader& r, SimDriveDynamics* out) {
  r.Optional("max_acceleration_radps2", &out->max_acceleration_radps2, common::Range{0.01, 1e5})
      .Optional("quick_stop_deceleration_radps2", &out->quick_stop_deceleration_radps2, common::Range{0.01, 1e5})
      .Optional("tpdo_period_s", &out->tpdo_period_s, common::Range{0.001, 1})
      .Optional("boot_delay_s", &out->boot_delay_s, common::Range{0, 60});
  int option = static_cast<int>(out->abort_connection_option);
  r.Optional("abort_connection_option", &option, common::Range{0, 3});
  out->abort_connection_option = static_cast<AbortConnectionOption>(option);
  return r.Finish();
}

SimDriveOptions MakeSimDriveOptions(const canopen::DrivesConfig& config, size_t axis,
                                    const SimDriveDynamics& dynamics) {
  const canopen::AxisConfig& a = config.axes.at(axis);
  const canopen::AxisScaling scaling(a);
  SimDriveOptions o;
  o.node_id = static_cast<uint8_t>(a.node_id);
  o.master_node_id = static_cast<uint8_t>(config.master_node_id);
  o.pdo = a.pdo;
  o.encoder_counts_per_rev = a.encoder_counts_per_rev;
  o.gear_ratio = a.gear_ratio;
  o.invert = a.invert;
  o.heartbeat_period_s = config.drive_heartbeat_period_s;
  o.master_heartbeat_timeout_s = config.drive_heartbeat_timeout_s;
  o.tpdo_period_s = dynamics.tpdo_period_s;
  o.boot_delay_s = dynamics.boot_delay_s;
  o.profile_acceleration_cps2 = dynamics.max_acceleration_radps2 * scaling.counts_per_wheel_rad();
  o.quick_stop_deceleration_cps2 = dynamics.quick_stop_deceleration_radps2 * scaling.counts_per_wheel_rad();
  o.max_motor_velocity_cps = 2.0 * a.max_velocity_radps * scaling.counts_per_wheel_rad();
  o.abort_connection_option = dynamics.abort_connection_option;
  return o;
}

SimCia402Drive::SimCia402Drive(SimDriveOptions options)
    : options_(std::move(options)),
      tpdo_period_(canopen::SecondsToDuration(options_.tpdo_period_s)),
      boot_delay_(canopen::SecondsToDuration(options_.boot_delay_s)),
      heartbeat_(canopen::SecondsToDuration(options_.heartbeat_period_s)),
      master_(canopen::SecondsToDuration(options_.master_heartbeat_timeout_s)) {}

double SimCia402Drive::counts_per_wheel_rad() const noexcept {
  return options_.encoder_counts_per_rev * options_.gear_ratio / (2 * std::numbers::pi);
}

double SimCia402Drive::wheel_velocity_radps() const noexcept {
  return (options_.invert ? -1.0 : 1.0) * velocity_cps_ / counts_per_wheel_rad();
}

double SimCia402Drive::wheel_angle_rad() const noexcept {
  return (options_.invert ? -1.0 : 1.0) * position_counts_ / counts_per_wheel_rad();
}

uint16_t SimCia402Drive::statusword() const noexcept {
  uint16_t sw = canopen::StatuswordFor(state_) | canopen::kSwRemote;
  if (state_ == Cia402State::kOperationEnabled) {
    const double target =
        std::clamp(static_cast<double>(target_cps_), -options_.max_motor_velocity_cps, options_.max_motor_velocity_cps);
    if ((controlword_ & canopen::kCwHalt) != 0 ? velocity_cps_ == 0.0 : std::abs(velocity_cps_ - target) < 1.0) {
      sw |= canopen::kSwTargetReached;
    }
    if (target != static_cast<double>(target_cps_)) sw |= canopen::kSwInternalLimit;
  }
  return sw;
}

void SimCia402Drive::SetPowered(bool powered) noexcept {
  if (powered == powered_) return;
  powered_ = powered;
  if (!powered) {
    booted_ = false;
    nmt_ = NmtState::kUnknown;
    state_ = Cia402State::kNotReadyToSwitchOn;
    velocity_cps_ = 0.0;  // the wheel coasts; the physics owns it while unpowered
    target_cps_ = 0;
    controlword_ = 0;
    pending_emcy_count_ = 0;
    comm_fault_ = false;
  } else {
    power_on_pending_ = true;
  }
}

void SimCia402Drive::AbortConnection() noexcept {
  if (state_ != Cia402State::kOperationEnabled) return;
  switch (options_.abort_connection_option) {
    case AbortConnectionOption::kNoAction: break;
    case AbortConnectionOption::kFault:
      // Fault reaction on the quick stop ramp (0x605E = 2), then Fault.
      fault_code_ = canopen::kEmcyHeartbeat;
      comm_fault_ = true;
      EnterState(Cia402State::kFaultReactionActive);
      break;
    case AbortConnectionOption::kDisableVoltage: EnterState(Cia402State::kSwitchOnDisabled); break;  // 9
    case AbortConnectionOption::kQuickStop: EnterState(Cia402State::kQuickStopActive); break;        // 11
  }
}

bool SimCia402Drive::CommunicationCausePresent() const noexcept {
  return comm_fault_ && options_.master_heartbeat_timeout_s > 0 && !master_.alive();
}

void SimCia402Drive::InjectFault(uint16_t error_code, bool persistent) noexcept {
  fault_code_ = error_code;
  fault_persistent_ = persistent;
  if (!booted_ || canopen::IsFaultState(state_)) return;
  QueueEmcy(error_code);
  // Fault reaction (0x605E = 2: ramp down on the quick stop ramp) only makes
  // sense with the power stage on.
  const bool powered_stage = state_ == Cia402State::kOperationEnabled || state_ == Cia402State::kQuickStopActive;
  EnterState(powered_stage ? Cia402State::kFaultReactionActive : Cia402State::kFault);
}

void SimCia402Drive::EnterState(Cia402State s) noexcept {
  if (s == state_) return;
  if (s == Cia402State::kQuickStopActive) ++counters_.quick_stops;
  if (canopen::IsFaultState(s) && !canopen::IsFaultState(state_)) ++counters_.faults;
  state_ = s;
}

void SimCia402Drive::QueueEmcy(uint16_t code) noexcept {
  if (pending_emcy_count_ < pending_emcy_.size()) pending_emcy_[pending_emcy_count_++] = code;
}

void SimCia402Drive::Boot(std::chrono::nanoseconds now, CanFrameBuffer* tx) noexcept {
  booted_ = true;
  ++counters_.boots;
  nmt_ = NmtState::kPreOperational;
  // Transition 0 and 1: initialisation done, Switch On Disabled.
  state_ = Cia402State::kSwitchOnDisabled;
  controlword_ = 0;
  target_cps_ = 0;
  master_.Reset();
  comm_fault_ = false;
  heartbeat_.Reset();
  heartbeat_.Due(now);  // the boot-up message starts the heartbeat schedule
  tx->Push(canopen::MakeHeartbeat(options_.node_id, NmtState::kBootUp));
  ++counters_.heartbeats;
  if (fault_persistent_) {
    QueueEmcy(fault_code_);
    EnterState(Cia402State::kFault);
  }
}

void SimCia402Drive::ApplyControlword(uint16_t cw) noexcept {
  const uint16_t previous = controlword_;
  controlword_ = cw;
  const Cia402Command cmd = canopen::DecodeControlword(cw);
  if (cmd == Cia402Command::kFaultReset) {
    // Transition 15 on the rising edge of bit 7, if the cause is gone.
    if ((previous & canopen::kCwFaultReset) == 0 && state_ == Cia402State::kFault && !fault_persistent_ &&
        !CommunicationCausePresent()) {
      fault_code_ = 0;
      comm_fault_ = false;
      state_ = Cia402State::kSwitchOnDisabled;
      QueueEmcy(canopen::kEmcyNoError);
    }
    return;
  }
  switch (state_) {
    case Cia402State::kSwitchOnDisabled:
      if (cmd == Cia402Command::kShutdown) EnterState(Cia402State::kReadyToSwitchOn);  // 2
      break;
    case Cia402State::kReadyToSwitchOn:
      if (cmd == Cia402Command::kSwitchOn) EnterState(Cia402State::kSwitchedOn);               // 3
      if (cmd == Cia402Command::kEnableOperation) EnterState(Cia402State::kOperationEnabled);  // 3 + 4
      if (cmd == Cia402Command::kDisableVoltage || cmd == Cia402Command::kQuickStop) {
        EnterState(Cia402State::kSwitchOnDisabled);  // 7
      }
      break;
    case Cia402State::kSwitchedOn:
      if (cmd == Cia402Command::kEnableOperation) EnterState(Cia402State::kOperationEnabled);  // 4
      if (cmd == Cia402Command::kShutdown) EnterState(Cia402State::kReadyToSwitchOn);          // 6
      if (cmd == Cia402Command::kDisableVoltage || cmd == Cia402Command::kQuickStop) {
        EnterState(Cia402State::kSwitchOnDisabled);  // 10
      }
      break;
    case Cia402State::kOperationEnabled:
      if (cmd == Cia402Command::kSwitchOn) EnterState(Cia402State::kSwitchedOn);              // 5
      if (cmd == Cia402Command::kShutdown) EnterState(Cia402State::kReadyToSwitchOn);         // 8
      if (cmd == Cia402Command::kDisableVoltage) EnterState(Cia402State::kSwitchOnDisabled);  // 9
      if (cmd == Cia402Command::kQuickStop) EnterState(Cia402State::kQuickStopActive);        // 11
      break;
    case Cia402State::kQuickStopActive:
      if (cmd == Cia402Command::kDisableVoltage) EnterState(Cia402State::kSwitchOnDisabled);  // 12
      break;
    default: break;  // not ready, fault reaction, fault: only fault reset acts
  }
}

void SimCia402Drive::OnFrame(const CanFrame& frame, std::chrono::nanoseconds now) noexcept {
  if (!powered_ || !booted_ || frame.extended() || frame.rtr() || frame.error()) return;

  if (frame.id == canopen::kNmtCobId) {
    NmtCommand cmd;
    uint8_t node = 0;
    if (!canopen::ParseNmtCommand(frame, &cmd, &node) || (node != 0 && node != options_.node_id)) return;
    ++counters_.nmt_commands;
    const NmtState before = nmt_;
    switch (cmd) {
      case NmtCommand::kStart:
        nmt_ = NmtState::kOperational;
        if (before != NmtState::kOperational) tpdo_due_now_ = true;
        break;
      case NmtCommand::kStop: nmt_ = NmtState::kStopped; break;
      case NmtCommand::kEnterPreOperational: nmt_ = NmtState::kPreOperational; break;
      case NmtCommand::kResetNode:
      case NmtCommand::kResetCommunication:
        // Reboot: silent for boot_delay_s, then boot-up; the power stage is off.
        booted_ = false;
        power_on_pending_ = false;
        boot_at_ = now + boot_delay_;
        nmt_ = NmtState::kUnknown;
        state_ = Cia402State::kNotReadyToSwitchOn;
        pending_emcy_count_ = 0;
        return;
    }
    // Losing Operational while enabled is a communication error (0x6007).
    if (before == NmtState::kOperational && nmt_ != NmtState::kOperational) AbortConnection();
    return;
  }

  if (frame.id == canopen::HeartbeatCobId(options_.master_node_id)) {
    uint8_t node = 0;
    NmtState s;
    if (canopen::ParseHeartbeat(frame, &node, &s)) master_.OnHeartbeat(now);
    return;
  }

  for (const canopen::PdoMapping& m : options_.pdo.rpdos) {
    if (frame.id != m.cob_id) continue;
    canopen::RxPdoValues v{controlword_, target_cps_};
    uint8_t present = 0;
    // CiA 301: PDOs are processed only in Operational; short PDOs are dropped.
    if (nmt_ != NmtState::kOperational || !canopen::UnpackRpdo(m, frame, &v, &present)) {
      ++counters_.rpdos_ignored;
      return;
    }
    ++counters_.rpdos;
    if ((present & canopen::PdoBit(canopen::PdoObject::kTargetVelocity)) != 0) target_cps_ = v.target_velocity;
    if ((present & canopen::PdoBit(canopen::PdoObject::kControlword)) != 0) ApplyControlword(v.controlword);
    return;
  }
}

void SimCia402Drive::SendTpdos(CanFrameBuffer* tx) noexcept {
  const canopen::TxPdoValues values{
      statusword(), static_cast<int32_t>(std::lround(velocity_cps_)),
      // 0x6064 is an int32 that wraps; keep the low 32 bits.
      static_cast<int32_t>(static_cast<uint32_t>(static_cast<uint64_t>(std::llround(position_counts_))))};
  for (const canopen::PdoMapping& m : options_.pdo.tpdos) {
    if (tx->Push(canopen::PackTpdo(m, values))) ++counters_.tpdos;
  }
  last_tpdo_statusword_ = values.statusword;
}

void SimCia402Drive::Step(std::chrono::nanoseconds now, std::chrono::nanoseconds dt, CanFrameBuffer* tx) noexcept {
  if (!powered_) return;
  if (power_on_pending_) {
    power_on_pending_ = false;
    boot_at_ = now + boot_delay_;
  }
  if (!booted_) {
    if (now < boot_at_) return;
    Boot(now, tx);
  }

  // Heartbeat consumer of the master (CiA 301 §7.2.8.3.2.2): EMCY and what
  // the abort connection option 0x6007 says.
  if (master_.CheckTimeout(now)) {
    ++counters_.master_heartbeat_timeouts;
    QueueEmcy(canopen::kEmcyHeartbeat);
    AbortConnection();
  }

  // Motion: follow the target with the acceleration limit while enabled;
  // ramp down on the quick stop ramp otherwise.
  const double dt_s = std::chrono::duration<double>(dt).count();
  double target = 0.0;
  double accel = options_.quick_stop_deceleration_cps2;
  if (state_ == Cia402State::kOperationEnabled) {
    if ((controlword_ & canopen::kCwHalt) == 0) {
      target = std::clamp(static_cast<double>(target_cps_), -options_.max_motor_velocity_cps,
                          options_.max_motor_velocity_cps);
    }
    accel = options_.profile_acceleration_cps2;
  }
  const double previous = velocity_cps_;
  const double max_change = accel * dt_s;
  velocity_cps_ = previous + std::clamp(target - previous, -max_change, max_change);
  position_counts_ += 0.5 * (previous + velocity_cps_) * dt_s;
  if (velocity_cps_ == 0.0) {
    if (state_ == Cia402State::kQuickStopActive) EnterState(Cia402State::kSwitchOnDisabled);  // 12, option 2
    if (state_ == Cia402State::kFaultReactionActive) EnterState(Cia402State::kFault);         // 14
  }

  if (nmt_ != NmtState::kStopped) {
    for (size_t i = 0; i < pending_emcy_count_; ++i) {
      const uint16_t code = pending_emcy_[i];
      if (tx->Push(canopen::MakeEmcy(options_.node_id, {code, canopen::ErrorRegisterFor(code), {}}))) {
        ++counters_.emcys;
      }
    }
    pending_emcy_count_ = 0;
  }
  if (heartbeat_.Due(now)) {
    if (tx->Push(canopen::MakeHeartbeat(options_.node_id, nmt_))) ++counters_.heartbeats;
  }
  if (nmt_ == NmtState::kOperational) {
    if (tpdo_due_now_ || now >= next_tpdo_ || statusword() != last_tpdo_statusword_) {
      SendTpdos(tx);
      tpdo_due_now_ = false;
      next_tpdo_ = now + tpdo_period_;
    }
  }
}

}  // namespace avs::sim
