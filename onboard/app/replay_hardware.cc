#include "onboard/app/replay_hardware.h"

#include <chrono>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "avs/v1/telemetry.pb.h"
#include "onboard/recorder/mcap/mcap_reader.h"
#include "onboard/recorder/mcap/protobuf_schema.h"
#include "onboard/recorder/recorder.h"

namespace avs::onboard::app {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

}  // namespace

absl::StatusOr<Recording> LoadRecording(const std::string& path) {
  namespace mcap = recorder::mcap;
  absl::StatusOr<std::unique_ptr<mcap::McapReader>> reader = mcap::McapReader::Open(path, mcap::OpenMode::kRecover);
  if (!reader.ok()) return reader.status();
  Recording out;
  double first_s = -1;
  mcap::MessageCursor cursor = (*reader)->Messages();
  mcap::MessageView view;
  while (true) {
    absl::StatusOr<bool> more = cursor.Next(&view);
    if (!more.ok()) return more.status();
    if (!*more) break;
    if (view.channel->topic != recorder::kTelemetryTopic) continue;
    absl::StatusOr<avs::v1::Telemetry> t = mcap::ParseAs<avs::v1::Telemetry>(view);
    if (!t.ok()) return absl::InvalidArgumentError(absl::StrCat(path, ": ", t.status().message()));
    const double log_s = static_cast<double>(view.log_time) * 1e-9;
    if (first_s < 0) first_s = log_s;
    const double rel = log_s - first_s;
    if (t->has_odometry()) {
      const auto& o = t->odometry();
      out.odometry.push_back({rel, o.pose().x(), o.pose().y(), o.pose().yaw(), o.linear_velocity_mps(),
                              o.angular_velocity_radps()});
    } else if (t->has_laser_scan()) {
      const auto& s = t->laser_scan();
      if (s.ranges_size() > control::LaserFrame::kMaxRays) {
        return absl::InvalidArgumentError(absl::StrCat(path, ": a laser scan of ", s.ranges_size(), " rays (at most ",
                                                       control::LaserFrame::kMaxRays, ")"));
      }
      Recording::Scan scan;
      scan.t_s = rel;
      control::LaserFrame& f = scan.frame;
      f.angle_min_rad = s.angle_min();
      f.angle_increment_rad = s.angle_increment();
      f.range_min_m = s.range_min();
      f.range_max_m = s.range_max();
      f.scan_time_s = s.scan_time();
      f.mount_x_m = s.sensor_pose().x();
      f.mount_y_m = s.sensor_pose().y();
      f.mount_yaw_rad = s.sensor_pose().yaw();
      f.count = s.ranges_size();
      for (int i = 0; i < s.ranges_size(); ++i) f.ranges_m[i] = s.ranges(i);
      out.scans.push_back(std::move(scan));
    }
    out.duration_s = rel;
  }
  if (out.odometry.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": no odometry on ", std::string(recorder::kTelemetryTopic),
                                                   " (is this an avs-onboard recording?)"));
  }
  return out;
}

ReplayBase::ReplayBase(const Recording* recording, ReplayClock* clock, double wheel_radius_m, double track_width_m)
    : recording_(recording), clock_(clock), r_(wheel_radius_m), b_(track_width_m) {}

absl::Status ReplayBase::Configure() {
  if (recording_->odometry.empty()) return absl::InvalidArgumentError("replay: the recording has no odometry");
  return absl::OkStatus();
}

control::IoResult ReplayBase::Read(double now_s, double, control::WheelFeedback* out) noexcept {
  if (!clock_->started()) clock_->StartAt(now_s);
  const double t = clock_->At(now_s);
  const auto& odo = recording_->odometry;
  // Every recorded pose increment up to `t` turns into the wheel angles that
  // produce it (differential drive, midpoint heading).
  while (next_ < odo.size() && odo[next_].t_s <= t) {
    if (next_ > 0) {
      const auto& a = odo[next_ - 1];
      const auto& c = odo[next_];
      const double dyaw = Wrap(c.yaw - a.yaw);
      const double mid = a.yaw + 0.5 * dyaw;
      const double dx = c.x - a.x, dy = c.y - a.y;
      const double ds = dx * std::cos(mid) + dy * std::sin(mid);
      left_rad_ += (ds - 0.5 * b_ * dyaw) / r_;
      right_rad_ += (ds + 0.5 * b_ * dyaw) / r_;
    }
    left_radps_ = (odo[next_].v - 0.5 * b_ * odo[next_].w) / r_;
    right_radps_ = (odo[next_].v + 0.5 * b_ * odo[next_].w) / r_;
    ++next_;
  }
  if (next_ == odo.size() && !finished_.load(std::memory_order_relaxed)) {
    left_radps_ = right_radps_ = 0;
    finished_.store(true);
  }
  out->left_rad = left_rad_;
  out->right_rad = right_rad_;
  out->left_radps = left_radps_;
  out->right_radps = right_radps_;
  out->enabled = true;
  out->fault = false;
  out->heartbeat_lost = false;
  out->emcy_code = 0;
  return control::IoResult::kOk;
}

control::IoResult ReplayBase::Write(double, double, double left_radps, double right_radps, bool) noexcept {
  if (left_radps != 0 || right_radps != 0) motion_requests_.fetch_add(1, std::memory_order_relaxed);
  return control::IoResult::kOk;
}

ReplayLaser::ReplayLaser(const Recording* recording, ReplayClock* clock,
                         std::function<void(const control::LaserFrame&)> publish)
    : recording_(recording), clock_(clock), publish_(std::move(publish)) {}

ReplayLaser::~ReplayLaser() { Deactivate(); }

absl::Status ReplayLaser::Configure() { return absl::OkStatus(); }

absl::Status ReplayLaser::Activate() {
  running_ = true;
  thread_ = std::thread([this] { Run(); });
  return absl::OkStatus();
}

void ReplayLaser::Deactivate() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

control::IoResult ReplayLaser::Read(double, control::LaserFrame* out) noexcept {
  bool got = false;
  while (scans_.TryPop(out)) got = true;
  return got ? control::IoResult::kOk : control::IoResult::kNoData;
}

void ReplayLaser::Run() {
  size_t next = 0;
  const auto& scans = recording_->scans;
  control::LaserFrame frame;
  while (running_) {
    const double now = control::ControlLoop::Now();
    if (clock_->started()) {
      const double t = clock_->At(now);
      while (next < scans.size() && scans[next].t_s <= t) {
        frame = scans[next].frame;
        frame.stamp_s = now;
        scans_.TryPush(frame);
        if (publish_) publish_(frame);
        ++next;
      }
      if (next == scans.size()) finished_.store(true);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace avs::onboard::app
