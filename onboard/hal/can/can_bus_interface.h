// The one interface every CAN transport implements (DESIGN.md §5 "CAN"):
// SocketCAN (socket_can_bus.h), UDP in the cannelloni format (udp_can_bus.h)
// and the in-process bus (in_process_bus.h, also the fake for tests).
//
// Lifecycle (STYLE.md "Hardware and real time"): Configure() validates options,
// opens sockets and allocates every buffer; Activate() starts traffic;
// Send()/Receive() run in the control loop; Deactivate() stops traffic. The
// lifecycle calls are not RT-safe and return absl::Status.
//
// RT contract of Send()/Receive()/state()/counters(): noexcept, no heap
// allocation, no locks, non-blocking. One thread calls Send() and one thread
// calls Receive() (they may be the same thread); counters() and state() may be
// read from any thread (relaxed atomics).
//
// Error frames (CanFrame::kError) that a transport receives are decoded into
// state() and counters() and are not returned by Receive().
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "onboard/hal/can/can_frame.h"

namespace avs::onboard::hal {

// Fault confinement state of the controller (ISO 11898-1 §12; linux/can/netlink.h
// enum can_state). kStopped: not configured or deactivated.
enum class CanBusState : uint8_t { kErrorActive, kErrorWarning, kErrorPassive, kBusOff, kStopped };

enum class CanSendResult : uint8_t {
  kOk,            // queued for transmission
  kQueueFull,     // transmit queue full; frame dropped (counted in tx_dropped)
  kBusOff,        // controller is bus-off; frame dropped
  kNotActive,     // Activate() has not been called (or Deactivate() has)
  kInvalidFrame,  // frame.IsValid() is false
  kIoError,       // the OS refused the frame (counted in errors)
};

enum class CanReceiveResult : uint8_t {
  kFrame,      // *frame holds a received data or RTR frame
  kEmpty,      // nothing to read now
  kNotActive,  // Activate() has not been called (or Deactivate() has)
  kIoError,    // the OS reported an error (counted in errors); try again next cycle
};

// Monotonic counters since Configure().
struct CanBusCounters {
  uint64_t tx_frames = 0;       // frames accepted by Send()
  uint64_t rx_frames = 0;       // frames returned by Receive()
  uint64_t tx_dropped = 0;      // frames Send() could not queue (full, bus-off)
  uint64_t rx_dropped = 0;      // frames lost before Receive() saw them (overrun, sequence gaps)
  uint64_t errors = 0;          // error frames, malformed packets, OS errors
  uint64_t bus_off_events = 0;  // transitions into kBusOff
  uint64_t restarts = 0;        // bus-off recoveries attempted by the transport
};

std::string_view ToString(CanBusState state);
std::string_view ToString(CanSendResult result);
std::string_view ToString(CanReceiveResult result);

class CanBusInterface {
 public:
  virtual ~CanBusInterface() = default;

  virtual absl::Status Configure() = 0;
  virtual absl::Status Activate() = 0;
  virtual absl::Status Deactivate() = 0;

  // Queues one frame. RT-safe (see header comment).
  virtual CanSendResult Send(const CanFrame& frame) noexcept = 0;
  // Takes the oldest received frame, if any. Never blocks. RT-safe.
  virtual CanReceiveResult Receive(CanFrame* frame) noexcept = 0;

  virtual CanBusState state() const noexcept = 0;
  virtual CanBusCounters counters() const noexcept = 0;
  // Human-readable name from the options (e.g. "can0", "udp:127.0.0.1:20000").
  virtual const std::string& name() const noexcept = 0;
};

}  // namespace avs::onboard::hal
