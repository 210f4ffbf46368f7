#include "tools/bench/search/oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "offboard/mapping/occupancy_grid.h"

namespace avs::bench {
namespace {

namespace mapping = offboard::mapping;

// The cheapest candidates (by travel cost) whose paths are measured for the shortest.
constexpr size_t kPathsMeasured = 40;
// Sight lines are checked in pieces this long, each against its own height band.
constexpr double kSightStepM = 0.1;
// Face centres are pushed this far out along the normal for the sight line (so it
// ends outside the target's own box).
constexpr double kFaceOffsetM = 0.01;

using Vec3 = std::array<double, 3>;

Vec3 Sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double Dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double Norm3(const Vec3& a) { return std::sqrt(Dot3(a, a)); }

struct Face {
  ObjectFace face;
  Vec3 center;  // world frame
  Vec3 normal;  // unit, outwards
  double a_m = 0, b_m = 0;  // its two side lengths
};

// The five faces of the target's box the camera can see (the bottom rests on its support).
std::vector<Face> FacesOf(const sim::Object& o) {
  const double w = o.size_m[0], d = o.size_m[1], h = o.size_m[2];
  const double zc = o.z_m + 0.5 * h;
  struct Local {
    ObjectFace face;
    sim::Vec2 c, n;
    double dz, nz, a, b;
  };
  const Local local[] = {
      {ObjectFace::kFront, {0, -d / 2}, {0, -1}, 0, 0, w, h}, {ObjectFace::kBack, {0, d / 2}, {0, 1}, 0, 0, w, h},
      {ObjectFace::kLeft, {-w / 2, 0}, {-1, 0}, 0, 0, d, h},  {ObjectFace::kRight, {w / 2, 0}, {1, 0}, 0, 0, d, h},
      {ObjectFace::kTop, {0, 0}, {0, 0}, h / 2, 1, w, d},
  };
  std::vector<Face> faces;
  for (const Local& l : local) {
    const sim::Vec2 c = o.X_map_object * l.c;
    const sim::Vec2 n = sim::Rotate(l.n, o.X_map_object.yaw_rad);
    faces.push_back({l.face, {c.x, c.y, zc + l.dz}, {n.x, n.y, l.nz}, l.a, l.b});
  }
  return faces;
}

// True if the straight 3-D segment a→b passes through a solid of `map`: checked
// piecewise, each piece against the solids overlapping its own height range.
bool SightBlocked(const sim::ObstacleMap& map, const Vec3& a, const Vec3& b) {
  const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
  const int pieces = std::max(1, static_cast<int>(std::ceil(len / kSightStepM)));
  for (int i = 0; i < pieces; ++i) {
    const double t0 = static_cast<double>(i) / pieces, t1 = static_cast<double>(i + 1) / pieces;
    const sim::Vec2 p0{a[0] + t0 * (b[0] - a[0]), a[1] + t0 * (b[1] - a[1])};
    const sim::Vec2 p1{a[0] + t1 * (b[0] - a[0]), a[1] + t1 * (b[1] - a[1])};
    const double z0 = a[2] + t0 * (b[2] - a[2]), z1 = a[2] + t1 * (b[2] - a[2]);
    if (map.SegmentBlocked(p0, p1, {std::min(z0, z1), std::max(z0, z1)})) return true;
  }
  return false;
}

bool PositiveFinite(double v) { return v > 0 && std::isfinite(v); }

avs::v1::Pose2D ToProto(const sim::Pose2& X) {
  avs::v1::Pose2D p;
  p.set_x(X.p.x);
  p.set_y(X.p.y);
  p.set_yaw(X.yaw_rad);
  return p;
}

enum class Drive { kReached, kFailed, kEnded };

// Commands the robot and steps it until they end, on the oracle's true knowledge
// of where the robot is.
class Driver {
 public:
  Driver(BenchRobot* robot, const OracleTask& task, const OracleOptions& options,
         const SimSearchEnvironment::Observer& observer)
      : robot_(robot),
        task_(task),
        options_(options),
        observer_(observer),
        deadline_s_(robot->time_s() + task.time_limit_s),
        last_(robot->X_world_base().p) {}

