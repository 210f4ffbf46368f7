#include "onboard/hal/can/udp_can_bus.h"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <vector>

namespace avs::onboard::hal {
namespace {

using std::chrono::milliseconds;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A plain UDP socket on 127.0.0.1 standing in for a cannelloni peer.
class RawPeer {
 public:
  RawPeer() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    socklen_t len = sizeof(a);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    timeval tv{2, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  }
  ~RawPeer() { ::close(fd_); }
  uint16_t port() const { return port_; }
  void SendTo(uint16_t port, const std::vector<uint8_t>& bytes) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(port);
    ASSERT_EQ(::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof(to)),
              static_cast<ssize_t>(bytes.size()));
  }
  std::vector<uint8_t> Recv() {
    std::vector<uint8_t> buf(2048);
    const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
    buf.resize(n < 0 ? 0 : static_cast<size_t>(n));
    return buf;
  }

 private:
  int fd_ = -1;
  uint16_t port_ = 0;
};

// A port that was free a moment ago (bound and released), for a bus whose port
// must be known before its peer is configured.
uint16_t PickFreeUdpPort() {
  RawPeer probe;
  return probe.port();
}

std::vector<uint8_t> Packet(uint8_t seq, const std::vector<CanFrame>& frames) {
  std::vector<uint8_t> out(kCannelloniHeaderSize + frames.size() * kCannelloniMaxFrameSize);
  size_t n = 0;
  EXPECT_EQ(EncodeCannelloniPacket(seq, frames, out, &n), CannelloniStatus::kOk);
  out.resize(n);
  return out;
}

UdpCanOptions Options(uint16_t local_port, uint16_t remote_port, std::string local_address = "127.0.0.1") {
  UdpCanOptions o;
  o.local_address = std::move(local_address);
  o.local_port = local_port;
  o.remote_port = remote_port;
  return o;
}

std::unique_ptr<UdpCanBus> BusTalkingTo(uint16_t remote_port) {
  auto bus = std::make_unique<UdpCanBus>(Options(0, remote_port));
  EXPECT_TRUE(bus->Configure().ok());
  EXPECT_TRUE(bus->Activate().ok());
  return bus;
}

// Receives one frame, waiting (bounded) for the datagram to arrive.
CanReceiveResult ReceiveWait(UdpCanBus& bus, CanFrame* f) {
  for (int i = 0; i < 100; ++i) {
    const CanReceiveResult r = bus.Receive(f);
    if (r != CanReceiveResult::kEmpty) return r;
    bus.WaitReadable(milliseconds(20));
  }
  return CanReceiveResult::kEmpty;
}

std::vector<uint32_t> ReceiveIds(UdpCanBus& bus, size_t n) {
  std::vector<uint32_t> ids;
  CanFrame f;
  while (ids.size() < n && ReceiveWait(bus, &f) == CanReceiveResult::kFrame) ids.push_back(f.id);
  return ids;
}

