// Decoding of controller error frames and the bus-off recovery policy, shared by
// the SocketCAN and UDP transports (DESIGN.md §5: "error frames enabled, bus-off
// handled").
//
// Error frames follow linux/can/error.h: the error class is a bit set in the
// identifier (CAN_ERR_BUSOFF, CAN_ERR_CRTL, ...), details are in data[1]
// (controller state), data[2..3] (protocol violation) and, with CAN_ERR_CNT,
// data[6..7] (transmit/receive error counters).
//
// Everything here is pure (time is an argument), noexcept and allocation-free.
#pragma once

#include <chrono>
#include <cstdint>

#include "onboard/hal/can/can_bus_interface.h"
#include "onboard/hal/can/can_frame.h"

namespace avs::onboard::hal {

// One error frame, decoded.
struct CanErrorInfo {
  uint32_t error_class = 0;  // CAN_ERR_* class bits
  bool tx_timeout = false;
  bool lost_arbitration = false;
  bool protocol_violation = false;
  bool transceiver = false;
  bool no_ack = false;
  bool bus_off = false;
  bool bus_error = false;
  bool restarted = false;
  // Controller details (CAN_ERR_CRTL, data[1]).
  bool rx_overflow = false;
  bool tx_overflow = false;
  bool warning = false;         // RX or TX error counter reached the warning level (96)
  bool passive = false;         // RX or TX error counter reached error passive (128)
  bool back_to_active = false;  // CAN_ERR_CRTL_ACTIVE
  // Error counters (CAN_ERR_CNT, data[6..7]); valid when has_error_counters.
  bool has_error_counters = false;
  uint8_t tx_error_count = 0;
  uint8_t rx_error_count = 0;
};

// False when `frame` is not an error frame (then *info is untouched).
bool DecodeCanErrorFrame(const CanFrame& frame, CanErrorInfo* info) noexcept;

// Follows the fault-confinement state through a stream of error frames.
class CanErrorStateTracker {
 public:
  // Applies one error frame and returns the new state.
  CanBusState Apply(const CanErrorInfo& info) noexcept;
  void Reset(CanBusState state = CanBusState::kErrorActive) noexcept { state_ = state; }
  CanBusState state() const noexcept { return state_; }

 private:
  CanBusState state_ = CanBusState::kErrorActive;
};

struct BusOffRecoveryOptions {
  // Restarts attempted per activation; 0 disables recovery (stay bus-off).
  uint32_t max_restarts = 3;
  // Wait between entering bus-off (or a failed attempt) and the next restart.
  std::chrono::nanoseconds restart_delay = std::chrono::milliseconds(100);
};

// Bounded bus-off recovery: after bus-off, at most `max_restarts` restarts per
// activation, each `restart_delay` after the previous event. Time is any
// monotonic clock (SocketCAN passes CLOCK_MONOTONIC).
class BusOffRecovery {
 public:
  explicit BusOffRecovery(BusOffRecoveryOptions options = {}) : options_(options) {}

  // Restores the full budget (call from Activate()).
  void Reset() noexcept {
    attempts_ = 0;
    pending_ = false;
  }
  // The controller entered bus-off at `now` (repeated calls keep the first time).
  void OnBusOff(std::chrono::nanoseconds now) noexcept {
    if (!pending_) {
      pending_ = true;
      due_ = now + options_.restart_delay;
    }
  }
  // The controller is error-active again.
  void OnRecovered() noexcept { pending_ = false; }
  // True when a restart should be attempted now; consumes one attempt and
  // schedules the next one `restart_delay` later in case this one fails.
  bool ShouldRestart(std::chrono::nanoseconds now) noexcept {
    if (!pending_ || attempts_ >= options_.max_restarts || now < due_) return false;
    ++attempts_;
    due_ = now + options_.restart_delay;
    return true;
  }

  uint32_t attempts() const noexcept { return attempts_; }
  bool exhausted() const noexcept { return attempts_ >= options_.max_restarts; }
  bool pending() const noexcept { return pending_; }

 private:
  BusOffRecoveryOptions options_;
  uint32_t attempts_ = 0;
  bool pending_ = false;
  std::chrono::nanoseconds due_{0};
};

}  // namespace avs::onboard::hal