  bool Ended() const { return robot_->time_s() >= deadline_s_; }
  double estimated_trajectory_m() const { return estimated_m_; }

  void Emit(avs::v1::SearchEvent e) const {
    if (observer_) observer_(robot_->time_s(), robot_->X_world_base(), e);
  }
  void Note(const std::string& text) const {
    avs::v1::SearchEvent e;
    e.mutable_decision()->set_trigger(absl::StrCat("oracle: ", text));
    Emit(std::move(e));
  }

  // Along `path` (world frame; its first point is where the robot starts).
  Drive Follow(const std::vector<mapping::Vec2>& path, double timeout_s, std::string* why) {
    const double deadline = robot_->time_s() + timeout_s;
    size_t segment = 0;
    std::vector<uint64_t> superseded;
    uint64_t id = 0;
    while (true) {
      if (Ended()) return Stop(id, avs::v1::ACTION_TYPE_MOVE, 0);
      NotePose();
      // The leg the robot is on: the nearest of the next few.
      const sim::Vec2 here = robot_->X_world_base().p;
      double best = std::numeric_limits<double>::infinity();
      for (size_t k = segment; k + 1 < path.size() && k <= segment + 3; ++k) {
        const double d = sim::PointSegmentDistance(here, {path[k].x, path[k].y}, {path[k + 1].x, path[k + 1].y});
        if (d <= best) best = d, segment = k;
      }
      avs::v1::Command command;
      avs::v1::FollowPath* follow = command.mutable_follow_path();
      const sim::Pose2 X_map_world = task_.X_world_map.Inverse();
      for (size_t k = std::min(segment + 1, path.size() - 1); k < path.size(); ++k) {
        *follow->add_waypoints() = ToProto({X_map_world * sim::Vec2{path[k].x, path[k].y}, 0.0});
      }
      *follow->mutable_map_to_odom() = MapToOdom();
      follow->set_max_speed_mps(options_.drive_speed_mps);
      follow->set_goal_tolerance_m(options_.goal_tolerance_m);
      absl::StatusOr<uint64_t> sent = robot_->Send(command);
      if (!sent.ok()) {
        *why = absl::StrCat("the robot refused the path: ", sent.status().message());
        return Drive::kFailed;
      }
      if (id != 0) superseded.push_back(id);
      id = *sent;
      const std::optional<avs::v1::CommandResult> r =
          StepUntil(id, std::min(robot_->time_s() + options_.resend_period_s, deadline));
      // Results of the commands this one preempted are of no interest.
      for (const uint64_t old : superseded) (void)robot_->TakeResult(old);
      if (r) {
        NotePose();
        Action(avs::v1::ACTION_TYPE_MOVE, 0, id, r->outcome());
        if (r->outcome() == avs::v1::COMMAND_OUTCOME_SUCCEEDED) return Drive::kReached;
        *why = absl::StrCat("the drive ended ", avs::v1::CommandOutcome_Name(r->outcome()));
        return Drive::kFailed;
      }
      if (!Ended() && robot_->time_s() + 1e-9 >= deadline) {
        Stop(id, avs::v1::ACTION_TYPE_MOVE, 0);
        *why = absl::StrFormat("the drive took longer than %.0f s", timeout_s);
        return Drive::kFailed;
      }
    }
  }

