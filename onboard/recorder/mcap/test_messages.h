// Test helpers shared by the recorder's tests and benchmark: a scratch directory
// and typical robot messages (a 667-ray laser scan, odometry, commands, and one of
// every telemetry payload and link message kind).
#pragma once

#include <stdlib.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "avs/v1/command.pb.h"
#include "avs/v1/common.pb.h"
#include "avs/v1/telemetry.pb.h"

namespace avs::onboard::recorder::testing {

// A fresh directory under $TMPDIR, removed with everything in it on destruction.
class ScopedTempDir {
 public:
  ScopedTempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "avs_recorder_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) std::abort();
    path_ = tmpl;
  }
  ~ScopedTempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void SetStamp(uint64_t t_ns, v1::Header* header, const char* frame) {
  header->mutable_stamp()->set_seconds(static_cast<int64_t>(t_ns / 1000000000));
  header->mutable_stamp()->set_nanos(static_cast<int32_t>(t_ns % 1000000000));
  header->set_frame_id(frame);
}

// A Hokuyo-like scan: 667 rays over 240°, every 50th without a return (+inf).
inline v1::Telemetry MakeScan(uint64_t seq, uint64_t t_ns) {
  v1::Telemetry t;
  t.set_sequence(seq);
  v1::LaserScan* scan = t.mutable_laser_scan();
  SetStamp(t_ns, scan->mutable_header(), "laser");
  scan->mutable_sensor_pose()->set_x(0.12);
  scan->set_angle_min(-2.0944f);
  scan->set_angle_max(2.0944f);
  scan->set_angle_increment(0.00628f);
  scan->set_scan_time(0.1f);
  scan->set_range_min(0.02f);
  scan->set_range_max(5.6f);
  for (int i = 0; i < 667; ++i) {
    scan->add_ranges(i % 50 == 0 ? std::numeric_limits<float>::infinity()
                                 : 0.5f + 0.001f * static_cast<float>((static_cast<uint64_t>(i) * 37 + seq) % 5000));
  }
  return t;
}

inline v1::Telemetry MakeOdometry(uint64_t seq, uint64_t t_ns) {
  v1::Telemetry t;
  t.set_sequence(seq);
  v1::Odometry* odom = t.mutable_odometry();
  SetStamp(t_ns, odom->mutable_header(), "odom");
  odom->mutable_pose()->set_x(0.01 * static_cast<double>(seq));
  odom->mutable_pose()->set_y(-0.002 * static_cast<double>(seq));
  odom->mutable_pose()->set_yaw(-0.5);
  odom->set_linear_velocity_mps(0.3);
  odom->set_angular_velocity_radps(-0.05);
  odom->set_distance_m(1.5 * static_cast<double>(seq));
  return t;
}

inline v1::Command MakeCommand(uint64_t id, uint64_t t_ns) {
  v1::Command c;
  c.set_id(id);
  SetStamp(t_ns, c.mutable_header(), "map");
  v1::FollowPath* path = c.mutable_follow_path();
  for (int i = 0; i < 4; ++i) {
    v1::Pose2D* w = path->add_waypoints();
    w->set_x(i);
    w->set_y(-i * 0.5);
  }
  path->set_max_speed_mps(0.4);
  return c;
}

// One message of every kind the robot records, on its topic.
inline std::vector<std::pair<std::string, std::unique_ptr<google::protobuf::Message>>> EveryKind(uint64_t seq,
                                                                                                 uint64_t t_ns) {
  std::vector<std::pair<std::string, std::unique_ptr<google::protobuf::Message>>> out;
  auto telemetry = [&](auto fill) {
    auto t = std::make_unique<v1::Telemetry>();
    t->set_sequence(seq);
    fill(t.get());
    out.emplace_back("/telemetry", std::move(t));
  };
  out.emplace_back("/telemetry", std::make_unique<v1::Telemetry>(MakeScan(seq, t_ns)));
  out.emplace_back("/telemetry", std::make_unique<v1::Telemetry>(MakeOdometry(seq, t_ns)));
  telemetry([&](v1::Telemetry* t) {
    v1::DepthPoints* d = t->mutable_depth_points();
    SetStamp(t_ns, d->mutable_header(), "camera_optical");
    d->mutable_sensor_pose_odom()->mutable_orientation()->set_w(1.0);
    std::string points(12 * 3, '\0');
    for (size_t i = 0; i < points.size(); ++i) points[i] = static_cast<char>(i * 7 + seq);
    d->set_points(points);
    d->set_point_count(3);
    d->set_range_max(4.0f);
  });
  telemetry([&](v1::Telemetry* t) {
    v1::Image* im = t->mutable_image();
    SetStamp(t_ns, im->mutable_header(), "camera_optical");
    im->set_width(640);
    im->set_height(480);
    im->set_jpeg(std::string("\xFF\xD8\xFF\xE0\x00\x10JFIF\x00\xFF\xD9", 14));
    im->set_pan_rad(0.25);
    im->set_tilt_rad(-0.1);
  });
  telemetry([&](v1::Telemetry* t) {
    v1::AppearanceDescriptor* a = t->mutable_appearance();
    SetStamp(t_ns, a->mutable_header(), "camera_optical");
    a->set_kind("hsv_grad_hist_v1");
    for (int i = 0; i < 32; ++i) a->add_values(static_cast<float>(i) / 32.0f);
  });
  telemetry([&](v1::Telemetry* t) {
    v1::Detection* d = t->mutable_detection();
    SetStamp(t_ns, d->mutable_header(), "map");
    d->set_label("cereal_box");
    d->set_confidence(0.93f);
    d->mutable_position()->set_z(0.8);
    d->set_view_id(0xFFFFFFFFFFull + seq);
    d->set_inliers(42);
  });
  telemetry([&](v1::Telemetry* t) {
    v1::DriveState* d = t->mutable_drive_state();
    SetStamp(t_ns, d->mutable_header(), "");
    d->set_axis("left");
    d->set_node_id(2);
    d->set_state(v1::CIA402_STATE_OPERATION_ENABLED);
    d->set_statusword(0x0637);
    d->set_velocity_radps(-3.5);
    d->set_heartbeat_ok(true);
  });
  telemetry([&](v1::Telemetry* t) {
    v1::SafetyState* s = t->mutable_safety_state();
    SetStamp(t_ns, s->mutable_header(), "");
    s->set_link_timeout(true);
    s->set_stale_commands(18446744073709551615ull);
    s->set_closest_obstacle_m(std::numeric_limits<float>::infinity());
  });
  out.emplace_back("/commands", std::make_unique<v1::Command>(MakeCommand(seq + 1, t_ns)));
  {
    auto c = std::make_unique<v1::Command>();
    c->set_id(seq + 1000);
    v1::ProcessView* v = c->mutable_process_view();
    v->set_view_id(seq);
    v->mutable_pose()->set_yaw(3.0);
    v->add_labels("mug");
    v->add_labels("stapler \xC3\xA9");  // UTF-8
    out.emplace_back("/commands", std::move(c));
  }
  {
    auto c = std::make_unique<v1::Command>();
    c->set_id(seq + 2000);
    c->mutable_stop();
    out.emplace_back("/commands", std::move(c));
  }
  {
    auto ack = std::make_unique<v1::CommandAck>();
    SetStamp(t_ns, ack->mutable_header(), "");
    ack->set_command_id(seq + 1);
    ack->set_status(v1::ACK_STATUS_REJECTED_STALE);
    out.emplace_back("/acks", std::move(ack));
  }
  {
    auto r = std::make_unique<v1::CommandResult>();
    r->set_command_id(seq + 1);
    r->set_outcome(v1::COMMAND_OUTCOME_SUCCEEDED);
    r->add_detections()->set_label("mug");
    r->add_detections()->set_confidence(0.5f);
    out.emplace_back("/results", std::move(r));
  }
  {
    auto tf = std::make_unique<v1::Transform2D>();
    SetStamp(t_ns, tf->mutable_header(), "map");
    tf->set_child_frame_id("odom");
    tf->mutable_pose()->set_x(-1e-300);
    out.emplace_back("/map_to_odom", std::move(tf));
  }
  return out;
}

}  // namespace avs::onboard::recorder::testing
