// Typed configuration of the CAN transport and a factory that builds the
// configured CanBusInterface (STYLE.md "Interface + factory", "Configuration").
//
// YAML (the `can:` section of firmware_config/robot.yaml):
//
//   can:
//     transport: udp            # socketcan | udp | in_process
//     socketcan: {interface: can0, max_restarts: 3, restart_delay_s: 0.1}
//     udp: {local_address: 127.0.0.1, local_port: 20000,
//           remote_address: 127.0.0.1, remote_port: 20001}
//
// Only the section of the chosen transport is required; defaults are those of
// SocketCanOptions / UdpCanOptions. `in_process` needs the simulator's bus
// object, passed to CreateCanBus().
#pragma once

#include <memory>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "onboard/common/config.h"
#include "onboard/hal/can/can_bus_interface.h"
#include "onboard/hal/can/in_process_bus.h"
#include "onboard/hal/can/socket_can_bus.h"
#include "onboard/hal/can/udp_can_bus.h"

namespace avs::onboard::hal {

enum class CanTransport { kSocketCan, kUdp, kInProcess };

struct CanBusConfig {
  CanTransport transport = CanTransport::kUdp;
  SocketCanOptions socketcan;
  UdpCanOptions udp;
  InProcessEndpointOptions in_process;
};

// Reads the keys of the `can:` mapping `r` into *out and validates them.
absl::Status ParseCanBusConfig(common::ConfigReader& r, CanBusConfig* out);

// An unconfigured bus for `config`. kInProcess requires `in_process_bus`.
absl::StatusOr<std::unique_ptr<CanBusInterface>> CreateCanBus(const CanBusConfig& config,
                                                              InProcessBus* in_process_bus = nullptr);

}  // namespace avs::onboard::hal
