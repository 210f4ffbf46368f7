// SocketCAN transport (DESIGN.md §5): a raw CAN socket (PF_CAN, CAN_RAW) bound
// to a named interface such as can0 or vcan0.
//
// Configure() opens and binds the socket (non-blocking), enables error frames
// (CAN_RAW_ERR_FILTER: bus-off, controller, protocol, transceiver, no-ACK,
// TX timeout, restarted) and opens a netlink route socket for restarts.
// Error frames are decoded (can_error.h) into state() and counters(); they are
// not returned by Receive().
//
// Bus-off: Send() fails with kBusOff; a restart of the controller is requested
// through rtnetlink (IFLA_CAN_RESTART, needs CAP_NET_ADMIN) at most
// `recovery.max_restarts` times per activation, `recovery.restart_delay` apart.
// An automatic restart configured on the interface (ip link ... restart-ms) is
// recognised too (CAN_ERR_RESTARTED). Restart requests and their
// acknowledgements are non-blocking and happen inside Send()/Receive(), which
// read CLOCK_MONOTONIC for the restart delay (this is the hardware edge).
//
// Where the kernel has no CAN support or the interface does not exist,
// Configure() fails with a message that says so (Unavailable / NotFound).
#pragma once

#include <atomic>
#include <chrono>
#include <string>
#include <vector>

#include "onboard/hal/can/can_bus_interface.h"
#include "onboard/hal/can/can_counters.h"
#include "onboard/hal/can/can_error.h"

namespace avs::onboard::hal {

struct SocketCanOptions {
  std::string interface = "can0";
  BusOffRecoveryOptions recovery;
  // SO_RCVBUF in bytes; 0 keeps the system default.
  int receive_buffer_bytes = 0;
};

struct SocketCanStats {
  uint64_t restart_requests = 0;  // rtnetlink restart requests sent
  uint64_t restart_failures = 0;  // requests the kernel refused (e.g. EPERM without CAP_NET_ADMIN)
  uint64_t fd_frames_ignored = 0;
};

class SocketCanBus final : public CanBusInterface {
 public:
  explicit SocketCanBus(SocketCanOptions options);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  absl::Status Configure() override;
  absl::Status Activate() override;
  absl::Status Deactivate() override;
  CanSendResult Send(const CanFrame& frame) noexcept override;
  CanReceiveResult Receive(CanFrame* frame) noexcept override;
  CanBusState state() const noexcept override;
  CanBusCounters counters() const noexcept override { return counters_.Snapshot(); }
  const std::string& name() const noexcept override { return options_.interface; }

  SocketCanStats stats() const noexcept;

  // Names of the network interfaces of type CAN (ARPHRD_CAN: can*, vcan*, slcan*)
  // on this machine. Not RT-safe.
  static std::vector<std::string> ListCanInterfaces();

 private:
  void HandleErrorFrame(const CanFrame& frame) noexcept;
  void Service() noexcept;  // bus-off recovery and netlink acknowledgements

  SocketCanOptions options_;
  int fd_ = -1;
  int netlink_fd_ = -1;
  int ifindex_ = 0;
  uint32_t netlink_seq_ = 0;
  std::atomic<bool> active_{false};
  CanErrorStateTracker tracker_;
  BusOffRecovery recovery_;
  std::atomic<CanBusState> state_{CanBusState::kStopped};
  AtomicCanCounters counters_;
  std::atomic<uint64_t> restart_requests_{0}, restart_failures_{0}, fd_ignored_{0};
};

}  // namespace avs::onboard::hal
