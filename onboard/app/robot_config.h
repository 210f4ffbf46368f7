// The typed home of firmware_config/robot.yaml: everything avs-onboard needs to
// know about one robot — its id, the server link, control rates, geometry and
// limits, and which hardware backend to run (DESIGN.md §1: the same binary runs on
// the robot and in simulation; only `hardware.backend` differs).
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "onboard/common/config.h"
#include "onboard/control/control_loop.h"
#include "onboard/drivers/canopen/drives_config.h"
#include "onboard/hal/can/can_bus_config.h"
#include "onboard/link/robot_link_client.h"
#include "onboard/recorder/recorder.h"
#include "tools/sim/drives/sim_cia402_drive.h"

namespace avs::onboard::app {

enum class Backend { kReal, kSim, kReplay };

struct SimHardwareConfig {
  // World file, relative to the config file's folder (or absolute).
  std::string world_file;
  // Start pose override [x, y, yaw]; the world's robot.start when absent.
  bool has_start = false;
  std::array<double, 3> start{};
  // Odometry noise: fraction of distance, and heading degrees per metre.
  double odometry_noise_fraction = 0.02;
  double odometry_heading_noise_deg_per_m = 1.0;
  double laser_range_noise_m = 0.01;
  uint64_t seed = 1;
};

struct RobotConfig {
  std::string source_file;  // the file this was loaded from
  std::string robot_id;
  Backend backend = Backend::kSim;
  std::string replay_file;  // hardware.backend: replay
  SimHardwareConfig sim;
  link::LinkConfig link;
  control::ControlConfig control;
  // The drives' CAN bus (`can:`) and the drives on it (`drives:`). With the sim
  // backend and `transport: in_process`, the simulated drives run inside
  // avs-onboard with the dynamics of `sim_drives:`; with `udp` they are another
  // process (avs-sim-drives reads the same file).
  hal::CanBusConfig can;
  drivers::canopen::DrivesConfig drives;
  sim::SimDriveDynamics sim_drives;
  // MCAP recording of everything the robot publishes and receives (`recorder:`).
  bool record = true;
  recorder::RecorderOptions recorder;  // directory relative to the working directory
  double laser_height_m = 0.3;
  // Laser mount in base_link.
  std::array<double, 3> laser_mount{0.15, 0.0, 0.0};
};

// Loads and validates a robot config. Errors name file, line and key.
absl::StatusOr<RobotConfig> LoadRobotConfig(const std::string& path);
absl::Status ParseRobotConfig(common::ConfigReader& reader, RobotConfig* config);

const char* BackendName(Backend backend);

}  // namespace avs::onboard::app
