#include "onboard/hal/can/socket_can_bus.h"

// glibc's net/if.h must come before any linux/ header that pulls in linux/if.h.
#include <net/if.h>
#include <net/if_arp.h>
// Kernel UAPI headers.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"

namespace avs::onboard::hal {
namespace {

static_assert(kLinuxCanEffFlag == CAN_EFF_FLAG && kLinuxCanRtrFlag == CAN_RTR_FLAG && kLinuxCanErrFlag == CAN_ERR_FLAG,
              "flag bits must match linux/can.h");
static_assert(kCanMaxDlc == CAN_MAX_DLEN);

std::string ErrnoText(int err) { return std::string(std::strerror(err)); }

std::chrono::nanoseconds MonotonicNow() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

// Appends an rtattr with `len` payload bytes at the end of `msg`; returns it.
rtattr* AddAttr(nlmsghdr* msg, size_t capacity, uint16_t type, const void* data, size_t len) {
  const size_t attr_len = RTA_LENGTH(len);
  if (NLMSG_ALIGN(msg->nlmsg_len) + RTA_ALIGN(attr_len) > capacity) return nullptr;
  auto* attr = reinterpret_cast<rtattr*>(reinterpret_cast<char*>(msg) + NLMSG_ALIGN(msg->nlmsg_len));
  attr->rta_type = type;
  attr->rta_len = static_cast<unsigned short>(attr_len);
  if (len > 0) std::memcpy(RTA_DATA(attr), data, len);
  msg->nlmsg_len = static_cast<uint32_t>(NLMSG_ALIGN(msg->nlmsg_len) + RTA_ALIGN(attr_len));
  return attr;
}
void EndNest(nlmsghdr* msg, rtattr* nest) {
  nest->rta_len =
      static_cast<unsigned short>(reinterpret_cast<char*>(msg) + msg->nlmsg_len - reinterpret_cast<char*>(nest));
}

}  // namespace

SocketCanBus::SocketCanBus(SocketCanOptions options) : options_(std::move(options)), recovery_(options_.recovery) {}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
  if (netlink_fd_ >= 0) ::close(netlink_fd_);
}

std::vector<std::string> SocketCanBus::ListCanInterfaces() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/sys/class/net", ec)) {
    std::ifstream type_file(entry.path() / "type");
    int type = 0;
    if (type_file >> type && type == ARPHRD_CAN) out.push_back(entry.path().filename().string());
  }
  return out;
}

absl::Status SocketCanBus::Configure() {
  const std::string& ifname = options_.interface;
  if (fd_ >= 0) return absl::FailedPreconditionError(absl::StrCat(ifname, ": already configured"));
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    return absl::InvalidArgumentError(
        absl::StrCat("SocketCAN interface name '", ifname, "' must have 1 to ", IFNAMSIZ - 1, " characters"));
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    return absl::UnavailableError(
        absl::StrCat("SocketCAN is not available in this kernel (socket(PF_CAN, CAN_RAW): ", ErrnoText(err),
                     "); load the can and can_raw modules, or use the udp or in_process CAN transport"));
  }
  auto fail = [&](absl::Status status) {
    ::close(fd);
    return status;
  };
  const unsigned index = ::if_nametoindex(ifname.c_str());
  if (index == 0) {
    return fail(absl::NotFoundError(absl::StrCat("CAN interface '", ifname,
                                                 "' does not exist (for a virtual bus: ip link add dev ", ifname,
                                                 " type vcan && ip link set up ", ifname, ")")));
  }
  {
    std::ifstream type_file("/sys/class/net/" + ifname + "/type");
    int type = 0;
    if (type_file >> type && type != ARPHRD_CAN) {
      return fail(absl::InvalidArgumentError(absl::StrCat("network interface '", ifname, "' is not a CAN interface")));
    }
  }
  const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX |
                                  CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR | CAN_ERR_RESTARTED | CAN_ERR_CNT;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) != 0) {
    return fail(absl::UnavailableError(absl::StrCat(ifname, ": CAN_RAW_ERR_FILTER: ", ErrnoText(errno))));
  }
  if (options_.receive_buffer_bytes > 0) {
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &options_.receive_buffer_bytes, sizeof(int));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    return fail(absl::UnavailableError(absl::StrCat(ifname, ": bind(): ", ErrnoText(errno))));
  }
  // Restarts go through rtnetlink; without it recovery relies on restart-ms.
  netlink_fd_ = ::socket(AF_NETLINK, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, NETLINK_ROUTE);
  fd_ = fd;
  ifindex_ = static_cast<int>(index);
  state_.store(CanBusState::kStopped, std::memory_order_relaxed);
  return absl::OkStatus();
}

