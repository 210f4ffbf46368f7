// The oracle baseline of the benchmark (DESIGN.md §8: "knows the object's
// position: shortest path to a view that sees it — the lower bound"). It
// reads the ground truth — the world with the placed target — and nothing the
// robot perceives, then drives the same simulated robot with the same control
// loop as the other methods and runs PROCESSVIEW there with the real detector;
// the search is FOUND only when the detector confirms the target.
//
//   1. The ground-truth costmap (GroundTruthCostmap): a 5 cm occupancy grid
//      rasterised from the world's solids in the robot body's height band
//      (0 .. 1.5 m: table tops count, not only what the laser sees), cells
//      outside every room unknown, inflated by the robot's radius with the
//      server's cost ramp (offboard/mapping/costmap.h).
//   2. The views that see the target (ViewsOfTarget): robot positions on a
//      lattice around the target, reachable on the costmap and with the
//      executive's view clearance to the true obstacles, the robot turned so
//      the camera (pan 0, on the pan-tilt unit's mount) faces the target and
//      tilted at it within the unit's limits; kept when the target's centre is
//      inside the camera frustum within the detector's range (2 m, the view
//      planner's CameraModel) and one of its faces is seen well enough for
//      the detector: facing the camera within max_face_angle_rad, at least
//      min_face_area_px2 and min_face_edge_px in the image (pinhole
//      projection of the face's area and shorter side, foreshortened by the
//      angle), and in line of
//      sight (a 3-D segment from the camera to the face centre, checked in
//      height bands on the world's obstacle map, so a table top occludes what
//      is under it and walls and closed doors block).
//   3. The nearest view (PlanNearestView): Dijkstra on the costmap from the
//      robot (mapping::TravelCostMap), the candidates in order of travel cost,
//      the shortest string-pulled path among the cheapest ones. The robot's own
//      position is a candidate too: if it already sees the target, the path is
//      empty and it only turns.
//   4. Driving (RunOracle): FollowPath along it, re-sent every resend_period_s
//      with the remaining waypoints and the TRUE map→odom (the oracle also
//      knows where the robot is, so odometry drift does not take it off the
//      path), then a PROCESSVIEW command at the view. If the detector does not
//      confirm (a face too oblique after all, a distractor in the way), the
//      next-nearest view at least retry_separation_m from those tried, up to
//      max_views views.
//
// Frames: planning is in the world frame; commands go to the robot in its map
// frame, which is its odometry frame at the start (X_world_map = the start
// pose), as in RunTrial; the detection comes back in that map frame.
//
// Thread-safety: the free functions are pure; RunOracle steps one robot on the
// calling thread.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "avs/v1/telemetry.pb.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/path_planner.h"
#include "offboard/views/view_geometry.h"
#include "onboard/app/robot_config.h"
#include "tools/bench/search/bench_robot.h"
#include "tools/bench/search/profile.h"
#include "tools/bench/search/sim_environment.h"
#include "tools/sim/world/world.h"

