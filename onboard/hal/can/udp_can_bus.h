// CAN over UDP in the cannelloni format (DESIGN.md §5): connects the onboard
// process to a simulator in another process, or to a remote bus through a
// cannelloni gateway. Wire format: cannelloni_codec.h.
//
// Options name a local IPv4 address/port to bind (port 0 picks a free port,
// readable with local_port() after Configure()) and the remote address/port
// every frame is sent to. Only datagrams from the remote address and port are
// accepted; others are counted (stats().foreign_datagrams) and dropped.
//
// Send() encodes one frame per datagram (sequence numbers 0..255, wrapping);
// Receive() accepts packets with any number of frames. Malformed packets are
// rejected whole and counted per reason (stats().decode_errors), never crash;
// sequence gaps are counted as rx_dropped. The socket is non-blocking;
// Send()/Receive() make one system call at a time, never allocate and take no
// lock. Buffers are allocated in Configure().
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "onboard/hal/can/can_bus_interface.h"
#include "onboard/hal/can/can_counters.h"
#include "onboard/hal/can/can_error.h"
#include "onboard/hal/can/cannelloni_codec.h"

namespace avs::onboard::hal {

struct UdpCanOptions {
  std::string name;  // defaults to "udp:<local_address>:<port>"
  std::string local_address = "127.0.0.1";
  uint16_t local_port = 0;  // 0: an ephemeral port chosen by the kernel
  std::string remote_address = "127.0.0.1";
  uint16_t remote_port = 0;  // required
  // Frames accepted in one received packet; larger packets are rejected (kTooManyFrames).
  size_t max_frames_per_packet = 256;
  // SO_RCVBUF / SO_SNDBUF in bytes; 0 keeps the system default.
  int socket_buffer_bytes = 0;
};

struct UdpCanStats {
  uint64_t datagrams_rx = 0;
  uint64_t datagrams_tx = 0;
  uint64_t foreign_datagrams = 0;  // from an address other than the remote
  uint64_t sequence_gaps = 0;      // packets whose sequence number skipped ahead
  // Rejected packets by reason, indexed by CannelloniStatus.
  std::array<uint64_t, kCannelloniStatusCount> decode_errors{};
};

class UdpCanBus final : public CanBusInterface {
 public:
  explicit UdpCanBus(UdpCanOptions options);
  ~UdpCanBus() override;
  UdpCanBus(const UdpCanBus&) = delete;
  UdpCanBus& operator=(const UdpCanBus&) = delete;

  absl::Status Configure() override;
  absl::Status Activate() override;
  absl::Status Deactivate() override;
  CanSendResult Send(const CanFrame& frame) noexcept override;
  CanReceiveResult Receive(CanFrame* frame) noexcept override;
  CanBusState state() const noexcept override;
  CanBusCounters counters() const noexcept override { return counters_.Snapshot(); }
  const std::string& name() const noexcept override { return name_; }

  // The bound port; 0 before Configure().
  uint16_t local_port() const noexcept { return local_port_; }
  UdpCanStats stats() const noexcept;

  // Waits up to `timeout` until Receive() has something to return. Blocking:
  // for simulator shells and tests, never for the control loop.
  bool WaitReadable(std::chrono::milliseconds timeout) const;

 private:
  CanReceiveResult ReadDatagram() noexcept;

  UdpCanOptions options_;
  std::string name_;
  int fd_ = -1;
  uint16_t local_port_ = 0;
  uint32_t remote_ip_ = 0;  // network byte order
  uint16_t remote_port_be_ = 0;
  std::atomic<bool> active_{false};

  // Receive side (owned by the receiving thread).
  std::unique_ptr<uint8_t[]> rx_buffer_;
  size_t rx_buffer_size_ = 0;
  std::unique_ptr<CanFrame[]> rx_frames_;
  size_t rx_count_ = 0;
  size_t rx_next_ = 0;
  bool have_rx_sequence_ = false;
  uint8_t last_rx_sequence_ = 0;
  CanErrorStateTracker tracker_;
  std::atomic<CanBusState> rx_state_{CanBusState::kErrorActive};

  // Send side (owned by the sending thread).
  uint8_t tx_sequence_ = 0;

  AtomicCanCounters counters_;
  std::atomic<uint64_t> datagrams_rx_{0}, datagrams_tx_{0}, foreign_{0}, gaps_{0};
  std::array<std::atomic<uint64_t>, kCannelloniStatusCount> decode_errors_{};
};

}  // namespace avs::onboard::hal
