#include "onboard/hal/can/can_bus_config.h"

#include <arpa/inet.h>

#include <cmath>

namespace avs::onboard::hal {
namespace {

void ReadIpv4(common::ConfigReader& r, std::string_view key, std::string* out) {
  r.Optional(key, out);
  in_addr addr{};
  if (r.ok() && ::inet_pton(AF_INET, out->c_str(), &addr) != 1) {
    r.Error(key, "expected an IPv4 address such as 127.0.0.1, got '" + *out + "'");
  }
}

void ReadPort(common::ConfigReader& r, std::string_view key, uint16_t* out, bool required) {
  uint32_t port = *out;
  if (required) {
    r.Required(key, &port, common::Range{1, 65535});
  } else {
    r.Optional(key, &port, common::Range{0, 65535});
  }
  *out = static_cast<uint16_t>(port);
}

}  // namespace

absl::Status ParseCanBusConfig(common::ConfigReader& r, CanBusConfig* out) {
  r.Enum(
      "transport", &out->transport,
      {{"socketcan", CanTransport::kSocketCan}, {"udp", CanTransport::kUdp}, {"in_process", CanTransport::kInProcess}},
      /*required=*/true);
  r.Section("socketcan", out->transport == CanTransport::kSocketCan, [&](common::ConfigReader& s) {
    s.Optional("interface", &out->socketcan.interface);
    if (s.ok() && (out->socketcan.interface.empty() || out->socketcan.interface.size() > 15)) {
      s.Error("interface", "expected an interface name of 1 to 15 characters");
    }
    s.Optional("max_restarts", &out->socketcan.recovery.max_restarts, common::Range{0, 100});
    double delay_s = std::chrono::duration<double>(out->socketcan.recovery.restart_delay).count();
    s.Optional("restart_delay_s", &delay_s, common::Range{0.001, 60});
    out->socketcan.recovery.restart_delay = std::chrono::nanoseconds(static_cast<int64_t>(std::llround(delay_s * 1e9)));
  });
  r.Section("udp", out->transport == CanTransport::kUdp, [&](common::ConfigReader& u) {
    ReadIpv4(u, "local_address", &out->udp.local_address);
    ReadPort(u, "local_port", &out->udp.local_port, /*required=*/false);
    ReadIpv4(u, "remote_address", &out->udp.remote_address);
    ReadPort(u, "remote_port", &out->udp.remote_port, /*required=*/true);
  });
  r.Section("in_process", false, [&](common::ConfigReader& p) {
    uint32_t capacity = static_cast<uint32_t>(out->in_process.rx_capacity);
    p.Optional("rx_capacity", &capacity, common::Range{1, 1 << 20});
    out->in_process.rx_capacity = capacity;
  });
  return r.Finish();
}

absl::StatusOr<std::unique_ptr<CanBusInterface>> CreateCanBus(const CanBusConfig& config,
                                                              InProcessBus* in_process_bus) {
  switch (config.transport) {
    case CanTransport::kSocketCan: return std::make_unique<SocketCanBus>(config.socketcan);
    case CanTransport::kUdp: return std::make_unique<UdpCanBus>(config.udp);
    case CanTransport::kInProcess:
      if (in_process_bus == nullptr) {
        return absl::FailedPreconditionError(
            "CAN transport in_process needs the simulator's in-process bus (the sim backend, avs-bench and tests provide one)");
      }
      return in_process_bus->CreateEndpoint(config.in_process);
  }
  return absl::InvalidArgumentError("unknown CAN transport");
}

}  // namespace avs::onboard::hal
