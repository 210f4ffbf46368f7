// Test and benchmark support: a simulated robot (tools/sim/engine SimRobot with
// the firmware_config robot, odometry noise on) driven through a world, and its
// sensor outputs turned into avs.v1.Telemetry exactly as avs-onboard sends them:
//
//  - Odometry: X_odom_base (2-D) at the stamp.
//  - LaserScan: the scan's angles and ranges, sensor_pose = the laser mount in base_link.
//  - DepthPoints (the encoding the onboard side must produce too): header.frame_id
//    "camera_optical"; sensor_pose_odom = X_odom_base (the odometry pose at the frame's
//    stamp, lifted to 3-D as a rotation about z) · X_base_optical (the depth camera's
//    fixed mount); points = the frame's points in camera_optical (z forward, x right,
//    y down), packed as little-endian float32 x, y, z, 12 bytes per point, no padding;
//    point_count = number of points; range_max = the sensor's maximum range.
//    The simulator only gives X_map_optical (ground truth); X_base_optical is
//    recovered as X_map_base⁻¹ · X_map_optical with the true X_map_base, which is the
//    mount exactly.
//
// Not for production code: only tests and benchmarks link it.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "avs/v1/telemetry.pb.h"
#include "tools/sim/engine/sim_robot.h"
#include "tools/sim/world/world.h"

namespace avs::offboard::world_model::testing {

google::protobuf::Timestamp Stamp(double s);

avs::v1::Telemetry OdometryTelemetry(double stamp_s, const sim::Pose2& X_odom_base);
avs::v1::Telemetry LaserScanTelemetry(double stamp_s, const sim::LaserScan& scan);
avs::v1::Telemetry DepthPointsTelemetry(double stamp_s, const sim::render::DepthPoints& depth,
                                        const sim::Pose2& X_map_base, const sim::Pose2& X_odom_base,
                                        double range_max_m);

struct SimDriveOptions {
  std::string world = "tools/sim/worlds/three_rooms.yaml";
  bool cameras = false;  // depth frames at 10 Hz (and RGB, unused here)
  double laser_rate_hz = 10;
  double odometry_rate_hz = 20;
  double t0_s = 1.7e9;  // robot time at simulated time 0
};

class SimDrive {
 public:
  using Sink = std::function<void(const avs::v1::Telemetry&)>;

  static absl::StatusOr<std::unique_ptr<SimDrive>> Create(const SimDriveOptions& options);

  // Drives to (gx, gy) (world frame, steered by ground truth) at 0.4 m/s, sending
  // every odometry, scan and depth message to `sink` as it is produced. False if
  // the goal was not reached within 60 s of simulated time.
  bool DriveTo(double gx, double gy, const Sink& sink);

  sim::SimRobot& robot() { return *robot_; }
  const sim::World& world() const { return *world_; }
  // Robot time of the last step.
  double stamp_s() const { return options_.t0_s + t_; }

 private:
  SimDrive() = default;

  SimDriveOptions options_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::SimRobot> robot_;
  double t_ = 0;
  int steps_ = 0;
  double depth_range_max_m_ = 4.0;
};

}  // namespace avs::offboard::world_model::testing
