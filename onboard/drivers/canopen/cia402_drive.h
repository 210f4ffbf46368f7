// Master side of one CiA 402 axis in velocity mode (DESIGN.md §5 "Drives"):
// supervises the drive's heartbeat, starts the node (NMT), walks the CiA 402
// state machine to Operation Enabled, sends controlword and target velocity
// (RPDO), reads statusword, velocity and position (TPDO) and EMCY, and latches
// faults.
//
// Bring-up: heartbeat heard -> NMT start -> statusword seen -> shutdown (0x06)
// -> switch on (0x07) -> enable operation (0x0F). The target velocity is 0 in
// every RPDO until the drive reports Operation Enabled; when controlword and
// target velocity sit in different RPDOs, the target velocity PDO is sent
// first, so 0 is always written before the enable command.
//
// Faults (AxisFault, a bit set) latch the axis in AxisState::kFault: statusword
// fault bit, EMCY with a non-zero error code, heartbeat lost, boot timeout,
// unexpected boot-up, leaving Operation Enabled without being told, enable
// timeout. A faulted axis is commanded to quick stop (or, when the drive is in
// Fault, held with disable voltage) with target 0. Only RequestFaultReset()
// clears faults: it sends the fault-reset rising edge (bit 7) and, once the
// drive is out of Fault and its heartbeat is alive, leaves the axis disabled;
// Enable() must be called again. Who asks for the reset (an operator, or
// DriveSystem for communication faults, fault_recovery.h) is not this class's
// business; it records what that decision needs: when the fault latched and
// which EMCY codes came with it.
//
// Units: wheel rad/s and wheel radians outward (see drives_config.h), counts
// and counts/s on the bus. Time: `now` is monotonic or simulated time since an
// arbitrary epoch; no clock is read.
//
// RT-safety: OnFrame(), Step() and the command methods are noexcept, allocate
// nothing and take no lock. Not thread-safe: call from the control thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <string_view>

#include "onboard/drivers/canopen/canopen_protocol.h"
#include "onboard/drivers/canopen/cia402.h"
#include "onboard/drivers/canopen/drives_config.h"
#include "onboard/drivers/canopen/heartbeat.h"
#include "onboard/drivers/canopen/pdo.h"
#include "onboard/hal/can/can_frame_buffer.h"

namespace avs::onboard::drivers::canopen {

enum class AxisState : uint8_t {
  kWaitingForDrive,   // no heartbeat heard yet
  kStartingNode,      // NMT start sent; waiting for Operational and a statusword
  kDisabled,          // drive operational, power stage off (ready to switch on)
  kEnabling,          // walking the CiA 402 state machine toward Operation Enabled
  kOperationEnabled,  // following velocity commands
  kQuickStop,         // quick stop commanded by the master
  kFault,             // a fault is latched; see AxisStatus::faults
  kResettingFault,    // RequestFaultReset() in progress
};

// Fault bits (AxisStatus::faults).
enum AxisFault : uint32_t {
  kAxisFaultDrive = 1U << 0,            // statusword fault bit (0x6041 bit 3)
  kAxisFaultEmcy = 1U << 1,             // EMCY with a non-zero error code
  kAxisFaultHeartbeatLost = 1U << 2,    // no heartbeat for heartbeat_timeout_s
  kAxisFaultBootTimeout = 1U << 3,      // no heartbeat within boot_timeout_s of Start()
  kAxisFaultUnexpectedBoot = 1U << 4,   // boot-up message after the node was started
  kAxisFaultUnexpectedState = 1U << 5,  // left Operation Enabled (or Operational) on its own
  kAxisFaultEnableTimeout = 1U << 6,    // not enabled within enable_timeout_s
};

struct AxisStatus {
  AxisState state = AxisState::kWaitingForDrive;
  Cia402State drive_state = Cia402State::kUnknown;  // from the last statusword
  NmtState nmt_state = NmtState::kUnknown;          // from the last heartbeat (or a PDO)
  uint16_t statusword = 0;
  uint16_t controlword = 0;  // last sent
  uint32_t faults = 0;       // AxisFault bits, latched
  uint32_t first_fault = 0;  // the bit that latched first since the last reset
  std::chrono::nanoseconds fault_since{0};  // when the latched fault latched (faults != 0)
  // EMCY error codes received while the current fault is latched (the one that
  // latched it included; 0x0000 "no error" is not counted): the first, and the
  // first that is not a transient communication error (0: none).
  uint16_t fault_emcy_code = 0;
  uint16_t fault_emcy_non_comm_code = 0;
  Emcy last_emcy;
  uint64_t emcy_count = 0;
  bool feedback_valid = false;               // a velocity and a position have been received
  double velocity_radps = 0.0;               // wheel, from 0x606C
  double position_rad = 0.0;                 // wheel angle, unwrapped, from 0x6064
  int32_t velocity_counts_per_s = 0;         // raw 0x606C
  int64_t position_counts = 0;               // 0x6064 unwrapped across int32 wrap-around
  double command_radps = 0.0;                // last SetVelocity(), after clamping
  int32_t target_velocity_counts_per_s = 0;  // last sent 0x60FF
  std::chrono::nanoseconds last_heartbeat{0};
  std::chrono::nanoseconds last_feedback{0};
  uint64_t fault_events = 0;  // times a fault latched
  uint64_t fault_reset_failures = 0;
  uint64_t rejected_commands = 0;  // non-finite velocity commands (replaced by 0)
  uint64_t clamped_commands = 0;   // commands beyond max_velocity_radps
  uint64_t malformed_frames = 0;   // frames with our COB-ids that failed to parse
};

class Cia402Drive {
 public:
  // `axis` must pass ValidateDrivesConfig (DriveSystem::Configure checks it).
  Cia402Drive(const AxisConfig& axis, const DrivesConfig& timing);

