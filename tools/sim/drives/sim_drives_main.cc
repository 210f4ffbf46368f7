// avs-sim-drives: the simulator's CiA 402 drives as a process of their own,
// on a CAN bus carried over UDP in the cannelloni format (DESIGN.md §5, §6).
// Lets avs-onboard (transport `udp`) talk to simulated drives across process
// boundaries, and is the peer of the cross-process test.
//
// Two clocks, both outside the simulation core (which only takes `now`):
//   --time-scale X: simulated time runs at X times the wall clock;
//   --lockstep: simulated time advances only on commands read from stdin, so a
//     test drives both processes deterministically:
//       step <dt_ns> <frames>   wait until <frames> frames have arrived in
//                               total, step by dt; reply "ok <frames sent>"
//       fault <axis> <code>     inject a drive fault (EMCY code, hex or dec)
//       power <axis> <0|1>      cut or restore an axis's power
//       quit                    exit 0 (so does end of input)
// On start it prints "ready <local udp port>" once the bus is up.
// Exit codes: 0 ok, 1 runtime failure, 2 bad usage or config.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>

#include "absl/strings/numbers.h"
#include "onboard/common/config.h"
#include "onboard/drivers/canopen/drives_config.h"
#include "onboard/hal/can/udp_can_bus.h"
#include "tools/sim/drives/sim_drive_group.h"

namespace {

using avs::onboard::hal::UdpCanBus;
using avs::onboard::hal::UdpCanOptions;
namespace canopen = avs::onboard::drivers::canopen;

constexpr char kUsage[] = R"(Usage: avs-sim-drives --config FILE --remote-port N [options]

Simulated CiA 402 drives (velocity mode) on a CAN bus over UDP (cannelloni).

  --config FILE          YAML with a `drives:` section (as in firmware_config/robot.yaml)
                         and an optional `sim_drives:` section (dynamics)
  --remote-port N        UDP port of the CAN master (avs-onboard), required
  --remote-address ADDR  default 127.0.0.1
  --local-port N         default 0: any free port (printed on the "ready" line)
  --local-address ADDR   default 127.0.0.1
  --step-s S             simulation step in seconds, default 0.001
  --time-scale X         simulated seconds per wall-clock second, default 1
  --lockstep             advance time only on stdin commands (for tests):
                           step <dt_ns> <frames> | fault <axis> <code> | power <axis> <0|1> | quit
  --help                 this text

Exit codes: 0 ok, 1 runtime failure, 2 bad usage or config.
)";

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

int Usage(const std::string& error) {
  std::cerr << "avs-sim-drives: " << error << "\n\n" << kUsage;
  return 2;
}

bool ParsePort(const std::string& text, uint16_t* out) {
  uint32_t v = 0;
  if (!absl::SimpleAtoi(text, &v) || v > 65535) return false;
  *out = static_cast<uint16_t>(v);
  return true;
}

bool ParseCode(const std::string& text, uint32_t* out) {
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    return absl::SimpleHexAtoi(text.substr(2), out);
  }
  return absl::SimpleAtoi(text, out);
}

struct Args {
  std::string config;
  UdpCanOptions udp;
  double step_s = 0.001;
  double time_scale = 1.0;
  bool lockstep = false;
};

int RunLockstep(avs::sim::SimDriveGroup& group, UdpCanBus& bus) {
  std::chrono::nanoseconds now{0};
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream in(line);
    std::string cmd;
    in >> cmd;
    if (cmd == "quit") return 0;
    if (cmd == "step") {
      int64_t dt_ns = 0;
      uint64_t expected = 0;
      if (!(in >> dt_ns >> expected) || dt_ns <= 0) {
        std::cout << "error bad step command" << std::endl;
        return 1;
      }
      // Everything the master sent before this command is on its way; wait
      // for it (bounded) so both sides see the same frames in the same step.
      int idle_polls = 0;
      while (group.frames_received() < expected) {
        if (!bus.WaitReadable(std::chrono::milliseconds(100)) && ++idle_polls > 100) {
          std::cout << "error timed out waiting for frame " << expected << ", have " << group.frames_received()
                    << std::endl;
          return 1;
        }
        group.ReceiveFrames(now);
      }
      now += std::chrono::nanoseconds(dt_ns);
      group.Step(now, std::chrono::nanoseconds(dt_ns));
      std::cout << "ok " << group.frames_sent() << std::endl;
      continue;
    }
    if (cmd == "fault" || cmd == "power") {
      size_t axis = 0;
      std::string value;
      uint32_t v = 0;
      if (!(in >> axis >> value) || axis >= group.size() || !ParseCode(value, &v)) {
        std::cout << "error bad " << cmd << " command" << std::endl;
        return 1;
      }
      if (cmd == "fault") {
        group.drive(axis).InjectFault(static_cast<uint16_t>(v));
      } else {
        group.drive(axis).SetPowered(v != 0);
      }
      std::cout << "ok " << group.frames_sent() << std::endl;
      continue;
    }
    std::cout << "error unknown command '" << cmd << "'" << std::endl;
    return 1;
  }
  return 0;
}

