// An in-process CAN bus (DESIGN.md §5): any number of endpoints, each a
// CanBusInterface, attached to one bus; every frame one endpoint sends is
// received by every other active endpoint (never by the sender, as on a real
// bus with CAN_RAW_RECV_OWN_MSGS off). It connects the onboard drive master to
// the simulator's drives inside one process (tests, avs-bench) and is the fake
// bus of unit tests.
//
// Implementation and invariants: each endpoint owns one bounded SPSC ring per
// possible sender, allocated in its Configure(); Send() pushes into the rings of
// every active receiver, Receive() pops the ring whose head was sent first (a
// bus-wide sequence number), so frames from one sender arrive in order and
// frames from different senders in send order when the senders are one thread.
// A full ring drops the frame for that receiver only (its rx_dropped counter).
// Send()/Receive() take no lock and never allocate. Each endpoint may be used by
// one thread at a time; different endpoints may live on different threads.
// Endpoint slots are never reused: at most `max_endpoints` endpoints are ever
// configured on one bus. The bus state is shared and may outlive this object.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "onboard/hal/can/can_bus_interface.h"

namespace avs::onboard::hal {

struct InProcessBusOptions {
  size_t max_endpoints = 16;
};

struct InProcessEndpointOptions {
  std::string name = "inproc";
  // Frames buffered per sender before this endpoint drops (rounded up to a power of two).
  size_t rx_capacity = 256;
};

namespace internal {
struct InProcessBusCore;
}

class InProcessBus {
 public:
  explicit InProcessBus(InProcessBusOptions options = {});
  ~InProcessBus();
  InProcessBus(const InProcessBus&) = delete;
  InProcessBus& operator=(const InProcessBus&) = delete;

  // A new, unconfigured endpoint. Its Configure() attaches it to the bus and
  // fails with ResourceExhausted once max_endpoints endpoints were configured.
  std::unique_ptr<CanBusInterface> CreateEndpoint(InProcessEndpointOptions options = {});

  // Fault injection for tests: every endpoint reports `state`; in kBusOff,
  // Send() fails with CanSendResult::kBusOff. kErrorActive restores normal
  // operation. Thread-safe.
  void InjectState(CanBusState state) noexcept;

 private:
  std::shared_ptr<internal::InProcessBusCore> core_;
};

}  // namespace avs::onboard::hal
