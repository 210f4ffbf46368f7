#include "onboard/hal/can/udp_can_bus.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"

namespace avs::onboard::hal {
namespace {

// Largest UDP payload over IPv4.
constexpr size_t kMaxDatagram = 65507;

std::string ErrnoText(int err) { return std::string(std::strerror(err)); }

void Bump(std::atomic<uint64_t>& c, uint64_t n = 1) noexcept { c.fetch_add(n, std::memory_order_relaxed); }

}  // namespace

UdpCanBus::UdpCanBus(UdpCanOptions options) : options_(std::move(options)) {
  name_ =
      options_.name.empty() ? absl::StrCat("udp:", options_.local_address, ":", options_.local_port) : options_.name;
}

UdpCanBus::~UdpCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

absl::Status UdpCanBus::Configure() {
  if (fd_ >= 0) return absl::FailedPreconditionError(absl::StrCat(name_, ": already configured"));
  in_addr local{}, remote{};
  if (::inet_pton(AF_INET, options_.local_address.c_str(), &local) != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat(name_, ": local_address '", options_.local_address, "' is not an IPv4 address"));
  }
  if (::inet_pton(AF_INET, options_.remote_address.c_str(), &remote) != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat(name_, ": remote_address '", options_.remote_address, "' is not an IPv4 address"));
  }
  if (options_.remote_port == 0) return absl::InvalidArgumentError(absl::StrCat(name_, ": remote_port must be set"));
  if (options_.max_frames_per_packet == 0) {
    return absl::InvalidArgumentError(absl::StrCat(name_, ": max_frames_per_packet must be positive"));
  }

  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return absl::UnavailableError(absl::StrCat(name_, ": socket(): ", ErrnoText(errno)));
  if (options_.socket_buffer_bytes > 0) {
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &options_.socket_buffer_bytes, sizeof(int));
    ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &options_.socket_buffer_bytes, sizeof(int));
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr = local;
  addr.sin_port = htons(options_.local_port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int err = errno;
    ::close(fd);
    return absl::UnavailableError(
        absl::StrCat(name_, ": bind(", options_.local_address, ":", options_.local_port, "): ", ErrnoText(err)));
  }
  socklen_t len = sizeof(addr);
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    const int err = errno;
    ::close(fd);
    return absl::UnavailableError(absl::StrCat(name_, ": getsockname(): ", ErrnoText(err)));
  }
  fd_ = fd;
  local_port_ = ntohs(addr.sin_port);
  remote_ip_ = remote.s_addr;
  remote_port_be_ = htons(options_.remote_port);
  if (options_.name.empty()) name_ = absl::StrCat("udp:", options_.local_address, ":", local_port_);

  rx_buffer_size_ = kMaxDatagram + 1;  // one spare byte detects oversize datagrams
  rx_buffer_ = std::make_unique<uint8_t[]>(rx_buffer_size_);
  rx_frames_ = std::make_unique<CanFrame[]>(options_.max_frames_per_packet);
  return absl::OkStatus();
}

absl::Status UdpCanBus::Activate() {
  if (fd_ < 0) return absl::FailedPreconditionError(absl::StrCat(name_, ": Activate() before Configure()"));
  rx_count_ = rx_next_ = 0;
  have_rx_sequence_ = false;
  tracker_.Reset();
  rx_state_.store(CanBusState::kErrorActive, std::memory_order_relaxed);
  active_.store(true, std::memory_order_release);
  return absl::OkStatus();
}

absl::Status UdpCanBus::Deactivate() {
  active_.store(false, std::memory_order_release);
  return absl::OkStatus();
}

CanBusState UdpCanBus::state() const noexcept {
  if (!active_.load(std::memory_order_relaxed)) return CanBusState::kStopped;
  return rx_state_.load(std::memory_order_relaxed);
}