absl::Status SocketCanBus::Activate() {
  if (fd_ < 0) {
    return absl::FailedPreconditionError(absl::StrCat(options_.interface, ": Activate() before Configure()"));
  }
  // Drop frames that queued up while inactive.
  can_frame cf;
  for (int i = 0; i < 4096 && ::read(fd_, &cf, sizeof(cf)) > 0; ++i) {
  }
  tracker_.Reset();
  recovery_.Reset();
  state_.store(CanBusState::kErrorActive, std::memory_order_relaxed);
  active_.store(true, std::memory_order_release);
  return absl::OkStatus();
}

absl::Status SocketCanBus::Deactivate() {
  active_.store(false, std::memory_order_release);
  state_.store(CanBusState::kStopped, std::memory_order_relaxed);
  return absl::OkStatus();
}

CanBusState SocketCanBus::state() const noexcept { return state_.load(std::memory_order_relaxed); }

CanSendResult SocketCanBus::Send(const CanFrame& frame) noexcept {
  if (!active_.load(std::memory_order_relaxed)) return CanSendResult::kNotActive;
  if (!frame.IsValid() || frame.error()) return CanSendResult::kInvalidFrame;
  Service();
  if (tracker_.state() == CanBusState::kBusOff) {
    counters_.AddTxDropped();
    return CanSendResult::kBusOff;
  }
  can_frame cf{};
  cf.can_id = ToLinuxCanId(frame);
  cf.can_dlc = frame.dlc;
  std::memcpy(cf.data, frame.data.data(), kCanMaxDlc);
  for (;;) {
    const ssize_t n = ::write(fd_, &cf, sizeof(cf));
    if (n == static_cast<ssize_t>(sizeof(cf))) break;
    if (n < 0 && errno == EINTR) continue;
    counters_.AddTxDropped();
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) return CanSendResult::kQueueFull;
    counters_.AddError();
    return CanSendResult::kIoError;  // e.g. ENETDOWN: interface down
  }
  counters_.AddTx();
  return CanSendResult::kOk;
}

CanReceiveResult SocketCanBus::Receive(CanFrame* frame) noexcept {
  if (!active_.load(std::memory_order_relaxed)) return CanReceiveResult::kNotActive;
  Service();
  for (int budget = 64; budget > 0; --budget) {
    canfd_frame cf;
    const ssize_t n = ::read(fd_, &cf, sizeof(cf));
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return CanReceiveResult::kEmpty;
      counters_.AddError();
      return CanReceiveResult::kIoError;
    }
    if (n == static_cast<ssize_t>(CANFD_MTU)) {
      fd_ignored_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    if (n != static_cast<ssize_t>(CAN_MTU)) {
      counters_.AddError();
      continue;
    }
    CanFrame f;
    if (!FromLinuxCanId(cf.can_id, &f) || cf.len > kCanMaxDlc) {
      counters_.AddError();
      continue;
    }
    f.dlc = cf.len;
    std::memcpy(f.data.data(), cf.data, kCanMaxDlc);
    if (f.error()) {
      HandleErrorFrame(f);
      continue;
    }
    *frame = f;
    counters_.AddRx();
    return CanReceiveResult::kFrame;
  }
  return CanReceiveResult::kEmpty;
}