  // PROCESSVIEW at `view`; the result when it succeeded.
  Drive ProcessView(const OracleView& view, uint64_t view_id, avs::v1::CommandResult* result, std::string* why) {
    avs::v1::Command command;
    avs::v1::ProcessView* pv = command.mutable_process_view();
    pv->set_view_id(view_id);
    *pv->mutable_pose() = ToProto(task_.X_world_map.Inverse() * view.X_world_base);
    *pv->mutable_map_to_odom() = MapToOdom();
    pv->set_pan_rad(view.pan_rad);
    pv->set_tilt_rad(view.tilt_rad);
    pv->add_labels(task_.label);
    const sim::Vec2 here = robot_->X_world_base().p;
    const double travel_s = std::hypot(view.X_world_base.p.x - here.x, view.X_world_base.p.y - here.y) /
                            options_.drive_speed_mps;
    const double timeout_s = 3 * travel_s + 30.0 + 3 * options_.view_process_s;
    absl::StatusOr<uint64_t> id = robot_->Send(command);
    if (!id.ok()) {
      *why = absl::StrCat("the robot refused the view: ", id.status().message());
      return Drive::kFailed;
    }
    const std::optional<avs::v1::CommandResult> r = StepUntil(*id, robot_->time_s() + timeout_s);
    NotePose();
    if (!r) {
      if (Ended()) return Stop(*id, avs::v1::ACTION_TYPE_PROCESS_VIEW, view_id);
      Stop(*id, avs::v1::ACTION_TYPE_PROCESS_VIEW, view_id);
      *why = absl::StrFormat("the view took longer than %.0f s", timeout_s);
      return Drive::kFailed;
    }
    Action(avs::v1::ACTION_TYPE_PROCESS_VIEW, view_id, *id, r->outcome());
    if (r->outcome() != avs::v1::COMMAND_OUTCOME_SUCCEEDED) {
      *why = absl::StrCat("the view ended ", avs::v1::CommandOutcome_Name(r->outcome()));
      return Drive::kFailed;
    }
    *result = *r;
    return Drive::kReached;
  }

 private:
  // The true pose of odom in the map frame (what a perfect localiser would send).
  avs::v1::Transform2D MapToOdom() const {
    const sim::Pose2 X_map_base = task_.X_world_map.Inverse() * robot_->X_world_base();
    const sim::Pose2 X_map_odom = X_map_base * robot_->X_odom_base().Inverse();
    avs::v1::Transform2D t;
    t.mutable_header()->set_frame_id("map");
    t.set_child_frame_id("odom");
    *t.mutable_pose() = ToProto(X_map_odom);
    return t;
  }

  std::optional<avs::v1::CommandResult> StepUntil(uint64_t id, double until_s) {
    while (true) {
      if (std::optional<avs::v1::CommandResult> r = robot_->TakeResult(id)) return r;
      if (robot_->time_s() + 1e-9 >= std::min(until_s, deadline_s_)) return std::nullopt;
      robot_->Step(sink_);
    }
  }

  // Stops the robot (the active command `id` ends PREEMPTED).
  Drive Stop(uint64_t id, avs::v1::ActionType type, uint64_t subject) {
    avs::v1::Command stop;
    stop.mutable_stop();
    (void)robot_->Send(stop);
    if (id != 0) Action(type, subject, id, avs::v1::COMMAND_OUTCOME_PREEMPTED);
    return Drive::kEnded;
  }

  void Action(avs::v1::ActionType type, uint64_t subject, uint64_t id, avs::v1::CommandOutcome outcome) const {
    avs::v1::SearchEvent e;
    e.mutable_action()->set_action(type);
    e.mutable_action()->set_subject_id(subject);
    e.mutable_action()->set_command_id(id);
    e.mutable_action()->set_outcome(outcome);
    Emit(std::move(e));
  }

  void NotePose() {
    const sim::Vec2 p = robot_->X_world_base().p;
    estimated_m_ += std::hypot(p.x - last_.x, p.y - last_.y);
    last_ = p;
  }