namespace avs::bench {

struct OracleOptions {
  // Frustum and detection range (the view planner's: 45° × 34.5°, 0.3 .. 2 m).
  offboard::views::CameraModel camera;
  // Views stand this far from the nearest obstacle (ExecutiveOptions::view_clearance_m).
  double view_clearance_m = 0.5;
  double candidate_spacing_m = 0.1;
  // What "sees a face" means (see the header comment). Calibrated on three_rooms
  // with the shipped detector (ORB models of firmware_config, RGB only) at 280
  // views of the cereal box, the mug and the stapler on tables, counters and
  // desks: every one of 84 views with >= 3000 px² of face detected the target
  // (faces up to 80° off), 33 of 55 with 2000..3000 px², none of 65 below
  // 1500 px² and none with a face narrower than 16 px. The angle limit keeps
  // within the detector's foreshortening bound (max_aspect_change 3: 70.5°).
  double max_face_angle_rad = 70.0 * M_PI / 180.0;
  double min_face_area_px2 = 3000.0;
  double min_face_edge_px = 16.0;
  // Driving, as the executive drives.
  double drive_speed_mps = 0.4;
  double turn_rate_radps = 0.8;
  double goal_tolerance_m = 0.3;
  double view_process_s = 5.0;  // for the view command's timeout
  double detection_min_confidence = 0.5;
  double resend_period_s = 1.0;
  // Further views after one without a confirmed detection.
  double retry_separation_m = 0.5;
  int max_views = 6;
  // The ground-truth map.
  offboard::mapping::CostmapOptions costmap;  // robot_radius_m: the robot's radius
  double grid_resolution_m = 0.05;
  double body_height_m = 1.5;  // the simulated body's (sim::DiffDriveOptions)
};

// InvalidArgument naming the first bad field.
absl::Status ValidateOracleOptions(const OracleOptions& options);

// Step 1: the world as an inflated costmap (world frame).
absl::StatusOr<offboard::mapping::Costmap> GroundTruthCostmap(const sim::World& world, const OracleOptions& options);

// The faces of a box object, in the renderer's names (front = the object's −y).
enum class ObjectFace { kFront, kBack, kLeft, kRight, kTop };
const char* ObjectFaceName(ObjectFace face);

// A robot pose from which the camera sees the target.
struct OracleView {
  sim::Pose2 X_world_base;
  double pan_rad = 0.0;   // the pan-tilt unit (positive left)
  double tilt_rad = 0.0;  // positive up
  std::array<double, 3> p_world_camera{};
  double range_m = 0.0;  // camera to the target's centre
  ObjectFace face = ObjectFace::kFront;  // the face seen best (largest in the image)
  double face_angle_rad = 0.0;           // between its normal and the line of sight
  double face_area_px2 = 0.0;
};

// Step 2 at one robot position `p_world_base`: the view from there, if it is
// one (traversable on `costmap`, the clearance, a face seen well; see the
// header comment). `cameras` gives the pan-tilt unit's mount and limits and the
// RGB camera's field of view and width.
std::optional<OracleView> ViewFrom(const sim::World& world, int target, const onboard::app::CameraConfig& cameras,
                                   const offboard::mapping::Costmap& costmap, const OracleOptions& options,
                                   sim::Vec2 p_world_base);
// Step 2: every view on the lattice (candidate_spacing_m, centred on the
// target) within the detector's range of world.objects()[target]. Empty if
// none qualifies or `target` is not an object of the world.
std::vector<OracleView> ViewsOfTarget(const sim::World& world, int target, const onboard::app::CameraConfig& cameras,
                                      const offboard::mapping::Costmap& costmap, const OracleOptions& options);

struct OraclePlan {
  OracleView view;
  offboard::mapping::Path path;  // world frame, from `from` to the view's position
  int reachable_views = 0;       // candidates reachable from `from`, not excluded
};

// Step 3: the view with the shortest path from `from`, skipping views within
// retry_separation_m of a position in `tried`. NotFound if none is reachable.
absl::StatusOr<OraclePlan> PlanNearestView(const offboard::mapping::Costmap& costmap,
                                           const std::vector<OracleView>& views, const sim::Pose2& from,
                                           const std::vector<sim::Vec2>& tried, const OracleOptions& options);

struct OracleTask {
  const sim::World* world = nullptr;  // with the target
  int target = -1;                    // index into world->objects()
  std::string label;                  // what the detector is asked for
  sim::Pose2 X_world_map;             // the robot's map frame: its start pose
  onboard::app::CameraConfig cameras;
  double time_limit_s = 1800;  // simulated, from now
};

struct OracleOutcome {
  std::string outcome;  // FOUND, FAILED or TIMED_OUT (as TrialResult::outcome)
  std::string reason;
  std::optional<avs::v1::Detection> found;  // the confirming detection, map frame
  int views = 0;                            // PROCESSVIEW commands run
  int decisions = 0;                        // views chosen
  int candidate_views = 0;                  // views that see the target (step 2)
  double first_path_m = 0.0;                // the planned path to the first view
  double estimated_trajectory_m = 0.0;      // from the poses the oracle read (the truth)
  double planning_wall_s = 0.0, planning_cpu_s = 0.0;
};

// Steps 1-4 with `robot` (created with the task's world; its depth stream may
// be off: nothing here reads telemetry). `observer` (may be empty) sees a
// Decision event per chosen view, an Action event per command and the
// confirming Detection. Planning time goes to profile->executive_s / _cpu_s.
OracleOutcome RunOracle(const OracleTask& task, BenchRobot* robot, const OracleOptions& options,
                        const SimSearchEnvironment::Observer& observer, TrialProfile* profile);

}  // namespace avs::bench