int RunRealtime(avs::sim::SimDriveGroup& group, const Args& args) {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const auto step = std::chrono::nanoseconds(static_cast<int64_t>(args.step_s * 1e9));
  const auto wall_start = std::chrono::steady_clock::now();
  std::chrono::nanoseconds now{0};
  while (g_stop == 0) {
    now += step;
    std::this_thread::sleep_until(
        wall_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(std::chrono::duration<double>(now).count() / args.time_scale)));
    group.Step(now, step);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--lockstep") {
      args.lockstep = true;
    } else if (a == "--config") {
      if (!value(&args.config)) return Usage("--config needs a file");
    } else if (a == "--local-address") {
      if (!value(&args.udp.local_address)) return Usage("--local-address needs a value");
    } else if (a == "--remote-address") {
      if (!value(&args.udp.remote_address)) return Usage("--remote-address needs a value");
    } else if (a == "--local-port") {
      if (!value(&v) || !ParsePort(v, &args.udp.local_port)) return Usage("--local-port needs a port number");
    } else if (a == "--remote-port") {
      if (!value(&v) || !ParsePort(v, &args.udp.remote_port)) return Usage("--remote-port needs a port number");
    } else if (a == "--step-s") {
      if (!value(&v) || !absl::SimpleAtod(v, &args.step_s) || !(args.step_s > 0 && args.step_s <= 1)) {
        return Usage("--step-s needs a number in (0, 1]");
      }
    } else if (a == "--time-scale") {
      if (!value(&v) || !absl::SimpleAtod(v, &args.time_scale) || !(args.time_scale > 0 && args.time_scale <= 1e6)) {
        return Usage("--time-scale needs a positive number");
      }
    } else {
      return Usage("unknown argument '" + a + "'");
    }
  }
  if (args.config.empty()) return Usage("--config is required");
  if (args.udp.remote_port == 0) return Usage("--remote-port is required");

  auto doc = avs::common::LoadConfigFile(args.config);
  if (!doc.ok()) {
    std::cerr << doc.status().message() << "\n";
    return 2;
  }
  canopen::DrivesConfig drives;
  avs::sim::SimDriveDynamics dynamics;
  avs::common::ConfigReader root(*doc);
  absl::Status parsed;
  root.Section("drives", true, [&](avs::common::ConfigReader& r) { parsed = canopen::ParseDrivesConfig(r, &drives); });
  root.Section("sim_drives", false,
               [&](avs::common::ConfigReader& r) { parsed.Update(avs::sim::ParseSimDriveDynamics(r, &dynamics)); });
  // Other sections of the robot file belong to other programs: only the
  // first error (if any) matters here, unknown top-level keys do not.
  if (!root.ok()) parsed = root.Finish();
  if (!parsed.ok()) {
    std::cerr << parsed.message() << "\n";
    return 2;
  }

  args.udp.name = "sim-drives";
  UdpCanBus bus(args.udp);
  if (absl::Status s = bus.Configure(); !s.ok()) {
    std::cerr << s.message() << "\n";
    return 1;
  }
  if (absl::Status s = bus.Activate(); !s.ok()) {
    std::cerr << s.message() << "\n";
    return 1;
  }
  auto group = avs::sim::SimDriveGroup::Create(drives, dynamics, &bus);
  if (!group.ok()) {
    std::cerr << group.status().message() << "\n";
    return 2;
  }
  std::cout << "ready " << bus.local_port() << std::endl;
  return args.lockstep ? RunLockstep(**group, bus) : RunRealtime(**group, args);
}
