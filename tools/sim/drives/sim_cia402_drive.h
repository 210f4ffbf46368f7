// A simulated CiA 402 motor controller in profile velocity mode that answers
// the CANopen subset of DESIGN.md §5 the way a real drive does (§6 "Drives
// answer the CAN protocol of §5 exactly as real ones would"):
//
//   - power-on: silent for boot_delay_s, then the boot-up message (0x700+n,
//     0x00) and Pre-operational (CiA 301 §7.3.2.2);
//   - NMT start/stop/pre-operational/reset node/reset communication;
//   - heartbeat producer (0x1017) and heartbeat consumer of the master
//     (0x1016): on timeout an EMCY 0x8130 and, when Operation Enabled, what
//     the abort connection option 0x6007 says: quick stop (3, the default),
//     disable voltage (2), fault (1: fault reaction, then Fault with error
//     0x8130, which a fault reset clears only once the master's heartbeat is
//     heard again — the cause is gone), or nothing (0);
//   - the CiA 402 state machine driven by the controlword (RPDO), quick stop
//     option 2 (ramp down on 0x6085, then Switch On Disabled), fault reaction
//     (ramp down, then Fault), fault reset on the rising edge of bit 7;
//   - RPDO (controlword, target velocity) accepted only in Operational; TPDO
//     (statusword, velocity actual, position actual) every tpdo_period_s and
//     on every statusword change; EMCY on faults and on fault reset (0x0000);
//   - velocity following with an acceleration limit (0x6083), position
//     integration in encoder counts.
//
// Units on the bus: counts and counts/s of the motor encoder. For the physics
// it exposes the wheel angular velocity (after the gear and the mounting
// sign, positive = rolls the robot forward, same convention as
// onboard/drivers/canopen/drives_config.h). With the power stage off (any
// state but Operation Enabled, Quick Stop Active, Fault Reaction Active) the
// motor is braked to rest at the quick-stop deceleration.
//
// Time is simulated: Step(now, dt) and OnFrame(frame, now) take it as
// arguments; nothing here reads a clock. RT-safe: noexcept, no allocation
// after construction. Single-threaded.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>

#include "absl/status/status.h"
#include "onboard/common/config.h"
#include "onboard/drivers/canopen/canopen_protocol.h"
#include "onboard/drivers/canopen/cia402.h"
#include "onboard/drivers/canopen/drives_config.h"
#include "onboard/drivers/canopen/heartbeat.h"
#include "onboard/drivers/canopen/pdo.h"
#include "onboard/hal/can/can_frame_buffer.h"

namespace avs::sim {

namespace canopen = ::avs::onboard::drivers::canopen;
using ::avs::onboard::hal::CanFrame;
using ::avs::onboard::hal::CanFrameBuffer;

// Object 0x6007, abort connection option code (CiA 402-2): what a drive in
// Operation Enabled does when it loses the master (heartbeat timeout, NMT
// leaving Operational).
enum class AbortConnectionOption : uint8_t {
  kNoAction = 0,
  kFault = 1,
  kDisableVoltage = 2,
  kQuickStop = 3,
};

struct SimDriveOptions {
  uint8_t node_id = 1;
  uint8_t master_node_id = 127;
  canopen::PdoLayout pdo;  // as configured in the drive; must match the master's
  uint32_t encoder_counts_per_rev = 4096;
  double gear_ratio = 1.0;                    // motor revolutions per wheel revolution
  bool invert = false;                        // mounting: wheel forward = negative motor direction
  double heartbeat_period_s = 0.1;            // 0x1017
  double master_heartbeat_timeout_s = 0.3;    // 0x1016; 0 disables the consumer
  double tpdo_period_s = 0.01;                // TPDO event timer (0x1800:5)
  double boot_delay_s = 0.05;                 // power-on to boot-up message
  double profile_acceleration_cps2 = 1e6;     // 0x6083, counts/s^2
  double quick_stop_deceleration_cps2 = 2e6;  // 0x6085, counts/s^2
  double max_motor_velocity_cps = 1e7;        // 0x6080; targets are clamped to +-this
  AbortConnectionOption abort_connection_option = AbortConnectionOption::kQuickStop;  // 0x6007
};

// Drive dynamics in wheel units, the simulator's side of the drive setup.
//
//   sim_drives: {max_acceleration_radps2: 20, quick_stop_deceleration_radps2: 40,
//                tpdo_period_s: 0.01, boot_delay_s: 0.05, abort_connection_option: 3}
struct SimDriveDynamics {
  double max_acceleration_radps2 = 20.0;
  double quick_stop_deceleration_radps2 = 40.0;
  double tpdo_period_s = 0.01;
  double boot_delay_s = 0.05;
  // 0x6007 of every drive: 0 no action, 1 fault, 2 disable voltage, 3 quick stop.
  AbortConnectionOption abort_connection_option = AbortConnectionOption::kQuickStop;
};
absl::Status ParseSimDriveDynamics(common::ConfigReader& r, SimDriveDynamics* out);

// The drive behind axis `axis` of `config` (node id, PDO layout, encoder, gear,
// heartbeat settings drive_heartbeat_period_s / drive_heartbeat_timeout_s),
// with `dynamics` converted to counts. The motor speed limit is twice the
// axis's max_velocity_radps. Requires a valid config and axis < axes.size().
SimDriveOptions MakeSimDriveOptions(const canopen::DrivesConfig& config, size_t axis,
                                    const SimDriveDynamics& dynamics = {});

struct SimDriveCounters {
  uint64_t rpdos = 0;
  uint64_t rpdos_ignored = 0;  // received outside Operational, or too short
  uint64_t tpdos = 0;
  uint64_t heartbeats = 0;
  uint64_t emcys = 0;
  uint64_t nmt_commands = 0;
  uint64_t master_heartbeat_timeouts = 0;
  uint64_t quick_stops = 0;  // entries into Quick Stop Active
  uint64_t faults = 0;       // entries into Fault Reaction Active / Fault
  uint64_t boots = 0;
};

class SimCia402Drive {
 public:
  explicit SimCia402Drive(SimDriveOptions options);

