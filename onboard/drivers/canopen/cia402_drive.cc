#include "onboard/drivers/canopen/cia402_drive.h"

#include <cmath>

namespace avs::onboard::drivers::canopen {

Cia402Drive::Cia402Drive(const AxisConfig& axis, const DrivesConfig& timing)
    : axis_(axis),
      scaling_(axis),
      boot_timeout_(SecondsToDuration(timing.boot_timeout_s)),
      enable_timeout_(SecondsToDuration(timing.enable_timeout_s)),
      nmt_retry_(SecondsToDuration(timing.heartbeat_timeout_s)),
      heartbeat_(SecondsToDuration(timing.heartbeat_timeout_s)) {}

void Cia402Drive::Start(std::chrono::nanoseconds now) noexcept {
  AxisStatus fresh;
  fresh.emcy_count = status_.emcy_count;
  fresh.fault_events = status_.fault_events;
  fresh.fault_reset_failures = status_.fault_reset_failures;
  fresh.rejected_commands = status_.rejected_commands;
  fresh.clamped_commands = status_.clamped_commands;
  fresh.malformed_frames = status_.malformed_frames;
  status_ = fresh;
  heartbeat_.Reset();
  demand_ = Demand::kDisabled;
  start_time_ = now;
  phase_start_ = now;
  last_nmt_start_ = now;
  nmt_start_sent_ = node_started_ = statusword_seen_ = statusword_fresh_ = false;
  reset_requested_ = position_seen_ = velocity_seen_ = false;
  last_position_raw_ = 0;
  supervised_at_ = std::chrono::nanoseconds(-1);
}

void Cia402Drive::Latch(uint32_t fault, std::chrono::nanoseconds now) noexcept {
  if (status_.state == AxisState::kResettingFault) {
    // A new fault report while resetting: the reset did not take.
    ++status_.fault_reset_failures;
    status_.state = AxisState::kFault;
  }
  if ((status_.faults & fault) == fault) return;
  if (status_.faults == 0) {
    status_.first_fault = fault;
    status_.fault_since = now;
    status_.fault_emcy_code = 0;
    status_.fault_emcy_non_comm_code = 0;
    ++status_.fault_events;
  }
  status_.faults |= fault;
}

void Cia402Drive::ClearFaults() noexcept {
  status_.faults = 0;
  status_.first_fault = 0;
  status_.fault_emcy_code = 0;
  status_.fault_emcy_non_comm_code = 0;
}

bool Cia402Drive::OnFrame(const CanFrame& frame, std::chrono::nanoseconds now) noexcept {
  if (frame.extended() || frame.rtr() || frame.error()) return false;
  const uint32_t node = axis_.node_id;

  if (frame.id == HeartbeatCobId(node)) {
    uint8_t from = 0;
    NmtState state = NmtState::kUnknown;
    if (!ParseHeartbeat(frame, &from, &state)) {
      ++status_.malformed_frames;
      return true;
    }
    heartbeat_.OnHeartbeat(now);
    status_.last_heartbeat = now;
    if (state == NmtState::kBootUp) {
      // A node that boots loses its CiA 402 state (CiA 301 §7.3.2.2: boot-up
      // is followed by Pre-operational).
      if (node_started_) Latch(kAxisFaultUnexpectedBoot, now);
      node_started_ = nmt_start_sent_ = statusword_seen_ = false;
      status_.drive_state = Cia402State::kUnknown;
      status_.nmt_state = NmtState::kPreOperational;
      return true;
    }
    if (status_.nmt_state == NmtState::kOperational && state != NmtState::kOperational) {
      if (status_.state == AxisState::kEnabling || status_.state == AxisState::kOperationEnabled) {
        Latch(kAxisFaultUnexpectedState, now);
      }
      nmt_start_sent_ = statusword_seen_ = false;
    }
    status_.nmt_state = state;
    if (state == NmtState::kOperational) node_started_ = true;
    return true;
  }

  if (frame.id == EmcyCobId(node)) {
    uint8_t from = 0;
    Emcy emcy;
    if (!ParseEmcy(frame, &from, &emcy)) {
      ++status_.malformed_frames;
      return true;
    }
    status_.last_emcy = emcy;
    ++status_.emcy_count;
    if (emcy.error_code != kEmcyNoError) {
      Latch(kAxisFaultEmcy, now);
      if (status_.fault_emcy_code == 0) status_.fault_emcy_code = emcy.error_code;
      if (status_.fault_emcy_non_comm_code == 0 && !IsTransientCommunicationEmcy(emcy.error_code)) {
        status_.fault_emcy_non_comm_code = emcy.error_code;
      }
    }
    return true;
  }

  for (const PdoMapping& m : axis_.pdo.tpdos) {
    if (frame.id != m.cob_id) continue;
    TxPdoValues v;
    uint8_t present = 0;
    if (!UnpackTpdo(m, frame, &v, &present)) {
      ++status_.malformed_frames;
      return true;
    }
    if ((present & PdoBit(PdoObject::kStatusword)) != 0) {
      status_.statusword = v.statusword;
      status_.drive_state = DecodeStatusword(v.statusword);
      statusword_seen_ = statusword_fresh_ = true;
    }
    if ((present & PdoBit(PdoObject::kVelocityActual)) != 0) {
      status_.velocity_counts_per_s = v.velocity_actual;
      status_.velocity_radps = scaling_.CountsToWheelVelocity(v.velocity_actual);
      velocity_seen_ = true;
    }
    if ((present & PdoBit(PdoObject::kPositionActual)) != 0) {
      if (position_seen_) {
        // Modular difference: correct across the int32 wrap of 0x6064.
        status_.position_counts +=
            static_cast<int32_t>(static_cast<uint32_t>(v.position_actual) - static_cast<uint32_t>(last_position_raw_));
      } else {
        status_.position_counts = v.position_actual;
      }
      last_position_raw_ = v.position_actual;
      status_.position_rad = scaling_.CountsToWheelAngle(status_.position_counts);
      position_seen_ = true;
    }
    status_.feedback_valid = velocity_seen_ && position_seen_;
    status_.last_feedback = now;
    // PDOs are only exchanged in Operational (CiA 301 §7.3.2.2).
    if (status_.nmt_state != NmtState::kOperational) {
      status_.nmt_state = NmtState::kOperational;
      node_started_ = true;
    }
    return true;
  }
  return false;
}

void Cia402Drive::Supervise(std::chrono::nanoseconds now) noexcept {
  if (now == supervised_at_) return;
  supervised_at_ = now;
  if (!heartbeat_.ever_heard() && now - start_time_ > boot_timeout_) Latch(kAxisFaultBootTimeout, now);
  if (heartbeat_.CheckTimeout(now)) Latch(kAxisFaultHeartbeatLost, now);
  if (statusword_fresh_) {
    if (IsFaultState(status_.drive_state) && status_.state != AxisState::kResettingFault) {
      Latch(kAxisFaultDrive, now);
    } else if (status_.state == AxisState::kOperationEnabled && status_.drive_state != Cia402State::kOperationEnabled) {
      Latch(kAxisFaultUnexpectedState, now);
    }
  }
  if (status_.state == AxisState::kEnabling && now - phase_start_ > enable_timeout_) {
    Latch(kAxisFaultEnableTimeout, now);
  }
  statusword_fresh_ = false;
}

namespace {
// ChooseControlword() result meaning "send no RPDO this cycle".
constexpr uint16_t kNoRpdo = 0xFFFF;
}  // namespace

// Picks the controlword for this cycle and updates status_.state.
uint16_t Cia402Drive::ChooseControlword(std::chrono::nanoseconds now) noexcept {
  const Cia402State ds = status_.drive_state;
  const bool comm_ok = heartbeat_.alive() && status_.nmt_state == NmtState::kOperational && statusword_seen_;

  if (reset_requested_) {
    reset_requested_ = false;
    if (status_.faults != 0 && status_.state != AxisState::kResettingFault) {
      status_.state = AxisState::kResettingFault;
      phase_start_ = now;
    }
  }
  if (status_.state == AxisState::kResettingFault) {
    if (now - phase_start_ > enable_timeout_) {
      ++status_.fault_reset_failures;
      status_.state = AxisState::kFault;
    } else if (comm_ok && ds != Cia402State::kUnknown && !IsFaultState(ds)) {
      ClearFaults();
      demand_ = Demand::kDisabled;
      status_.state = AxisState::kDisabled;
      return ControlwordFor(Cia402Command::kShutdown);
    } else if (IsFaultState(ds)) {
      // Rising edge of bit 7 (CiA 402-2 §6.3.1.1): the previous controlword had
      // it clear (kFault sends 0x00/0x02). Repeat the edge periodically in case
      // the drive ignored it while the fault condition was still present.
      const bool high = (status_.controlword & kCwFaultReset) != 0;
      if (high && now - reset_edge_time_ >= nmt_retry_) return ControlwordFor(Cia402Command::kDisableVoltage);
      if (!high) reset_edge_time_ = now;
      return ControlwordFor(Cia402Command::kFaultReset);
    } else {
      return ControlwordFor(Cia402Command::kDisableVoltage);
    }
  }
  if (status_.faults != 0) {
    status_.state = AxisState::kFault;
    return IsFaultState(ds) ? ControlwordFor(Cia402Command::kDisableVoltage)
                            : ControlwordFor(Cia402Command::kQuickStop);
  }
  if (!heartbeat_.ever_heard()) {
    status_.state = AxisState::kWaitingForDrive;
    return kNoRpdo;
  }
  if (!comm_ok) {
    status_.state = AxisState::kStartingNode;
    return kNoRpdo;
  }
  switch (demand_) {
    case Demand::kQuickStop: {
      status_.state = AxisState::kQuickStop;
      return ControlwordFor(Cia402Command::kQuickStop);
    }
    case Demand::kDisabled:
      status_.state = AxisState::kDisabled;
      // Disable operation first (ramps down per 0x605C), then shutdown.
      return ds == Cia402State::kOperationEnabled ? ControlwordFor(Cia402Command::kSwitchOn)
                                                  : ControlwordFor(Cia402Command::kShutdown);
    case Demand::kEnabled:
      if (ds == Cia402State::kOperationEnabled) {
        status_.state = AxisState::kOperationEnabled;
        return ControlwordFor(Cia402Command::kEnableOperation);
      }
      if (status_.state != AxisState::kEnabling) {
        status_.state = AxisState::kEnabling;
        phase_start_ = now;
      }
      switch (ds) {
        case Cia402State::kReadyToSwitchOn: return ControlwordFor(Cia402Command::kSwitchOn);
        case Cia402State::kSwitchedOn: return ControlwordFor(Cia402Command::kEnableOperation);
        case Cia402State::kQuickStopActive: return ControlwordFor(Cia402Command::kQuickStop);  // let it finish
        default: return ControlwordFor(Cia402Command::kShutdown);
      }
  }
  return kNoRpdo;
}

void Cia402Drive::EmitRpdos(uint16_t controlword, int32_t target, hal::CanFrameBuffer* tx) noexcept {
  const RxPdoValues values{controlword, target};
  // Target velocity first, so it is never written after the enable command.
  for (const bool with_target : {true, false}) {
    for (const PdoMapping& m : axis_.pdo.rpdos) {
      if (PdoContains(m, PdoObject::kTargetVelocity) == with_target) tx->Push(PackRpdo(m, values));
    }
  }
}

void Cia402Drive::Step(std::chrono::nanoseconds now, std::chrono::nanoseconds /*period*/,
                       hal::CanFrameBuffer* tx) noexcept {
  Supervise(now);

  // NMT start for a node that waits in Pre-operational (after boot-up). A
  // node someone put in Stopped is left alone.
  if (heartbeat_.alive() && status_.nmt_state == NmtState::kPreOperational &&
      (!nmt_start_sent_ || now - last_nmt_start_ >= nmt_retry_)) {
    tx->Push(MakeNmtCommand(NmtCommand::kStart, static_cast<uint8_t>(axis_.node_id)));
    nmt_start_sent_ = true;
    last_nmt_start_ = now;
  }

  const uint16_t cw = ChooseControlword(now);
  if (cw == kNoRpdo) return;
  const int32_t target =
      status_.state == AxisState::kOperationEnabled ? scaling_.WheelVelocityToCounts(status_.command_radps) : 0;
  EmitRpdos(cw, target, tx);
  status_.controlword = cw;
  status_.target_velocity_counts_per_s = target;
}

bool Cia402Drive::Enable() noexcept {
  if (status_.faults != 0 || status_.state == AxisState::kResettingFault) return false;
  demand_ = Demand::kEnabled;
  return true;
}

void Cia402Drive::Disable() noexcept { demand_ = Demand::kDisabled; }
void Cia402Drive::QuickStop() noexcept { demand_ = Demand::kQuickStop; }
void Cia402Drive::RequestFaultReset() noexcept { reset_requested_ = true; }

void Cia402Drive::SetVelocity(double wheel_radps) noexcept {
  if (!std::isfinite(wheel_radps)) {
    ++status_.rejected_commands;
    status_.command_radps = 0.0;
    return;
  }
  const double max = axis_.max_velocity_radps;
  if (wheel_radps > max || wheel_radps < -max) {
    ++status_.clamped_commands;
    wheel_radps = wheel_radps > 0 ? max : -max;
  }
  status_.command_radps = wheel_radps;
}

std::string_view ToString(AxisState state) {
  switch (state) {
    case AxisState::kWaitingForDrive: return "waiting for drive";
    case AxisState::kStartingNode: return "starting node";
    case AxisState::kDisabled: return "disabled";
    case AxisState::kEnabling: return "enabling";
    case AxisState::kOperationEnabled: return "operation enabled";
    case AxisState::kQuickStop: return "quick stop";
    case AxisState::kFault: return "fault";
    case AxisState::kResettingFault: return "resetting fault";
  }
  return "invalid";
}

std::string_view AxisFaultName(uint32_t fault_bit) {
  switch (fault_bit) {
    case kAxisFaultDrive: return "drive fault";
    case kAxisFaultEmcy: return "emergency message";
    case kAxisFaultHeartbeatLost: return "heartbeat lost";
    case kAxisFaultBootTimeout: return "boot timeout";
    case kAxisFaultUnexpectedBoot: return "unexpected boot-up";
    case kAxisFaultUnexpectedState: return "unexpected state change";
    case kAxisFaultEnableTimeout: return "enable timeout";
  }
  return "unknown";
}

}  // namespace avs::onboard::drivers::canopen
