// avs-onboard: the robot process (DESIGN.md §1, §5). See --help.
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <thread>

#include "onboard/app/replay_hardware.h"
#include "onboard/app/robot_config.h"
#include "onboard/app/sim_hardware.h"
#include "onboard/common/flags.h"
#include "onboard/common/sha256.h"
#include "onboard/control/control_loop.h"
#include "onboard/link/robot_link_client.h"
#include "tools/sim/world/world_file.h"

namespace {

using namespace avs::onboard;

avs::v1::Telemetry ScanToTelemetry(const control::LaserFrame& f, double realtime_offset_s) {
  avs::v1::Telemetry t;
  auto* scan = t.mutable_laser_scan();
  const double stamp = f.stamp_s + realtime_offset_s;
  scan->mutable_header()->mutable_stamp()->set_seconds(static_cast<int64_t>(stamp));
  scan->mutable_header()->mutable_stamp()->set_nanos(static_cast<int32_t>((stamp - static_cast<int64_t>(stamp)) * 1e9));
  scan->mutable_header()->set_frame_id("laser");
  scan->mutable_sensor_pose()->set_x(f.mount_x_m);
  scan->mutable_sensor_pose()->set_y(f.mount_y_m);
  scan->mutable_sensor_pose()->set_yaw(f.mount_yaw_rad);
  scan->set_angle_min(f.angle_min_rad);
  scan->set_angle_increment(f.angle_increment_rad);
  scan->set_angle_max(f.angle_min_rad + (f.count - 1) * f.angle_increment_rad);
  scan->set_scan_time(f.scan_time_s);
  scan->set_range_min(f.range_min_m);
  scan->set_range_max(f.range_max_m);
  scan->mutable_ranges()->Add(f.ranges_m.begin(), f.ranges_m.begin() + f.count);
  return t;
}

int Run(int argc, char** argv) {
  std::string config_path = "firmware_config/robot.yaml";
  std::string server, robot_id, world;
  avs::common::FlagParser flags(
      "avs-onboard", "avs-onboard [--config FILE] [flags]",
      "The robot process: 100 Hz control loop (odometry, path following, obstacle avoidance, watchdogs)\n"
      "on the hardware backend named in the config (real | sim | replay), streaming to avs-server over\n"
      "avs.v1.RobotLink and reconnecting with capped backoff. SIGINT/SIGTERM stop it (robot left stopped).");
  flags.AddString("config", &config_path, "robot config YAML (firmware_config/robot.yaml documents every key)");
  flags.AddString("server", &server, "server address host:port, overrides link.server_address");
  flags.AddString("robot-id", &robot_id, "overrides robot_id");
  flags.AddString("world", &world, "sim backend: world file, overrides hardware.sim.world_file");
  std::string record_dir, hardware;
  bool record = true, exit_when_replayed = false;
  flags.AddString("hardware", &hardware, "sim | replay:FILE.mcap, overrides hardware.backend (replay: a recording drives the robot)");
  flags.AddBool("exit-when-replayed", &exit_when_replayed, "replay: exit 0 once the recording has been played");
  flags.AddString("record-dir", &record_dir, "directory for the MCAP recording, overrides recorder.directory");
  flags.AddBool("record", &record, "record to MCAP (--no-record: don't, whatever recorder.enabled says)");
  int exit_code = 0;
  if (!flags.ParseFlagsOnly(argc, argv, &exit_code)) return exit_code;
  absl::StatusOr<app::RobotConfig> loaded = app::LoadRobotConfig(config_path);
  if (!loaded.ok()) {
    std::cerr << "avs-onboard: " << loaded.status().message() << "\n";
    return 2;
  }
  app::RobotConfig config = *loaded;
  if (!server.empty()) config.link.server_address = server;
  if (!robot_id.empty()) config.robot_id = robot_id;
  if (!world.empty()) config.sim.world_file = world;
  if (!record_dir.empty()) config.recorder.directory = record_dir;
  if (!record) config.record = false;
  if (hardware == "sim") {
    config.backend = app::Backend::kSim;
  } else if (hardware.rfind("replay:", 0) == 0 && hardware.size() > 7) {
    config.backend = app::Backend::kReplay;
    config.replay_file = hardware.substr(7);
  } else if (!hardware.empty()) {
    std::cerr << "avs-onboard: --hardware must be 'sim' or 'replay:FILE.mcap', got '" << hardware << "'\n";
    return 2;
  }
  if (config.backend == app::Backend::kReal) {
    std::cerr << "avs-onboard: " << config_path
              << ": hardware.backend 'real' needs a laser driver this build does not have; use 'sim' or 'replay'\n";
    return 2;
  }
  std::optional<app::Recording> replay;
  if (config.backend == app::Backend::kReplay) {
    absl::StatusOr<app::Recording> loaded_replay = app::LoadRecording(config.replay_file);
    if (!loaded_replay.ok()) {
      std::cerr << "avs-onboard: " << loaded_replay.status().message() << "\n";
      return 2;
    }
    replay = std::move(*loaded_replay);
  }
  absl::StatusOr<std::string> digest = avs::common::Sha256HexOfFile(config_path);
  if (!digest.ok()) {
    std::cerr << "avs-onboard: " << digest.status().message() << "\n";
    return 2;
  }
  std::optional<avs::sim::World> sim_world;
  if (config.backend == app::Backend::kSim) {
    absl::StatusOr<avs::sim::World> loaded_world = avs::sim::LoadWorld(config.sim.world_file);
    if (!loaded_world.ok()) {
      std::cerr << "avs-onboard: " << loaded_world.status().message() << "\n";
      return 2;
    }
    sim_world = std::move(*loaded_world);
  }

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  control::LinkHealth health;
  avs::common::SpscQueue<control::ControlCommand> commands(16);
  avs::common::SpscQueue<control::CommandDone> done(64);
  avs::common::SpscQueue<control::StatusSample> status(1024);

  avs::v1::Hello hello;
  hello.set_robot_id(config.robot_id);
  hello.set_firmware_config_sha256(*digest);
  // A recording cannot be steered: no base capability in replay.
  link::LinkCapabilities capabilities;
  capabilities.base = config.backend != app::Backend::kReplay;
  if (capabilities.base) hello.add_capabilities(avs::v1::CAPABILITY_BASE);
  hello.add_capabilities(avs::v1::CAPABILITY_LASER);
  hello.set_software_version("avs-onboard 0.1.0");
  hello.set_hardware(app::BackendName(config.backend));
  link::RobotLinkClient link(config.link, hello, capabilities, &health, &commands, &done, &status);
  std::unique_ptr<recorder::Recorder> recording;
  if (config.record) {
    absl::StatusOr<std::unique_ptr<recorder::Recorder>> created = recorder::Recorder::Create(config.recorder);
    if (!created.ok()) {
      std::cerr << "avs-onboard: " << config_path << ": recorder: " << created.status().message() << "\n";
      return 2;
    }
    recording = std::move(*created);
    recording->Start();
    link.SetRecorder(recording.get());
  }

  timespec rt{}, mono{};
  clock_gettime(CLOCK_REALTIME, &rt);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  const double realtime_offset_s = (rt.tv_sec - mono.tv_sec) + (rt.tv_nsec - mono.tv_nsec) * 1e-9;
  auto publish_scan = [&](const control::LaserFrame& frame) { link.Publish(ScanToTelemetry(frame, realtime_offset_s)); };
  std::unique_ptr<app::SimBase> sim_base;
  std::unique_ptr<app::ReplayBase> replay_base;
  std::unique_ptr<control::LaserInterface> laser_device;
  app::ReplayClock replay_clock;
  control::BaseInterface* base = nullptr;
  if (config.backend == app::Backend::kSim) {
    sim_base = std::make_unique<app::SimBase>(config, &*sim_world);
    laser_device = std::make_unique<app::SimLaser>(config, &*sim_world, sim_base.get(), publish_scan);
    base = sim_base.get();
  } else {
    replay_base = std::make_unique<app::ReplayBase>(&*replay, &replay_clock, config.control.wheel_radius_m,
                                                    config.control.track_width_m);
    laser_device = std::make_unique<app::ReplayLaser>(&*replay, &replay_clock, publish_scan);
    base = replay_base.get();
  }
  control::LaserInterface& laser = *laser_device;
  for (absl::Status s : {base->Configure(), laser.Configure()}) {
    if (!s.ok()) {
      std::cerr << "avs-onboard: " << s.message() << "\n";
      return 2;
    }
  }
  for (absl::Status s : {base->Activate(), laser.Activate()}) {
    if (!s.ok()) {
      std::cerr << "avs-onboard: " << s.message() << "\n";
      return 1;
    }
  }
  control::ControlLoop loop(config.control, base, &laser, &health, &commands, &done, &status);
  loop.Start();
  link.Start();
  std::cout << "avs-onboard: robot '" << config.robot_id << "' (" << app::BackendName(config.backend) << ", "
            << (sim_world ? "world '" + sim_world->name() + "'"
                          : "recording " + config.replay_file + " (" + std::to_string(replay->duration_s) + " s)")
            << ") linking to " << config.link.server_address << std::endl;
  bool replay_reported = false;
  while (true) {
    const timespec poll{0, 100 * 1000 * 1000};
    const int signal = sigtimedwait(&signals, nullptr, &poll);
    if (signal == SIGINT || signal == SIGTERM) {
      std::cout << "avs-onboard: " << (signal == SIGINT ? "SIGINT" : "SIGTERM") << ", stopping" << std::endl;
      break;
    }
    if (replay_base != nullptr && !replay_reported && replay_base->finished() &&
        static_cast<app::ReplayLaser&>(laser).finished()) {
      replay_reported = true;
      std::cout << "avs-onboard: replay finished (" << replay_base->motion_requests()
                << " control cycles asked the unsteerable replay base to move)" << std::endl;
      if (exit_when_replayed) {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let the link send the last telemetry
        break;
      }
    }
  }
  link.Stop();
  loop.Stop();
  laser.Deactivate();
  base->Deactivate();
  if (recording != nullptr) {
    const absl::Status closed = recording->Close();
    const recorder::RecorderStats rs = recording->stats();
    std::cout << "avs-onboard: recorded " << rs.recorded << " messages in " << rs.files << " file(s) under "
              << config.recorder.directory << " (dropped " << rs.dropped_queue_full + rs.dropped_write_error << ")"
              << (closed.ok() ? "" : ": " + std::string(closed.message())) << std::endl;
  }
  std::cout << "avs-onboard: stopped (collisions: " << (sim_base ? sim_base->collisions() : 0) << ", link connects: "
            << link.stats().connects.load() << ")" << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