  // Processes one frame seen on the bus at `now`.
  void OnFrame(const CanFrame& frame, std::chrono::nanoseconds now) noexcept;
  // Advances the drive from the previous step to `now` (dt = time since it)
  // and appends the frames it transmits to `tx`. The first Step() after
  // construction or SetPowered(true) is power-on.
  void Step(std::chrono::nanoseconds now, std::chrono::nanoseconds dt, CanFrameBuffer* tx) noexcept;

  // Test and scenario hooks.
  // A device fault with EMCY `error_code`: fault reaction, then Fault. A
  // persistent fault survives fault reset until ClearFault().
  void InjectFault(uint16_t error_code, bool persistent = false) noexcept;
  void ClearFault() noexcept { fault_persistent_ = false; }
  // Power loss (silent on the bus, motor coasts to rest, state lost) and
  // power return (boots again).
  void SetPowered(bool powered) noexcept;

  // Observables.
  double wheel_velocity_radps() const noexcept;  // for the physics
  double wheel_angle_rad() const noexcept;
  double motor_velocity_cps() const noexcept { return velocity_cps_; }
  double position_counts() const noexcept { return position_counts_; }
  canopen::Cia402State state() const noexcept { return state_; }
  canopen::NmtState nmt_state() const noexcept { return nmt_; }
  uint16_t statusword() const noexcept;
  uint16_t controlword() const noexcept { return controlword_; }
  int32_t target_velocity_cps() const noexcept { return target_cps_; }
  bool booted() const noexcept { return booted_; }
  const SimDriveCounters& counters() const noexcept { return counters_; }
  const SimDriveOptions& options() const noexcept { return options_; }

 private:
  void Boot(std::chrono::nanoseconds now, CanFrameBuffer* tx) noexcept;
  // Lost the master while Operation Enabled: act on 0x6007.
  void AbortConnection() noexcept;
  // A fault from lost communication whose cause (no master heartbeat) remains.
  bool CommunicationCausePresent() const noexcept;
  void ApplyControlword(uint16_t cw) noexcept;
  void EnterState(canopen::Cia402State s) noexcept;
  void QueueEmcy(uint16_t code) noexcept;
  void SendTpdos(CanFrameBuffer* tx) noexcept;
  double counts_per_wheel_rad() const noexcept;

  SimDriveOptions options_;
  std::chrono::nanoseconds tpdo_period_;
  std::chrono::nanoseconds boot_delay_;
  canopen::HeartbeatProducer heartbeat_;
  canopen::HeartbeatConsumer master_;

  bool powered_ = true;
  bool power_on_pending_ = true;
  bool booted_ = false;
  std::chrono::nanoseconds boot_at_{0};
  canopen::NmtState nmt_ = canopen::NmtState::kUnknown;
  canopen::Cia402State state_ = canopen::Cia402State::kNotReadyToSwitchOn;
  uint16_t controlword_ = 0;
  int32_t target_cps_ = 0;
  double velocity_cps_ = 0.0;
  double position_counts_ = 0.0;
  uint16_t fault_code_ = 0;
  bool fault_persistent_ = false;
  bool comm_fault_ = false;  // the latched Fault came from AbortConnection()
  uint16_t last_tpdo_statusword_ = 0;
  bool tpdo_due_now_ = false;
  std::chrono::nanoseconds next_tpdo_{0};
  std::array<uint16_t, 4> pending_emcy_{};
  size_t pending_emcy_count_ = 0;
  SimDriveCounters counters_;
};

}  // namespace avs::sim
