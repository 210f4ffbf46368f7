#include "onboard/hal/can/can_bus_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace avs::onboard::hal {
namespace {

using ::testing::HasSubstr;

absl::StatusOr<CanBusConfig> Parse(std::string_view yaml) {
  auto doc = common::ParseConfigString(yaml, "robot.yaml");
  if (!doc.ok()) return doc.status();
  CanBusConfig config;
  common::ConfigReader root(*doc);
  absl::Status inner;
  root.Section("can", true, [&](common::ConfigReader& r) { inner = ParseCanBusConfig(r, &config); });
  absl::Status s = root.Finish();
  if (!s.ok()) return s;
  if (!inner.ok()) return inner;
  return config;
}

TEST(CanBusConfigTest, ParsesUdp) {
  auto c = Parse(R"(
can:
  transport: udp
  udp: {local_address: 127.0.0.1, local_port: 20000, remote_address: 127.0.0.1, remote_port: 20001}
)");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->transport, CanTransport::kUdp);
  EXPECT_EQ(c->udp.local_port, 20000);
  EXPECT_EQ(c->udp.remote_port, 20001);
}

TEST(CanBusConfigTest, ParsesSocketCan) {
  auto c = Parse("can: {transport: socketcan, socketcan: {interface: can1, max_restarts: 5, restart_delay_s: 0.5}}\n");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->socketcan.interface, "can1");
  EXPECT_EQ(c->socketcan.recovery.max_restarts, 5u);
  EXPECT_EQ(c->socketcan.recovery.restart_delay, std::chrono::milliseconds(500));
}

TEST(CanBusConfigTest, ErrorsNameFileLineAndKey) {
  auto c = Parse("can:\n  transport: udp\n  udp: {remote_address: robot.local, remote_port: 1}\n");
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(c.status().message(), HasSubstr("robot.yaml:3:"));
  EXPECT_THAT(c.status().message(), HasSubstr("can.udp.remote_address: expected an IPv4 address"));

  c = Parse("can: {transport: usb}\n");
  EXPECT_THAT(c.status().message(), HasSubstr("can.transport: expected one of {socketcan, udp, in_process}"));
  c = Parse("can: {transport: udp}\n");
  EXPECT_THAT(c.status().message(), HasSubstr("can.udp: missing required key"));
  c = Parse("can: {transport: udp, udp: {remote_port: 70000}}\n");
  EXPECT_THAT(c.status().message(), HasSubstr("can.udp.remote_port: expected a number in [1, 65535]"));
  c = Parse("can: {transport: udp, udp: {remote_port: 1, mtu: 3}}\n");
  EXPECT_THAT(c.status().message(), HasSubstr("can.udp.mtu: unknown key"));
}

TEST(CanBusConfigTest, FactoryBuildsTheConfiguredTransport) {
  CanBusConfig c;
  c.transport = CanTransport::kUdp;
  c.udp.remote_port = 9;
  auto udp = CreateCanBus(c);
  ASSERT_TRUE(udp.ok());
  EXPECT_NE(dynamic_cast<UdpCanBus*>(udp->get()), nullptr);

  c.transport = CanTransport::kInProcess;
  EXPECT_EQ(CreateCanBus(c).status().code(), absl::StatusCode::kFailedPrecondition);
  InProcessBus bus;
  auto ep = CreateCanBus(c, &bus);
  ASSERT_TRUE(ep.ok());
  EXPECT_TRUE((*ep)->Configure().ok());

  c.transport = CanTransport::kSocketCan;
  auto sc = CreateCanBus(c);
  ASSERT_TRUE(sc.ok());
  EXPECT_NE(dynamic_cast<SocketCanBus*>(sc->get()), nullptr);
}

}  // namespace
}  // namespace avs::onboard::hal