  // Starts supervision at `now` (boot timer), forgetting earlier drive state
  // but keeping counters. Call from Activate().
  void Start(std::chrono::nanoseconds now) noexcept;

  // Consumes `frame` if it is this drive's heartbeat, EMCY or TPDO; returns
  // whether it was. `now` is the time of reception.
  bool OnFrame(const CanFrame& frame, std::chrono::nanoseconds now) noexcept;

  // Timeouts (boot, heartbeat, enable) and statusword checks at `now`; may
  // latch faults. Step() runs it too; DriveSystem calls it first so a fault
  // found on one axis stops all axes in the same cycle. Idempotent per `now`.
  void Supervise(std::chrono::nanoseconds now) noexcept;

  // Runs supervision and the state machine and appends this axis's frames
  // (NMT start, RPDOs) to `tx`. Call once per control cycle.
  void Step(std::chrono::nanoseconds now, std::chrono::nanoseconds period, hal::CanFrameBuffer* tx) noexcept;

  // Requests Operation Enabled; false (ignored) while a fault is latched.
  bool Enable() noexcept;
  // Back to ready to switch on (disable operation first when enabled).
  void Disable() noexcept;
  // Quick stop (controlword 0x02); stays until Enable().
  void QuickStop() noexcept;
  // Starts a fault reset; the only way out of AxisState::kFault.
  void RequestFaultReset() noexcept;
  // Wheel velocity command, rad/s. Clamped to +-max_velocity_radps; non-finite
  // values count as rejected and command 0. Applied only while enabled.
  void SetVelocity(double wheel_radps) noexcept;

  const AxisStatus& status() const noexcept { return status_; }
  const AxisConfig& config() const noexcept { return axis_; }
  const AxisScaling& scaling() const noexcept { return scaling_; }
  bool faulted() const noexcept { return status_.faults != 0; }
  // The master's consumer of this drive's heartbeat (drives.heartbeat_timeout_s).
  const HeartbeatConsumer& heartbeat() const noexcept { return heartbeat_; }

 private:
  enum class Demand : uint8_t { kDisabled, kEnabled, kQuickStop };

  void Latch(uint32_t fault, std::chrono::nanoseconds now) noexcept;
  void ClearFaults() noexcept;
  uint16_t ChooseControlword(std::chrono::nanoseconds now) noexcept;
  void EmitRpdos(uint16_t controlword, int32_t target, hal::CanFrameBuffer* tx) noexcept;

  AxisConfig axis_;
  AxisScaling scaling_;
  std::chrono::nanoseconds boot_timeout_;
  std::chrono::nanoseconds enable_timeout_;
  std::chrono::nanoseconds nmt_retry_;
  HeartbeatConsumer heartbeat_;

  AxisStatus status_;
  Demand demand_ = Demand::kDisabled;
  std::chrono::nanoseconds start_time_{0};
  std::chrono::nanoseconds phase_start_{0};  // entry into kEnabling / kResettingFault
  std::chrono::nanoseconds last_nmt_start_{0};
  std::chrono::nanoseconds reset_edge_time_{0};  // last fault-reset rising edge
  std::chrono::nanoseconds supervised_at_{-1};
  bool nmt_start_sent_ = false;
  bool node_started_ = false;  // has been Operational since Start()
  bool statusword_seen_ = false;
  bool statusword_fresh_ = false;  // a statusword arrived since the last Supervise()
  bool reset_requested_ = false;
  bool position_seen_ = false;
  bool velocity_seen_ = false;
  int32_t last_position_raw_ = 0;
};

std::string_view ToString(AxisState state);
// Name of one AxisFault bit ("heartbeat lost", ...).
std::string_view AxisFaultName(uint32_t fault_bit);

}  // namespace avs::onboard::drivers::canopen