  BenchRobot* robot_;
  const OracleTask& task_;
  const OracleOptions& options_;
  const SimSearchEnvironment::Observer& observer_;
  const double deadline_s_;
  const BenchRobot::TelemetrySink sink_ = [](const avs::v1::Telemetry&) {};  // no server listens
  sim::Vec2 last_;
  double estimated_m_ = 0.0;
};

// Accumulates the wall and thread-CPU time of its scope.
class PlanningSpan {
 public:
  PlanningSpan(double* wall_s, double* cpu_s) : wall_s_(wall_s), cpu_s_(cpu_s), wall0_(WallNowS()), cpu0_(ThreadCpuNowS()) {}
  ~PlanningSpan() {
    *wall_s_ += WallNowS() - wall0_;
    *cpu_s_ += ThreadCpuNowS() - cpu0_;
  }
  PlanningSpan(const PlanningSpan&) = delete;
  PlanningSpan& operator=(const PlanningSpan&) = delete;

 private:
  double *wall_s_, *cpu_s_;
  double wall0_, cpu0_;
};

}  // namespace

const char* ObjectFaceName(ObjectFace face) {
  switch (face) {
    case ObjectFace::kFront:
      return "front";
    case ObjectFace::kBack:
      return "back";
    case ObjectFace::kLeft:
      return "left";
    case ObjectFace::kRight:
      return "right";
    case ObjectFace::kTop:
      return "top";
  }
  return "?";
}

absl::Status ValidateOracleOptions(const OracleOptions& o) {
  auto bad = [](const std::string& field, double v, const std::string& want) {
    return absl::InvalidArgumentError(absl::StrCat("oracle options: ", field, " = ", v, ", want ", want));
  };
  if (absl::Status s = offboard::views::ValidateCameraModel(o.camera); !s.ok()) return s;
  if (absl::Status s = mapping::ValidateCostmapOptions(o.costmap); !s.ok()) return s;
  if (!(o.view_clearance_m >= 0) || !std::isfinite(o.view_clearance_m)) return bad("view_clearance_m", o.view_clearance_m, ">= 0");
  if (!PositiveFinite(o.candidate_spacing_m) || o.candidate_spacing_m > 1) {
    return bad("candidate_spacing_m", o.candidate_spacing_m, "in (0, 1]");
  }
  if (!(o.max_face_angle_rad > 0 && o.max_face_angle_rad < M_PI / 2)) {
    return bad("max_face_angle_rad", o.max_face_angle_rad, "in (0, pi/2)");
  }
  if (!(o.min_face_area_px2 >= 0) || !std::isfinite(o.min_face_area_px2)) return bad("min_face_area_px2", o.min_face_area_px2, ">= 0");
  if (!(o.min_face_edge_px >= 0) || !std::isfinite(o.min_face_edge_px)) return bad("min_face_edge_px", o.min_face_edge_px, ">= 0");
  if (!PositiveFinite(o.drive_speed_mps)) return bad("drive_speed_mps", o.drive_speed_mps, "> 0");
  if (!PositiveFinite(o.turn_rate_radps)) return bad("turn_rate_radps", o.turn_rate_radps, "> 0");
  if (!(o.goal_tolerance_m >= 0) || !std::isfinite(o.goal_tolerance_m)) return bad("goal_tolerance_m", o.goal_tolerance_m, ">= 0");
  if (!(o.view_process_s >= 0) || !std::isfinite(o.view_process_s)) return bad("view_process_s", o.view_process_s, ">= 0");
  if (!(o.detection_min_confidence >= 0 && o.detection_min_confidence <= 1)) {
    return bad("detection_min_confidence", o.detection_min_confidence, "in [0, 1]");
  }
  if (!PositiveFinite(o.resend_period_s)) return bad("resend_period_s", o.resend_period_s, "> 0");
  if (!(o.retry_separation_m >= 0) || !std::isfinite(o.retry_separation_m)) {
    return bad("retry_separation_m", o.retry_separation_m, ">= 0");
  }
  if (o.max_views < 1) return bad("max_views", o.max_views, ">= 1");
  if (!PositiveFinite(o.grid_resolution_m) || o.grid_resolution_m > 1) {
    return bad("grid_resolution_m", o.grid_resolution_m, "in (0, 1]");
  }
  if (!PositiveFinite(o.body_height_m)) return bad("body_height_m", o.body_height_m, "> 0");
  return absl::OkStatus();
}

absl::StatusOr<mapping::Costmap> GroundTruthCostmap(const sim::World& world, const OracleOptions& options) {
  if (absl::Status s = ValidateOracleOptions(options); !s.ok()) return s;
  mapping::GridOptions grid_options;
  grid_options.resolution_m = options.grid_resolution_m;
  absl::StatusOr<mapping::OccupancyGrid> grid = mapping::OccupancyGrid::Create(grid_options);
  if (!grid.ok()) return grid.status();
  const sim::Box2& b = world.bounds();
  const mapping::CellIndex lo = grid->CellAt({b.min.x - 0.5, b.min.y - 0.5});
  const mapping::CellIndex hi = grid->CellAt({b.max.x + 0.5, b.max.y + 0.5});
  if (absl::Status s = grid->GrowToContain({lo, {hi.x + 1, hi.y + 1}}); !s.ok()) {
    return absl::Status(s.code(), absl::StrCat("world '", world.name(), "': ", s.message()));
  }
  // A cell is occupied if a solid in the body's height band reaches within half
  // its diagonal of the centre; free if inside a room; else unknown.
  const sim::HeightBand body{0.0, options.body_height_m};
  const double half_diagonal = 0.5 * options.grid_resolution_m * std::sqrt(2.0);
  for (int y = lo.y; y <= hi.y; ++y) {
    for (int x = lo.x; x <= hi.x; ++x) {
      const mapping::Vec2 c = grid->CellCenter({x, y});
      const sim::Vec2 p{c.x, c.y};
      if (world.obstacles().CircleCollision(p, half_diagonal, body)) {
        (void)grid->SetProbability({x, y}, grid_options.max_probability);  // inside the grown grid: cannot fail
      } else if (world.RoomAt(p) >= 0) {
        (void)grid->SetProbability({x, y}, grid_options.min_probability);
      }
    }
  }
  return mapping::Costmap::Build(*grid, options.costmap);
}

std::optional<OracleView> ViewFrom(const sim::World& world, int target, const onboard::app::CameraConfig& cameras,
                                   const mapping::Costmap& costmap, const OracleOptions& options, sim::Vec2 p) {
  if (target < 0 || target >= static_cast<int>(world.objects().size()) || !ValidateOracleOptions(options).ok()) {
    return std::nullopt;
  }
  const sim::Object& object = world.objects()[static_cast<size_t>(target)];
  const Vec3 center{object.X_map_object.p.x, object.X_map_object.p.y, object.z_m + 0.5 * object.size_m[2]};
  const onboard::app::PanTiltConfig& unit = cameras.pan_tilt;
  const sim::Vec2 mount{unit.center_m[0], unit.center_m[1]};
  if (std::hypot(p.x - center[0], p.y - center[1]) > options.camera.max_range_m + std::hypot(mount.x, mount.y)) {
    return std::nullopt;
  }
  if (!costmap.Traversable(costmap.CellAt({p.x, p.y}))) return std::nullopt;
  const sim::HeightBand body{0.0, options.body_height_m};
  if (world.obstacles().DistanceToNearest(p, body, options.view_clearance_m) < options.view_clearance_m) {
    return std::nullopt;
  }
  // Turn so the camera (pan `pan`, on its mount) faces the target's centre.
  const double pan = std::clamp(0.0, unit.pan_min_rad, unit.pan_max_rad);
  double yaw = std::atan2(center[1] - p.y, center[0] - p.x) - unit.yaw_offset_rad - pan;
  for (int it = 0; it < 4; ++it) {
    const sim::Vec2 cam = p + sim::Rotate(mount, yaw);
    yaw = std::atan2(center[1] - cam.y, center[0] - cam.x) - unit.yaw_offset_rad - pan;
  }
  const sim::Vec2 cam = p + sim::Rotate(mount, yaw);
  const Vec3 camera{cam.x, cam.y, unit.center_m[2]};
  const double horizontal = std::hypot(center[0] - cam.x, center[1] - cam.y);
  const double tilt = std::clamp(std::atan2(center[2] - camera[2], horizontal), unit.tilt_min_rad, unit.tilt_max_rad);
  offboard::views::View v;
  v.x_m = camera[0];
  v.y_m = camera[1];
  v.z_m = camera[2];
  v.yaw_rad = sim::WrapAngle(yaw + unit.yaw_offset_rad + pan);
  v.tilt_rad = tilt;
  const offboard::views::ViewFrustum frustum(v, options.camera);
  if (!frustum.Contains(center[0], center[1], center[2])) return std::nullopt;
  const double f_px = 0.5 * cameras.rgb.width_px / std::tan(0.5 * cameras.rgb.horizontal_fov_rad);
  const double cos_max = std::cos(options.max_face_angle_rad);
  std::optional<OracleView> best;
  for (const Face& face : FacesOf(object)) {
    const Vec3 ray = Sub(face.center, camera);
    const double dist = Norm3(ray);
    const double cos_angle = -Dot3(face.normal, ray) / dist;
    if (!(cos_angle >= cos_max)) continue;
    const double area_px2 = f_px * f_px * face.a_m * face.b_m * cos_angle / (dist * dist);
    const double edge_px = f_px * std::min(face.a_m, face.b_m) * cos_angle / dist;
    if (area_px2 < options.min_face_area_px2 || edge_px < options.min_face_edge_px) continue;
    if (best && area_px2 <= best->face_area_px2) continue;
    if (!frustum.Contains(face.center[0], face.center[1], face.center[2])) continue;
    const Vec3 outside{face.center[0] + kFaceOffsetM * face.normal[0], face.center[1] + kFaceOffsetM * face.normal[1],
                       face.center[2] + kFaceOffsetM * face.normal[2]};
    if (SightBlocked(world.obstacles(), camera, outside)) continue;
    OracleView view;
    view.X_world_base = {p, sim::WrapAngle(yaw)};
    view.pan_rad = pan;
    view.tilt_rad = tilt;
    view.p_world_camera = camera;
    view.range_m = Norm3(Sub(center, camera));
    view.face = face.face;
    view.face_angle_rad = std::acos(std::clamp(cos_angle, -1.0, 1.0));
    view.face_area_px2 = area_px2;
    best = view;
  }
  return best;
}

std::vector<OracleView> ViewsOfTarget(const sim::World& world, int target, const onboard::app::CameraConfig& cameras,
                                      const mapping::Costmap& costmap, const OracleOptions& options) {
  std::vector<OracleView> views;
  if (target < 0 || target >= static_cast<int>(world.objects().size()) || !ValidateOracleOptions(options).ok()) {
    return views;
  }
  const sim::Vec2 center = world.objects()[static_cast<size_t>(target)].X_map_object.p;
  const onboard::app::PanTiltConfig& unit = cameras.pan_tilt;
  const double reach = options.camera.max_range_m + std::hypot(unit.center_m[0], unit.center_m[1]);
  const int steps = static_cast<int>(std::floor(reach / options.candidate_spacing_m));
  for (int iy = -steps; iy <= steps; ++iy) {
    for (int ix = -steps; ix <= steps; ++ix) {
      const sim::Vec2 p{center.x + ix * options.candidate_spacing_m, center.y + iy * options.candidate_spacing_m};
      if (std::optional<OracleView> v = ViewFrom(world, target, cameras, costmap, options, p)) views.push_back(*v);
    }
  }
  return views;
}

absl::StatusOr<OraclePlan> PlanNearestView(const mapping::Costmap& costmap, const std::vector<OracleView>& views,
                                           const sim::Pose2& from, const std::vector<sim::Vec2>& tried,
                                           const OracleOptions& options) {
  if (absl::Status s = ValidateOracleOptions(options); !s.ok()) return s;
  mapping::PlannerOptions po;
  po.max_speed_mps = options.drive_speed_mps;
  po.max_turn_rate_radps = options.turn_rate_radps;
  absl::StatusOr<mapping::TravelCostMap> reach =
      mapping::TravelCostMap::Compute(costmap, {from.p.x, from.p.y}, from.yaw_rad, po);
  if (!reach.ok()) return reach.status();
  std::vector<std::pair<double, size_t>> candidates;
  for (size_t i = 0; i < views.size(); ++i) {
    const sim::Vec2 p = views[i].X_world_base.p;
    const bool near_tried = std::any_of(tried.begin(), tried.end(), [&](const sim::Vec2& t) {
      return std::hypot(t.x - p.x, t.y - p.y) < options.retry_separation_m;
    });
    if (near_tried) continue;
    const double cost = reach->CostS(mapping::Vec2{p.x, p.y});
    if (std::isfinite(cost)) candidates.push_back({cost, i});
  }
  if (candidates.empty()) {
    return absl::NotFoundError(absl::StrCat("none of the ", views.size(), " views of the target",
                                            tried.empty() ? "" : " not tried yet", " is reachable from ",
                                            mapping::ToString(mapping::Pose2{{from.p.x, from.p.y}, from.yaw_rad})));
  }
  std::sort(candidates.begin(), candidates.end());
  std::optional<OraclePlan> best;
  for (size_t k = 0; k < candidates.size() && k < kPathsMeasured; ++k) {
    const OracleView& v = views[candidates[k].second];
    absl::StatusOr<mapping::Path> path = reach->PathTo({v.X_world_base.p.x, v.X_world_base.p.y});
    if (!path.ok()) continue;
    if (!best || path->length_m < best->path.length_m) best = OraclePlan{v, *std::move(path), 0};
  }
  if (!best) return absl::NotFoundError("no path to the reachable views could be built");
  best->reachable_views = static_cast<int>(candidates.size());
  return *std::move(best);
}

OracleOutcome RunOracle(const OracleTask& task, BenchRobot* robot, const OracleOptions& options,
                        const SimSearchEnvironment::Observer& observer, TrialProfile* profile) {
  OracleOutcome out;
  const Driver* driving = nullptr;
  auto finish = [&](const char* outcome, std::string reason) {
    out.outcome = outcome;
    out.reason = std::move(reason);
    if (driving != nullptr) out.estimated_trajectory_m = driving->estimated_trajectory_m();
    if (profile != nullptr) {
      profile->executive_s += out.planning_wall_s;
      profile->executive_cpu_s += out.planning_cpu_s;
    }
    return out;
  };
  if (task.world == nullptr || robot == nullptr || task.target < 0 ||
      task.target >= static_cast<int>(task.world->objects().size())) {
    return finish("FAILED", "the oracle needs the world, the target's index in it and a robot");
  }
  if (absl::Status s = ValidateOracleOptions(options); !s.ok()) return finish("FAILED", std::string(s.message()));
  Driver driver(robot, task, options, observer);
  driving = &driver;

  absl::StatusOr<mapping::Costmap> costmap = absl::UnknownError("not built");
  std::vector<OracleView> views;
  {
    PlanningSpan span(&out.planning_wall_s, &out.planning_cpu_s);
    costmap = GroundTruthCostmap(*task.world, options);
    if (costmap.ok()) views = ViewsOfTarget(*task.world, task.target, task.cameras, *costmap, options);
  }
  if (!costmap.ok()) return finish("FAILED", absl::StrCat("ground-truth costmap: ", costmap.status().message()));
  out.candidate_views = static_cast<int>(views.size());
  if (views.empty()) {
    return finish("FAILED", absl::StrFormat("no robot pose within %.1f m of the target with %.2f m clearance lets the "
                                            "camera see one of its faces",
                                            options.camera.max_range_m, options.view_clearance_m));
  }

  std::vector<sim::Vec2> tried;
  std::string last_miss;
  for (int k = 1; k <= options.max_views; ++k) {
    if (driver.Ended()) return finish("TIMED_OUT", "the time limit passed");
    absl::StatusOr<OraclePlan> plan = absl::UnknownError("not planned");
    {
      PlanningSpan span(&out.planning_wall_s, &out.planning_cpu_s);
      std::vector<OracleView> candidates = views;
      if (std::optional<OracleView> here =
              ViewFrom(*task.world, task.target, task.cameras, *costmap, options, robot->X_world_base().p)) {
        candidates.push_back(*here);  // it may see the target already
      }
      plan = PlanNearestView(*costmap, candidates, robot->X_world_base(), tried, options);
    }
    if (!plan.ok()) {
      if (k == 1) {
        return finish("FAILED", absl::StrCat("no collision-free path to any of the ", views.size(),
                                             " views of the target: ", plan.status().message()));
      }
      return finish("FAILED", absl::StrCat("after ", k - 1, " views without a confirmed detection (", last_miss,
                                           ") no further view: ", plan.status().message()));
    }
    ++out.decisions;
    if (k == 1) out.first_path_m = plan->path.length_m;
    const OracleView& view = plan->view;
    driver.Note(absl::StrFormat("view %d at (%.2f, %.2f): the %s face at %.2f m, %.0f deg off its normal; "
                                "path %.2f m (%d reachable views)",
                                k, view.X_world_base.p.x, view.X_world_base.p.y, ObjectFaceName(view.face),
                                view.range_m, view.face_angle_rad * 180 / M_PI, plan->path.length_m,
                                plan->reachable_views));
    std::string why;
    // Already there (the robot's own position, or within the goal tolerance):
    // PROCESSVIEW's own approach and turn do the rest.
    const bool here = plan->path.length_m <= options.goal_tolerance_m;
    const Drive drive = here ? Drive::kReached : driver.Follow(plan->path.waypoints, 3 * plan->path.time_s + 20.0, &why);
    if (drive == Drive::kEnded) return finish("TIMED_OUT", "the time limit passed on the way to a view");
    tried.push_back(view.X_world_base.p);
    if (drive == Drive::kFailed) {
      last_miss = absl::StrCat("view ", k, ": ", why);
      driver.Note(last_miss);
      continue;
    }
    avs::v1::CommandResult result;
    const Drive processed = driver.ProcessView(view, static_cast<uint64_t>(k), &result, &why);
    ++out.views;
    if (processed == Drive::kEnded) return finish("TIMED_OUT", "the time limit passed at a view");
    if (processed == Drive::kFailed) {
      last_miss = absl::StrCat("view ", k, ": ", why);
      driver.Note(last_miss);
      continue;
    }
    for (const avs::v1::Detection& d : result.detections()) {
      if (d.label() != task.label || d.confidence() < options.detection_min_confidence) continue;
      out.found = d;
      avs::v1::SearchEvent e;
      *e.mutable_detection() = d;
      driver.Emit(std::move(e));
      return finish("FOUND", absl::StrFormat("the detector confirmed the %s at view %d (the %s face at %.2f m); the "
                                             "path to the first view was %.2f m",
                                             task.label, k, ObjectFaceName(view.face), view.range_m, out.first_path_m));
    }
    last_miss = absl::StrCat("view ", k, ": no ", task.label, " detected");
    driver.Note(last_miss);
  }
  return finish("FAILED", absl::StrCat("the detector did not confirm the ", task.label, " at ", out.views, " of ",
                                       out.decisions, " views chosen (", last_miss, ")"));
}

}  // namespace avs::bench
