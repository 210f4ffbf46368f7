// avs-onboard: the robot process (DESIGN.md §1, §5). See --help.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <thread>

#include "onboard/app/perception_pipeline.h"
#include "onboard/app/replay_hardware.h"
#include "onboard/app/robot_config.h"
#include "onboard/app/sim_hardware.h"
#include "onboard/common/flags.h"
#include "onboard/common/sha256.h"
#include "onboard/control/control_loop.h"
#include "onboard/control/loop_clock.h"
#include "onboard/control/stop_reason.h"
#include "onboard/link/robot_link_client.h"
#include "onboard/link/view_results.h"
#include "onboard/perception/object_detector.h"
#include "onboard/perception/object_models.h"
#include "onboard/app/sim_overrides.h"
#include "tools/sim/world/world_file.h"

namespace {

using namespace avs::onboard;

avs::v1::Telemetry ScanToTelemetry(const control::LaserFrame& f, const control::LoopClock& clock) {
  avs::v1::Telemetry t;
  auto* scan = t.mutable_laser_scan();
  const double stamp = clock.RobotTime(f.stamp_s);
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

// "laser_stale 3, link_lost 1": the commands the loop ended BLOCKED, ABORTED_SAFETY,
// TIMED_OUT or FAILED, by cause (each was logged when it happened).
std::string StopCounts(const control::ControlLoop& loop) {
  std::string out;
  for (int i = 0; i < control::kStopCauseCount; ++i) {
    const auto cause = static_cast<control::StopCause>(i);
    const uint64_t n = cause == control::StopCause::kNone ? 0 : loop.stops(cause);
    if (n > 0) out += (out.empty() ? "" : ", ") + std::string(control::StopCauseName(cause)) + " " + std::to_string(n);
  }
  return out.empty() ? "none" : out;
}

int Run(int argc, char** argv) {
  std::string config_path = "firmware_config/robot.yaml";
  std::string server, robot_id, world;
  avs::common::FlagParser flags(
      "avs-onboard", "avs-onboard [--config FILE] [flags]",
      "The robot process: 100 Hz control loop (odometry, path following, obstacle avoidance, watchdogs)\n"
      "on the hardware backend named in the config (real | sim | replay), streaming to avs-server over\n"
      "avs.v1.RobotLink and reconnecting with capped backoff. With cameras (sim: cameras.enabled) it streams\n"
      "depth points, appearance descriptors, JPEG images and landmark detections, and executes ProcessView\n"
      "(drive, point the pan-tilt unit, settle, capture, detect). SIGINT/SIGTERM stop it (robot left stopped).");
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
  double time_scale = 1.0;
  flags.AddDouble("time-scale", &time_scale,
                  "sim: simulated seconds per wall-clock second (default 1; the loop runs at control.rate_hz of "
                  "simulated time; the link's timeouts stay wall-clock). With can.transport udp give "
                  "avs-sim-drives the same --time-scale");
  std::string start, place_object;
  flags.AddString("start", &start, "sim: start pose X,Y,YAW (m, m, rad; world frame), overrides hardware.sim.start");
  flags.AddString("place-object", &place_object,
                  "sim: put an object in the world for this run, LABEL@FURNITURE[:DX:DY[:YAW]] (e.g. cereal_box@k_table)");
  int exit_code = 0;
  if (!flags.ParseFlagsOnly(argc, argv, &exit_code)) return exit_code;
  if (!(std::isfinite(time_scale) && time_scale >= 0.01 && time_scale <= 100)) {
    std::cerr << "avs-onboard: --time-scale must be in [0.01, 100], got " << time_scale << "\n";
    return 2;
  }
  absl::StatusOr<app::RobotConfig> loaded = app::LoadRobotConfig(config_path);
  if (!loaded.ok()) {
    std::cerr << "avs-onboard: " << loaded.status().message() << "\n";
    return 2;
  }
  app::RobotConfig config = *loaded;
  if (!server.empty()) config.link.server_address = server;
  if (!robot_id.empty()) config.robot_id = robot_id;
  if (!world.empty()) config.sim.world_file = world;
  if (!start.empty()) {
    absl::StatusOr<std::array<double, 3>> pose = app::ParseStartPose(start);
    if (!pose.ok()) {
      std::cerr << "avs-onboard: " << pose.status().message() << "\n";
      return 2;
    }
    config.sim.has_start = true;
    config.sim.start = *pose;
  }
  std::optional<avs::sim::ObjectSpec> placed;
  if (!place_object.empty()) {
    absl::StatusOr<avs::sim::ObjectSpec> spec = app::ParseObjectPlacement(place_object);
    if (!spec.ok()) {
      std::cerr << "avs-onboard: " << spec.status().message() << "\n";
      return 2;
    }
    placed = *spec;
  }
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
  if (time_scale != 1.0 && config.backend != app::Backend::kSim) {
    std::cerr << "avs-onboard: --time-scale applies to the sim backend only (hardware.backend is '"
              << app::BackendName(config.backend) << "')\n";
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
    if (placed) {
      loaded_world = avs::sim::WithObjects(*loaded_world, {*placed});
      if (!loaded_world.ok()) {
        std::cerr << "avs-onboard: --place-object " << place_object << ": " << loaded_world.status().message() << "\n";
        return 2;
      }
    }
    sim_world = std::move(*loaded_world);
  }
  // Cameras and the detector (the simulated robot has them unless
  // cameras.enabled is false; a replayed one has none).
  const bool cameras = config.backend == app::Backend::kSim && config.cameras.enabled;
  std::shared_ptr<const perception::ObjectDetector> detector;
  std::vector<std::string> landmark_labels;
  if (cameras) {
    absl::StatusOr<perception::ModelLibrary> models = perception::LoadModelLibrary(config.perception.models_index);
    if (!models.ok()) {
      std::cerr << "avs-onboard: " << config.perception.models_index_where << ": " << models.status().message() << "\n";
      return 2;
    }
    absl::StatusOr<std::unique_ptr<perception::ObjectDetector>> created =
        perception::ObjectDetector::Create(*models, config.perception.detector);
    if (!created.ok()) {
      std::cerr << "avs-onboard: " << config_path << ": perception: " << created.status().message() << "\n";
      return 2;
    }
    detector = std::move(*created);
    if (detector->labels().size() > static_cast<size_t>(control::LabelSet::kMax)) {
      std::cerr << "avs-onboard: " << config.perception.models_index << ": " << detector->labels().size()
                << " labels, more than the " << control::LabelSet::kMax << " a view can name\n";
      return 2;
    }
    absl::StatusOr<std::vector<std::string>> landmarks = app::LandmarkLabels(config, *models);
    if (!landmarks.ok()) {
      std::cerr << "avs-onboard: " << landmarks.status().message() << "\n";
      return 2;
    }
    landmark_labels = std::move(*landmarks);
  }

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const control::LoopClock clock(time_scale);
  control::LinkHealth health;
  avs::common::SpscQueue<control::ControlCommand> commands(16);
  avs::common::SpscQueue<control::CommandDone> done(64);
  avs::common::SpscQueue<control::StatusSample> status(1024);
  avs::common::SpscQueue<control::CaptureRequest> capture_requests(4);
  avs::common::SpscQueue<control::CaptureDone> captures_done(4);
  control::PoseHistory poses;
  link::ViewResults view_results;

  avs::v1::Hello hello;
  hello.set_robot_id(config.robot_id);
  hello.set_firmware_config_sha256(*digest);
  // A recording cannot be steered: no base capability in replay.
  link::LinkCapabilities capabilities;
  capabilities.base = config.backend != app::Backend::kReplay;
  if (capabilities.base) hello.add_capabilities(avs::v1::CAPABILITY_BASE);
  hello.add_capabilities(avs::v1::CAPABILITY_LASER);
  if (cameras) {
    for (avs::v1::Capability c : {avs::v1::CAPABILITY_DEPTH, avs::v1::CAPABILITY_CAMERA, avs::v1::CAPABILITY_PAN_TILT,
                                  avs::v1::CAPABILITY_DETECTOR}) {
      hello.add_capabilities(c);
    }
    capabilities.pan_tilt = true;
    capabilities.detector = true;
    capabilities.detector_labels = detector->labels();
    capabilities.pan_min_rad = config.cameras.pan_tilt.pan_min_rad;
    capabilities.pan_max_rad = config.cameras.pan_tilt.pan_max_rad;
    capabilities.tilt_min_rad = config.cameras.pan_tilt.tilt_min_rad;
    capabilities.tilt_max_rad = config.cameras.pan_tilt.tilt_max_rad;
  }
  hello.set_software_version("avs-onboard 0.1.0");
  hello.set_hardware(app::BackendName(config.backend));
  link::RobotLinkClient link(config.link, hello, capabilities, &health, &commands, &done, &status);
  link.SetClock(&clock);
  link.SetViewResults(&view_results);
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

  auto publish_scan = [&](const control::LaserFrame& frame) { link.Publish(ScanToTelemetry(frame, clock)); };
  std::unique_ptr<app::SimBase> sim_base;
  std::unique_ptr<app::ReplayBase> replay_base;
  std::unique_ptr<control::LaserInterface> laser_device;
  std::unique_ptr<app::SimPanTilt> pan_tilt;
  std::unique_ptr<app::SimCameras> camera;
  app::ReplayClock replay_clock;
  control::BaseInterface* base = nullptr;
  if (config.backend == app::Backend::kSim) {
    sim_base = std::make_unique<app::SimBase>(config, &*sim_world);
    laser_device = std::make_unique<app::SimLaser>(config, &*sim_world, sim_base.get(), publish_scan, &clock);
    base = sim_base.get();
    if (cameras) {
      pan_tilt = std::make_unique<app::SimPanTilt>(config.cameras.pan_tilt);
      camera = std::make_unique<app::SimCameras>(config, &*sim_world, sim_base.get(), pan_tilt.get(), &clock);
    }
  } else {
    replay_base = std::make_unique<app::ReplayBase>(&*replay, &replay_clock, config.control.wheel_radius_m,
                                                    config.control.track_width_m);
    laser_device = std::make_unique<app::ReplayLaser>(&*replay, &replay_clock, publish_scan);
    base = replay_base.get();
  }
  control::LaserInterface& laser = *laser_device;
  for (absl::Status s :
       {base->Configure(), laser.Configure(), pan_tilt != nullptr ? pan_tilt->Configure() : absl::OkStatus(),
        camera != nullptr ? camera->Configure() : absl::OkStatus()}) {
    if (!s.ok()) {
      std::cerr << "avs-onboard: " << s.message() << "\n";
      return 2;
    }
  }
  std::unique_ptr<app::PerceptionPipeline> perception;
  if (camera != nullptr) {
    app::PerceptionPipeline::Ports ports;
    ports.camera = camera.get();
    ports.poses = &poses;
    ports.clock = &clock;
    ports.requests = &capture_requests;
    ports.done = &captures_done;
    ports.results = &view_results;
    ports.publish = [&link](avs::v1::Telemetry t) { link.Publish(std::move(t)); };
    absl::StatusOr<std::unique_ptr<app::PerceptionPipeline>> created =
        app::PerceptionPipeline::Create(config, detector, landmark_labels, std::move(ports));
    if (!created.ok()) {
      std::cerr << "avs-onboard: " << created.status().message() << "\n";
      return 2;
    }
    perception = std::move(*created);
    perception->Start();  // before the cameras stream
  }
  for (absl::Status s :
       {base->Activate(), laser.Activate(), pan_tilt != nullptr ? pan_tilt->Activate() : absl::OkStatus(),
        camera != nullptr ? camera->Activate() : absl::OkStatus()}) {
    if (!s.ok()) {
      std::cerr << "avs-onboard: " << s.message() << "\n";
      return 1;
    }
  }
  control::ControlLoop loop(config.control, base, &laser, &health, &commands, &done, &status);
  loop.SetClock(&clock);
  loop.AttachPerception({pan_tilt.get(), camera != nullptr ? &capture_requests : nullptr,
                         camera != nullptr ? &captures_done : nullptr, &poses});
  loop.Start();
  link.Start();
  std::cout << "avs-onboard: robot '" << config.robot_id << "' (" << app::BackendName(config.backend) << ", "
            << (sim_world ? "world '" + sim_world->name() + "'"
                          : "recording " + config.replay_file + " (" + std::to_string(replay->duration_s) + " s)")
            << (cameras ? ", cameras, detector with " + std::to_string(detector->labels().size()) + " labels"
                        : ", no cameras")
            << (time_scale != 1.0 ? ", time scale " + std::to_string(time_scale) : "") << ") linking to "
            << config.link.server_address << std::endl;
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
  if (camera != nullptr) camera->Deactivate();
  if (perception != nullptr) perception->Stop();
  if (pan_tilt != nullptr) pan_tilt->Deactivate();
  laser.Deactivate();
  base->Deactivate();
  if (perception != nullptr) {
    const app::PerceptionPipelineStats& ps = perception->stats();
    std::cout << "avs-onboard: perception: " << ps.views.load() << " views (" << ps.views_failed.load() << " failed, "
              << ps.view_detections.load() << " detections), " << ps.landmark_frames.load() << " landmark frames ("
              << ps.landmark_detections.load() << " detections), " << ps.depth_messages.load() << " depth, "
              << ps.appearance_messages.load() << " appearance, " << ps.image_messages.load() << " images" << std::endl;
  }
  if (recording != nullptr) {
    const absl::Status closed = recording->Close();
    const recorder::RecorderStats rs = recording->stats();
    std::cout << "avs-onboard: recorded " << rs.recorded << " messages in " << rs.files << " file(s) under "
              << config.recorder.directory << " (dropped " << rs.dropped_queue_full + rs.dropped_write_error << ")"
              << (closed.ok() ? "" : ": " + std::string(closed.message())) << std::endl;
  }
  std::cout << "avs-onboard: commands stopped by the control loop: " << StopCounts(loop) << std::endl;
  if (sim_base != nullptr && sim_base->drive_base() != nullptr) {
    const app::DriveBase& drive_base = *sim_base->drive_base();
    const drivers::canopen::DriveSystemStatus& ds = drive_base.drives().status();
    std::cout << "avs-onboard: drives: " << ds.stop_events << " fault stops, " << ds.auto_fault_resets
              << " automatic fault resets (" << ds.auto_fault_reset_failures << " did not take), "
              << ds.faults_left_latched << " faults left latched (each logged with why)" << std::endl;
  }
  std::cout << "avs-onboard: stopped (collisions: " << (sim_base ? sim_base->collisions() : 0) << ", link connects: "
            << link.stats().connects.load() << ")" << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