TEST(UdpCanBusTest, TwoBusesExchangeFramesOnLoopback) {
  const uint16_t b_port = PickFreeUdpPort();
  auto a = BusTalkingTo(b_port);
  UdpCanBus b(Options(b_port, a->local_port()));
  ASSERT_TRUE(b.Configure().ok()) << "port " << b_port;
  ASSERT_TRUE(b.Activate().ok());
  EXPECT_EQ(b.local_port(), b_port);

  CanFrame ext;
  ext.id = 0x1234567;
  ext.flags = CanFrame::kExtended;
  ext.dlc = 8;
  ext.data = {1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_EQ(a->Send(ext), CanSendResult::kOk);
  ASSERT_EQ(a->Send(CanFrame::Standard(0x201, {0x0F, 0})), CanSendResult::kOk);
  CanFrame got;
  ASSERT_EQ(ReceiveWait(b, &got), CanReceiveResult::kFrame);
  EXPECT_EQ(got, ext);
  ASSERT_EQ(ReceiveWait(b, &got), CanReceiveResult::kFrame);
  EXPECT_EQ(got, CanFrame::Standard(0x201, {0x0F, 0}));

  ASSERT_EQ(b.Send(CanFrame::Standard(0x181, {0x37})), CanSendResult::kOk);
  ASSERT_EQ(ReceiveWait(*a, &got), CanReceiveResult::kFrame);
  EXPECT_EQ(got, CanFrame::Standard(0x181, {0x37}));
  EXPECT_EQ(a->counters().tx_frames, 2u);
  EXPECT_EQ(b.counters().rx_frames, 2u);
  EXPECT_EQ(b.counters().rx_dropped, 0u);
  EXPECT_EQ(b.state(), CanBusState::kErrorActive);
}

TEST(UdpCanBusTest, SendsOneCannelloniPacketPerFrameWithRisingSequence) {
  RawPeer peer;
  auto bus = BusTalkingTo(peer.port());
  bus->Send(CanFrame::Standard(0x701, {0x05}));
  bus->Send(CanFrame::Standard(0x702, {0x7F}));
  EXPECT_THAT(peer.Recv(), ElementsAre(2, 0, 0, 0, 1, 0, 0, 7, 1, 1, 0x05));
  EXPECT_THAT(peer.Recv(), ElementsAre(2, 0, 1, 0, 1, 0, 0, 7, 2, 1, 0x7F));
  EXPECT_EQ(bus->stats().datagrams_tx, 2u);
}

TEST(UdpCanBusTest, ReceivesMultiFramePacketsInOrder) {
  RawPeer peer;
  auto bus = BusTalkingTo(peer.port());
  peer.SendTo(bus->local_port(),
              Packet(0, {CanFrame::Standard(1, {}), CanFrame::Standard(2, {9}), CanFrame::Standard(3, {})}));
  peer.SendTo(bus->local_port(), Packet(1, {CanFrame::Standard(4, {})}));
  EXPECT_THAT(ReceiveIds(*bus, 4), ElementsAre(1, 2, 3, 4));
  EXPECT_EQ(bus->stats().datagrams_rx, 2u);
}

TEST(UdpCanBusTest, MalformedPacketsAreCountedPerReasonAndSkipped) {
  RawPeer peer;
  auto bus = BusTalkingTo(peer.port());
  const uint16_t port = bus->local_port();
  peer.SendTo(port, {2, 0});                                      // truncated header
  peer.SendTo(port, {1, 0, 0, 0, 0});                             // bad version
  peer.SendTo(port, {2, 1, 0, 0, 0});                             // ACK op code
  peer.SendTo(port, {2, 0, 0, 0, 1, 0, 0, 1, 0x81, 4, 1});        // truncated data
  peer.SendTo(port, {2, 0, 0, 0, 1, 0, 0, 1, 0x81, 12});          // bad length
  peer.SendTo(port, {2, 0, 0, 0, 1, 0, 0, 1, 0x81, 0x81, 0, 1});  // CAN FD
  peer.SendTo(port, {2, 0, 0, 0, 0, 0xFF});                       // trailing bytes
  peer.SendTo(port, Packet(7, {CanFrame::Standard(0x55, {})}));
  EXPECT_THAT(ReceiveIds(*bus, 1), ElementsAre(0x55));
  const UdpCanStats s = bus->stats();
  auto count = [&](CannelloniStatus st) { return s.decode_errors[static_cast<size_t>(st)]; };
  EXPECT_EQ(count(CannelloniStatus::kTruncatedHeader), 1u);
  EXPECT_EQ(count(CannelloniStatus::kBadVersion), 1u);
  EXPECT_EQ(count(CannelloniStatus::kBadOpCode), 1u);
  EXPECT_EQ(count(CannelloniStatus::kTruncatedFrame), 1u);
  EXPECT_EQ(count(CannelloniStatus::kBadLength), 1u);
  EXPECT_EQ(count(CannelloniStatus::kCanFdUnsupported), 1u);
  EXPECT_EQ(count(CannelloniStatus::kTrailingBytes), 1u);
  EXPECT_EQ(bus->counters().errors, 7u);
  EXPECT_EQ(bus->counters().rx_frames, 1u);
}

TEST(UdpCanBusTest, DatagramsFromOtherSourcesAreRejected) {
  RawPeer peer;
  RawPeer stranger;
  auto bus = BusTalkingTo(peer.port());
  stranger.SendTo(bus->local_port(), Packet(0, {CanFrame::Standard(0x666, {})}));
  peer.SendTo(bus->local_port(), Packet(0, {CanFrame::Standard(0x123, {})}));
  EXPECT_THAT(ReceiveIds(*bus, 1), ElementsAre(0x123));
  // The two senders are different sockets: do not assume their order.
  CanFrame f;
  for (int i = 0; i < 100 && bus->stats().foreign_datagrams == 0; ++i) {
    EXPECT_EQ(bus->Receive(&f), CanReceiveResult::kEmpty) << "the stranger's frame must not be delivered";
    bus->WaitReadable(milliseconds(20));
  }
  EXPECT_EQ(bus->stats().foreign_datagrams, 1u);
}

TEST(UdpCanBusTest, SequenceGapsCountAsDropped) {
  RawPeer peer;
  auto bus = BusTalkingTo(peer.port());
  peer.SendTo(bus->local_port(), Packet(254, {CanFrame::Standard(1, {})}));
  peer.SendTo(bus->local_port(), Packet(255, {CanFrame::Standard(2, {})}));
  peer.SendTo(bus->local_port(), Packet(2, {CanFrame::Standard(3, {})}));  // 0 and 1 lost
  EXPECT_THAT(ReceiveIds(*bus, 3), ElementsAre(1, 2, 3));
  EXPECT_EQ(bus->stats().sequence_gaps, 1u);
  EXPECT_EQ(bus->counters().rx_dropped, 2u);
}

TEST(UdpCanBusTest, RemoteErrorFramesSetBusState) {
  RawPeer peer;
  auto bus = BusTalkingTo(peer.port());
  CanFrame err;
  err.id = CAN_ERR_CRTL;
  err.flags = CanFrame::kError;
  err.dlc = 8;
  err.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  peer.SendTo(bus->local_port(), Packet(0, {err, CanFrame::Standard(9, {})}));
  EXPECT_THAT(ReceiveIds(*bus, 1), ElementsAre(9));
  EXPECT_EQ(bus->state(), CanBusState::kErrorPassive);
}

TEST(UdpCanBusTest, ConfigureValidatesOptions) {
  UdpCanBus bad_local(Options(0, 1, "localhost"));
  EXPECT_THAT(bad_local.Configure().message(), HasSubstr("local_address 'localhost' is not an IPv4 address"));
  UdpCanBus no_remote({});
  EXPECT_THAT(no_remote.Configure().message(), HasSubstr("remote_port must be set"));
  RawPeer taken;
  UdpCanBus in_use(Options(taken.port(), 1));
  const absl::Status s = in_use.Configure();
  EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(s.message(), HasSubstr("bind"));
}

TEST(UdpCanBusTest, NotActiveBeforeActivate) {
  UdpCanBus bus(Options(0, 9));
  CanFrame f;
  EXPECT_EQ(bus.Send(f), CanSendResult::kNotActive);
  EXPECT_EQ(bus.Receive(&f), CanReceiveResult::kNotActive);
  EXPECT_EQ(bus.state(), CanBusState::kStopped);
  EXPECT_EQ(bus.Activate().code(), absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace avs::onboard::hal