CanSendResult UdpCanBus::Send(const CanFrame& frame) noexcept {
  if (!active_.load(std::memory_order_relaxed)) return CanSendResult::kNotActive;
  uint8_t packet[kCannelloniHeaderSize + kCannelloniMaxFrameSize];
  size_t n = 0;
  if (EncodeCannelloniPacket(tx_sequence_, std::span<const CanFrame>(&frame, 1), packet, &n) != CannelloniStatus::kOk) {
    return CanSendResult::kInvalidFrame;
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = remote_ip_;
  to.sin_port = remote_port_be_;
  for (;;) {
    const ssize_t sent =
        ::sendto(fd_, packet, n, MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
    if (sent == static_cast<ssize_t>(n)) break;
    if (sent < 0 && errno == EINTR) continue;
    if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
      counters_.AddTxDropped();
      return CanSendResult::kQueueFull;
    }
    counters_.AddTxDropped();
    counters_.AddError();
    return CanSendResult::kIoError;
  }
  ++tx_sequence_;
  Bump(datagrams_tx_);
  counters_.AddTx();
  return CanSendResult::kOk;
}

CanReceiveResult UdpCanBus::Receive(CanFrame* frame) noexcept {
  if (!active_.load(std::memory_order_relaxed)) return CanReceiveResult::kNotActive;
  // Bounded: at most this many datagrams are read per call.
  for (int budget = 32; budget > 0; --budget) {
    while (rx_next_ < rx_count_) {
      const CanFrame& f = rx_frames_[rx_next_++];
      if (f.error()) {
        counters_.AddError();
        CanErrorInfo info;
        if (DecodeCanErrorFrame(f, &info)) {
          const CanBusState before = tracker_.state();
          const CanBusState after = tracker_.Apply(info);
          if (after == CanBusState::kBusOff && before != CanBusState::kBusOff) counters_.AddBusOff();
          rx_state_.store(after, std::memory_order_relaxed);
        }
        continue;
      }
      *frame = f;
      counters_.AddRx();
      return CanReceiveResult::kFrame;
    }
    const CanReceiveResult r = ReadDatagram();
    if (r != CanReceiveResult::kFrame) return r;
  }
  return CanReceiveResult::kEmpty;
}

// Reads and decodes one datagram into rx_frames_. kFrame means "a datagram was
// consumed" (it may have held no usable frame).
CanReceiveResult UdpCanBus::ReadDatagram() noexcept {
  rx_count_ = rx_next_ = 0;
  sockaddr_in from{};
  socklen_t from_len = sizeof(from);
  ssize_t n;
  do {
    n = ::recvfrom(fd_, rx_buffer_.get(), rx_buffer_size_, MSG_DONTWAIT | MSG_TRUNC, reinterpret_cast<sockaddr*>(&from),
                   &from_len);
  } while (n < 0 && errno == EINTR);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) return CanReceiveResult::kEmpty;
    // ICMP port unreachable from an earlier send: the peer is not up yet.
    if (errno == ECONNREFUSED) return CanReceiveResult::kFrame;
    counters_.AddError();
    return CanReceiveResult::kIoError;
  }
  if (from.sin_family != AF_INET || from.sin_addr.s_addr != remote_ip_ || from.sin_port != remote_port_be_) {
    Bump(foreign_);
    counters_.AddError();
    return CanReceiveResult::kFrame;
  }
  Bump(datagrams_rx_);
  if (static_cast<size_t>(n) >= rx_buffer_size_) {
    Bump(decode_errors_[static_cast<size_t>(CannelloniStatus::kTooManyFrames)]);
    counters_.AddError();
    return CanReceiveResult::kFrame;
  }
  CannelloniPacketInfo info;
  const CannelloniStatus status =
      DecodeCannelloniPacket(std::span<const uint8_t>(rx_buffer_.get(), static_cast<size_t>(n)),
                             std::span<CanFrame>(rx_frames_.get(), options_.max_frames_per_packet), &info);
  if (status != CannelloniStatus::kOk) {
    Bump(decode_errors_[static_cast<size_t>(status)]);
    counters_.AddError();
    return CanReceiveResult::kFrame;
  }
  if (have_rx_sequence_) {
    const uint8_t expected = static_cast<uint8_t>(last_rx_sequence_ + 1);
    if (info.sequence != expected) {
      // A packet that skipped ahead: the ones in between were lost (or reordered).
      Bump(gaps_);
      counters_.AddRxDropped(static_cast<uint8_t>(info.sequence - expected));
    }
  }
  have_rx_sequence_ = true;
  last_rx_sequence_ = info.sequence;
  rx_count_ = info.frame_count;
  return CanReceiveResult::kFrame;
}

UdpCanStats UdpCanBus::stats() const noexcept {
  UdpCanStats s;
  s.datagrams_rx = datagrams_rx_.load(std::memory_order_relaxed);
  s.datagrams_tx = datagrams_tx_.load(std::memory_order_relaxed);
  s.foreign_datagrams = foreign_.load(std::memory_order_relaxed);
  s.sequence_gaps = gaps_.load(std::memory_order_relaxed);
  for (size_t i = 0; i < kCannelloniStatusCount; ++i)
    s.decode_errors[i] = decode_errors_[i].load(std::memory_order_relaxed);
  return s;
}

bool UdpCanBus::WaitReadable(std::chrono::milliseconds timeout) const {
  if (fd_ < 0) return false;
  if (rx_next_ < rx_count_) return true;
  pollfd p{fd_, POLLIN, 0};
  int r;
  do {
    r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  } while (r < 0 && errno == EINTR);
  return r > 0 && (p.revents & POLLIN) != 0;
}

}  // namespace avs::onboard::hal
