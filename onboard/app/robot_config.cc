#include "onboard/app/robot_config.h"

#include <filesystem>
#include <numbers>

#include "onboard/common/status_macros.h"

namespace avs::onboard::app {

const char* BackendName(Backend backend) {
  switch (backend) {
    case Backend::kReal: return "real";
    case Backend::kSim: return "sim";
    case Backend::kReplay: return "replay";
  }
  return "?";
}

absl::Status ParseRobotConfig(common::ConfigReader& r, RobotConfig* c) {
  using common::Range;
  r.Required("robot_id", &c->robot_id);
  if (r.ok() && (c->robot_id.empty() || c->robot_id.size() > 64 ||
                 c->robot_id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") !=
                     std::string::npos)) {
    r.Error("robot_id", "must be 1-64 characters of [A-Za-z0-9_.-]");
  }
  r.Section("hardware", true, [&](common::ConfigReader& h) {
    h.Enum("backend", &c->backend, {{"real", Backend::kReal}, {"sim", Backend::kSim}, {"replay", Backend::kReplay}},
           true);
    h.Optional("replay_file", &c->replay_file);
    h.Section("sim", false, [&](common::ConfigReader& s) {
      s.Required("world_file", &c->sim.world_file);
      if (s.Has("start")) {
        c->sim.has_start = true;
        s.Optional("start", &c->sim.start);
      }
      s.Optional("odometry_noise_fraction", &c->sim.odometry_noise_fraction, Range{0, 0.5})
          .Optional("odometry_heading_noise_deg_per_m", &c->sim.odometry_heading_noise_deg_per_m, Range{0, 45})
          .Optional("laser_range_noise_m", &c->sim.laser_range_noise_m, Range{0, 1})
          .Optional("depth_noise_per_m2", &c->sim.depth_noise_per_m2, Range{0, 0.1});
      int64_t seed = static_cast<int64_t>(c->sim.seed);
      s.Optional("seed", &seed, Range{0, 9.0e15});
      c->sim.seed = static_cast<uint64_t>(seed);
    });
    if (h.ok() && c->backend == Backend::kSim && c->sim.world_file.empty()) {
      h.Error("sim", "backend 'sim' needs a sim section with world_file");
    }
    if (h.ok() && c->backend == Backend::kReplay && c->replay_file.empty()) {
      h.Error("replay_file", "backend 'replay' needs replay_file");
    }
  });
  r.Section("link", true, [&](common::ConfigReader& l) {
    link::LinkConfig& k = c->link;
    l.Required("server_address", &k.server_address)
        .Optional("heartbeat_period_s", &k.heartbeat_period_s, Range{0.01, 5})
        .Optional("server_timeout_s", &k.server_timeout_s, Range{0.05, 60})
        .Optional("reconnect_initial_s", &k.reconnect_initial_s, Range{0.01, 2})
        .Optional("reconnect_max_s", &k.reconnect_max_s, Range{0.01, 2})
        .Optional("command_max_age_s", &k.command_max_age_s, Range{0.01, 60})
        .Optional("max_message_bytes", &k.max_message_bytes, Range{1024, 1024.0 * 1024 * 1024})
        .Optional("telemetry_rate_hz", &k.telemetry_rate_hz, Range{0.1, 100});
    int64_t buffer = static_cast<int64_t>(k.telemetry_buffer);
    l.Optional("telemetry_buffer", &buffer, Range{16, 1e7});
    k.telemetry_buffer = static_cast<size_t>(buffer);
    if (l.ok() && k.reconnect_max_s < k.reconnect_initial_s) {
      l.Error("reconnect_max_s", "must be >= reconnect_initial_s");
    }
  });
  r.Section("control", true, [&](common::ConfigReader& l) {
    control::ControlConfig& k = c->control;
    l.Optional("rate_hz", &k.rate_hz, Range{10, 1000})
        .Optional("telemetry_rate_hz", &k.telemetry_rate_hz, Range{1, 100})
        .Optional("realtime_priority", &k.realtime_priority, Range{0, 99})
        .Optional("link_timeout_s", &k.link_timeout_s, Range{0.02, 10})
        .Optional("link_abort_s", &k.link_abort_s, Range{0.02, 600})
        .Optional("laser_timeout_s", &k.laser_timeout_s, Range{0.05, 10})
        .Optional("laser_startup_grace_s", &k.laser_startup_grace_s, Range{0, 600})
        .Optional("lookahead_m", &k.lookahead_m, Range{0.05, 5})
        .Optional("goal_tolerance_m", &k.goal_tolerance_m, Range{0.01, 2})
        .Optional("yaw_tolerance_rad", &k.yaw_tolerance_rad, Range{0.001, 1})
        .Optional("heading_gain", &k.heading_gain, Range{0.01, 20})
        .Optional("turn_in_place_rad", &k.turn_in_place_rad, Range{0.05, 3.2})
        .Optional("blocked_timeout_s", &k.blocked_timeout_s, Range{0.1, 600})
        .Optional("escape_after_s", &k.escape_after_s, Range{0, 600});
  });
  if (r.ok() && c->control.link_abort_s < c->control.link_timeout_s) {
    r.Error("control", "link_abort_s must be >= link_timeout_s");
  }
  r.Section("base", true, [&](common::ConfigReader& b) {
    control::ControlConfig& k = c->control;
    b.Required("wheel_radius_m", &k.wheel_radius_m, Range{0.01, 1})
        .Required("track_width_m", &k.track_width_m, Range{0.05, 3})
        .Required("robot_radius_m", &k.robot_radius_m, Range{0.05, 2})
        .Required("max_linear_mps", &k.max_linear_mps, Range{0.01, 5})
        .Required("max_angular_radps", &k.max_angular_radps, Range{0.01, 10})
        .Optional("max_linear_accel_mps2", &k.max_linear_accel_mps2, Range{0.01, 20})
        .Optional("max_angular_accel_radps2", &k.max_angular_accel_radps2, Range{0.01, 50})
        .Required("safety_margin_m", &k.safety_margin_m, Range{0, 2});
  });
  // These parsers return their own first error (which also lands in `r` when it
  // names a key); keep it so cross-field checks inside them are not lost.
  absl::Status sections;
  r.Section("can", true, [&](common::ConfigReader& k) { sections.Update(hal::ParseCanBusConfig(k, &c->can)); });
  r.Section("drives", true,
            [&](common::ConfigReader& d) { sections.Update(drivers::canopen::ParseDrivesConfig(d, &c->drives)); });
  r.Section("sim_drives", false,
            [&](common::ConfigReader& d) { sections.Update(sim::ParseSimDriveDynamics(d, &c->sim_drives)); });
  if (r.ok() && c->can.transport == hal::CanTransport::kInProcess && c->backend != Backend::kSim) {
    r.Error("can.transport", "in_process is only for the sim backend (the drives run inside avs-onboard)");
  }
  r.Section("recorder", false, [&](common::ConfigReader& k) {
    k.Optional("enabled", &c->record).Optional("directory", &c->recorder.directory).Optional("prefix", &c->recorder.prefix);
    double max_mb = static_cast<double>(c->recorder.max_bytes) / (1 << 20);
    k.Optional("max_file_mb", &max_mb, Range{1, 1 << 20}).Optional("flush_period_s", &c->recorder.flush_period_s, Range{0.01, 3600});
    c->recorder.max_bytes = static_cast<uint64_t>(max_mb * (1 << 20));
    if (k.ok() && c->record && c->recorder.directory.empty()) k.Error("directory", "needed when enabled");
  });
  r.Section("laser", false, [&](common::ConfigReader& l) {
    l.Optional("mount", &c->laser_mount).Optional("height_m", &c->laser_height_m, Range{0.01, 3});
  });
  constexpr double kPi = std::numbers::pi;
  r.Section("cameras", false, [&](common::ConfigReader& k) {
    CameraConfig& cam = c->cameras;
    k.Optional("enabled", &cam.enabled);
    k.Section("rgb", false, [&](common::ConfigReader& g) {
      g.Optional("width_px", &cam.rgb.width_px, Range{16, 8192})
          .Optional("height_px", &cam.rgb.height_px, Range{16, 8192})
          .Optional("horizontal_fov_rad", &cam.rgb.horizontal_fov_rad, Range{0.05, 3.0})
          .Optional("rate_hz", &cam.rgb.rate_hz, Range{0.01, 30});
    });
    k.Section("pan_tilt", false, [&](common::ConfigReader& p) {
      PanTiltConfig& u = cam.pan_tilt;
      p.Optional("center_m", &u.center_m)
          .Optional("yaw_offset_rad", &u.yaw_offset_rad, Range{-kPi, kPi})
          .Optional("pan_min_rad", &u.pan_min_rad, Range{-kPi, kPi})
          .Optional("pan_max_rad", &u.pan_max_rad, Range{-kPi, kPi})
          .Optional("tilt_min_rad", &u.tilt_min_rad, Range{-kPi / 2, kPi / 2})
          .Optional("tilt_max_rad", &u.tilt_max_rad, Range{-kPi / 2, kPi / 2})
          .Optional("speed_radps", &u.speed_radps, Range{0.01, 20});
      if (p.ok() && (u.pan_min_rad > 0 || u.pan_max_rad < 0)) p.Error("pan_min_rad", "the range must contain 0");
      if (p.ok() && (u.tilt_min_rad > 0 || u.tilt_max_rad < 0)) p.Error("tilt_min_rad", "the range must contain 0");
    });
    k.Section("depth", false, [&](common::ConfigReader& d) {
      DepthCameraConfig& z = cam.depth;
      d.Optional("width_px", &z.width_px, Range{16, 8192})
          .Optional("height_px", &z.height_px, Range{16, 8192})
          .Optional("horizontal_fov_rad", &z.horizontal_fov_rad, Range{0.05, 3.0})
          .Optional("vertical_fov_rad", &z.vertical_fov_rad, Range{0.05, 3.0})
          .Optional("mount_m", &z.mount_m)
          .Optional("yaw_rad", &z.yaw_rad, Range{-kPi, kPi})
          .Optional("tilt_rad", &z.tilt_rad, Range{-kPi / 2, kPi / 2})
          .Optional("range_min_m", &z.range_min_m, Range{0, 100})
          .Optional("range_max_m", &z.range_max_m, Range{0.01, 100})
          .Optional("rate_hz", &z.rate_hz, Range{0.1, 60})
          .Optional("point_stride_px", &z.point_stride_px, Range{1, 64});
      if (d.ok() && z.range_min_m >= z.range_max_m) d.Error("range_max_m", "must be above range_min_m");
    });
  });
  r.Section("perception", false, [&](common::ConfigReader& k) {
    PerceptionConfig& q = c->perception;
    k.Optional("models_index", &q.models_index)
        .Optional("settle_s", &c->control.view_settle_s, Range{0, 60})
        .Optional("view_timeout_s", &c->control.view_timeout_s, Range{0.1, 600})
        .Optional("depth_telemetry_rate_hz", &q.depth_telemetry_rate_hz, Range{0, 60})
        .Optional("jpeg_rate_hz", &q.jpeg_rate_hz, Range{0, 30})
        .Optional("jpeg_quality", &q.jpeg_quality, Range{1, 100})
        .Optional("jpeg_max_width_px", &q.jpeg_max_width_px, Range{0, 8192})
        .Optional("landmark_rate_hz", &q.landmark_rate_hz, Range{0, 30})
        .Optional("landmark_labels", &q.landmark_labels)
        .Optional("landmark_min_travel_m", &q.landmark_min_travel_m, Range{0, 100})
        .Optional("landmark_min_turn_deg", &q.landmark_min_turn_deg, Range{0, 180})
        .Optional("landmark_max_interval_s", &q.landmark_max_interval_s, Range{0, 3600})
        .Optional("capture_depth_stride_px", &q.capture_depth_stride_px, Range{1, 16});
    k.Section("detector", false, [&](common::ConfigReader& d) { perception::ParseDetectorOptions(d, &q.detector); });
    if (k.Has("models_index")) q.models_index_where = k.Where("models_index") + ": perception.models_index";
    if (k.Has("landmark_labels")) q.landmark_labels_where = k.Where("landmark_labels") + ": perception.landmark_labels";
    if (k.ok() && q.models_index.empty()) k.Error("models_index", "must name the models index (models.yaml)");
  });
  AVS_RETURN_IF_ERROR(r.Finish());
  if (c->perception.models_index_where.empty()) {
    c->perception.models_index_where = r.file() + ": perception.models_index";
  }
  if (c->perception.landmark_labels_where.empty()) {
    c->perception.landmark_labels_where = r.file() + ": perception.landmark_labels";
  }
  return sections;
}

absl::StatusOr<RobotConfig> LoadRobotConfig(const std::string& path) {
  AVS_ASSIGN_OR_RETURN(common::ConfigDocument doc, common::LoadConfigFile(path));
  RobotConfig config;
  config.source_file = path;
  common::ConfigReader reader(doc);
  AVS_RETURN_IF_ERROR(ParseRobotConfig(reader, &config));
  // Files named in the config are relative to its folder.
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (!config.sim.world_file.empty() && std::filesystem::path(config.sim.world_file).is_relative()) {
    config.sim.world_file = (dir / config.sim.world_file).lexically_normal().string();
  }
  if (!config.replay_file.empty() && std::filesystem::path(config.replay_file).is_relative()) {
    config.replay_file = (dir / config.replay_file).lexically_normal().string();
  }
  if (std::filesystem::path(config.perception.models_index).is_relative()) {
    config.perception.models_index = (dir / config.perception.models_index).lexically_normal().string();
  }
  return config;
}

}  // namespace avs::onboard::app