void SocketCanBus::HandleErrorFrame(const CanFrame& frame) noexcept {
  counters_.AddError();
  CanErrorInfo info;
  if (!DecodeCanErrorFrame(frame, &info)) return;
  const CanBusState before = tracker_.state();
  const CanBusState after = tracker_.Apply(info);
  if (after == CanBusState::kBusOff && before != CanBusState::kBusOff) {
    counters_.AddBusOff();
    recovery_.OnBusOff(MonotonicNow());
  } else if (before == CanBusState::kBusOff && after != CanBusState::kBusOff) {
    recovery_.OnRecovered();
  }
  state_.store(after, std::memory_order_relaxed);
}

void SocketCanBus::Service() noexcept {
  if (netlink_fd_ < 0) return;
  // Acknowledgements of earlier restart requests.
  alignas(nlmsghdr) char ack[512];
  for (int i = 0; i < 4; ++i) {
    const ssize_t n = ::recv(netlink_fd_, ack, sizeof(ack), MSG_DONTWAIT);
    if (n <= 0) break;
    // Walk the netlink messages by hand (the NLMSG_* macros mix signedness).
    const size_t size = static_cast<size_t>(n);
    size_t off = 0;
    while (off + sizeof(nlmsghdr) <= size) {
      nlmsghdr h;
      std::memcpy(&h, ack + off, sizeof(h));
      if (h.nlmsg_len < sizeof(nlmsghdr) || off + h.nlmsg_len > size) break;
      if (h.nlmsg_type == NLMSG_ERROR && h.nlmsg_len >= NLMSG_LENGTH(sizeof(nlmsgerr))) {
        nlmsgerr e;
        std::memcpy(&e, ack + off + NLMSG_HDRLEN, sizeof(e));
        if (e.error != 0) restart_failures_.fetch_add(1, std::memory_order_relaxed);
      }
      off += NLMSG_ALIGN(h.nlmsg_len);
    }
  }
  if (tracker_.state() != CanBusState::kBusOff || !recovery_.ShouldRestart(MonotonicNow())) return;

  // RTM_NEWLINK { ifindex, IFLA_LINKINFO { IFLA_INFO_KIND "can", IFLA_INFO_DATA { IFLA_CAN_RESTART 1 } } }
  alignas(nlmsghdr) char buf[256] = {};
  auto* msg = reinterpret_cast<nlmsghdr*>(buf);
  msg->nlmsg_len = NLMSG_LENGTH(sizeof(ifinfomsg));
  msg->nlmsg_type = RTM_NEWLINK;
  msg->nlmsg_flags = NLM_F_REQUEST | NLM_F_ACK;
  msg->nlmsg_seq = ++netlink_seq_;
  auto* ifi = reinterpret_cast<ifinfomsg*>(NLMSG_DATA(msg));
  ifi->ifi_family = AF_UNSPEC;
  ifi->ifi_index = ifindex_;
  rtattr* linkinfo = AddAttr(msg, sizeof(buf), IFLA_LINKINFO, nullptr, 0);
  AddAttr(msg, sizeof(buf), IFLA_INFO_KIND, "can", sizeof("can"));  // with the NUL, as iproute2 sends it
  rtattr* data = AddAttr(msg, sizeof(buf), IFLA_INFO_DATA, nullptr, 0);
  const uint32_t one = 1;
  AddAttr(msg, sizeof(buf), IFLA_CAN_RESTART, &one, sizeof(one));
  EndNest(msg, data);
  EndNest(msg, linkinfo);
  sockaddr_nl kernel{};
  kernel.nl_family = AF_NETLINK;
  counters_.AddRestart();
  restart_requests_.fetch_add(1, std::memory_order_relaxed);
  if (::sendto(netlink_fd_, msg, msg->nlmsg_len, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&kernel),
               sizeof(kernel)) < 0) {
    restart_failures_.fetch_add(1, std::memory_order_relaxed);
  }
}

SocketCanStats SocketCanBus::stats() const noexcept {
  SocketCanStats s;
  s.restart_requests = restart_requests_.load(std::memory_order_relaxed);
  s.restart_failures = restart_failures_.load(std::memory_order_relaxed);
  s.fd_frames_ignored = fd_ignored_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace avs::onboard::hal
