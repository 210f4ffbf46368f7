#include "offboard/world_model/sim_telemetry.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "onboard/app/camera_rig.h"
#include "onboard/app/robot_config.h"
#include "onboard/app/sim_hardware.h"
#include "tools/sim/world/world_file.h"

namespace avs::offboard::world_model::testing {
namespace {

static_assert(std::endian::native == std::endian::little, "DepthPoints.points is little-endian float32");

constexpr double kStepS = 0.01;

// The sim's transform as the robot's own (camera_rig.h's ToPose3D then encodes it exactly as
// avs-onboard does).
onboard::perception::Rigid3 ToRobotRigid3(const sim::render::Rigid3& X) {
  onboard::perception::Rigid3 out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.R(r, c) = X.R(r, c);
  }
  out.t = {X.t.x, X.t.y, X.t.z};
  return out;
}

}  // namespace

google::protobuf::Timestamp Stamp(double s) {
  google::protobuf::Timestamp t;
  t.set_seconds(static_cast<int64_t>(std::floor(s)));
  t.set_nanos(static_cast<int32_t>((s - std::floor(s)) * 1e9));
  return t;
}

avs::v1::Telemetry OdometryTelemetry(double stamp_s, const sim::Pose2& X_odom_base) {
  avs::v1::Telemetry t;
  *t.mutable_odometry()->mutable_header()->mutable_stamp() = Stamp(stamp_s);
  t.mutable_odometry()->mutable_header()->set_frame_id("odom");
  t.mutable_odometry()->mutable_pose()->set_x(X_odom_base.p.x);
  t.mutable_odometry()->mutable_pose()->set_y(X_odom_base.p.y);
  t.mutable_odometry()->mutable_pose()->set_yaw(X_odom_base.yaw_rad);
  return t;
}

avs::v1::Telemetry LaserScanTelemetry(double stamp_s, const sim::LaserScan& s) {
  avs::v1::Telemetry t;
  auto* l = t.mutable_laser_scan();
  *l->mutable_header()->mutable_stamp() = Stamp(stamp_s);
  l->mutable_header()->set_frame_id("laser");
  l->mutable_sensor_pose()->set_x(s.mount.X_base_laser.p.x);
  l->mutable_sensor_pose()->set_y(s.mount.X_base_laser.p.y);
  l->mutable_sensor_pose()->set_yaw(s.mount.X_base_laser.yaw_rad);
  l->set_angle_min(static_cast<float>(s.angle_min_rad));
  l->set_angle_increment(static_cast<float>(s.angle_increment_rad));
  l->set_angle_max(static_cast<float>(s.AngleRad(s.ranges_m.size() - 1)));
  l->set_range_min(static_cast<float>(s.range_min_m));
  l->set_range_max(static_cast<float>(s.range_max_m));
  for (float r : s.ranges_m) l->add_ranges(r);
  return t;
}

avs::v1::Telemetry DepthPointsTelemetry(double stamp_s, const sim::render::DepthPoints& depth,
                                        const sim::Pose2& X_map_base, const sim::Pose2& X_odom_base,
                                        double range_max_m) {
  using sim::render::Rigid3;
  const Rigid3 X_base_optical = Rigid3::FromPose2(X_map_base).Inverse() * depth.X_map_optical;
  const Rigid3 X_odom_optical = Rigid3::FromPose2(X_odom_base) * X_base_optical;
  avs::v1::Telemetry t;
  avs::v1::DepthPoints* d = t.mutable_depth_points();
  *d->mutable_header()->mutable_stamp() = Stamp(stamp_s);
  d->mutable_header()->set_frame_id("camera_optical");
  *d->mutable_sensor_pose_odom() = onboard::app::ToPose3D(ToRobotRigid3(X_odom_optical));
  d->mutable_points()->assign(reinterpret_cast<const char*>(depth.xyz_optical_m.data()),
                              depth.xyz_optical_m.size() * sizeof(float));
  d->set_point_count(static_cast<uint32_t>(depth.size()));
  d->set_range_max(static_cast<float>(range_max_m));
  return t;
}

absl::StatusOr<std::unique_ptr<SimDrive>> SimDrive::Create(const SimDriveOptions& options) {
  absl::StatusOr<sim::World> world = sim::LoadWorld(options.world);
  if (!world.ok()) return world.status();
  absl::StatusOr<onboard::app::RobotConfig> config = onboard::app::LoadRobotConfig("firmware_config/robot.yaml");
  if (!config.ok()) return config.status();
  std::unique_ptr<SimDrive> drive(new SimDrive());
  drive->options_ = options;
  drive->world_ = std::make_unique<sim::World>(std::move(*world));
  sim::SimRobotOptions o = onboard::app::SimRobotOptionsFromConfig(*config, *drive->world_);
  o.laser.rate_hz = options.laser_rate_hz;
  o.cameras = options.cameras;
  drive->depth_range_max_m_ = o.depth.range_max_m;
  absl::StatusOr<std::unique_ptr<sim::SimRobot>> robot = sim::SimRobot::Create(drive->world_.get(), o, nullptr);
  if (!robot.ok()) return robot.status();
  drive->robot_ = std::move(*robot);
  return drive;
}

bool SimDrive::DriveTo(double gx, double gy, const Sink& sink) {
  const double r = robot_->body().options().wheel_radius_m, b = robot_->body().options().track_width_m;
  const int odometry_every = std::max(1, static_cast<int>(std::lround(1.0 / (options_.odometry_rate_hz * kStepS))));
  for (int i = 0; i < 6000; ++i) {
    const sim::Pose2& p = robot_->X_map_base();
    const double dx = gx - p.p.x, dy = gy - p.p.y;
    if (std::hypot(dx, dy) < 0.1) return true;
    const double err = std::remainder(std::atan2(dy, dx) - p.yaw_rad, 2 * M_PI);
    const double v = std::abs(err) > 0.3 ? 0.0 : 0.4, w = std::clamp(2.0 * err, -1.0, 1.0);
    t_ += kStepS;
    robot_->StepTo(t_, (v - w * b / 2) / r, (v + w * b / 2) / r);
    if (steps_++ % odometry_every == 0) sink(OdometryTelemetry(stamp_s(), robot_->body().X_odom_base()));
    if (robot_->scan_ready()) {
      const sim::LaserScan& scan = robot_->TakeScan();
      sink(LaserScanTelemetry(options_.t0_s + scan.stamp_s, scan));
    }
    if (robot_->depth_ready()) {
      const sim::render::DepthPoints& depth = robot_->TakeDepth();
      sink(DepthPointsTelemetry(stamp_s(), depth, robot_->X_map_base(), robot_->body().X_odom_base(),
                                depth_range_max_m_));
    }
  }
  return false;
}

}  // namespace avs::offboard::world_model::testing
