#include "offboard/world_model/world_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "offboard/world_model/map_export.h"
#include "onboard/common/proto_checks.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::world_model {
namespace {

double Seconds(const google::protobuf::Timestamp& t) { return static_cast<double>(t.seconds()) + t.nanos() * 1e-9; }

google::protobuf::Timestamp Stamp(double s) {
  google::protobuf::Timestamp t;
  t.set_seconds(static_cast<int64_t>(std::floor(s)));
  t.set_nanos(static_cast<int32_t>((s - std::floor(s)) * 1e9));
  return t;
}

avs::v1::Pose2D ToProto(mapping::Vec2 p, double yaw = 0) {
  avs::v1::Pose2D out;
  out.set_x(p.x);
  out.set_y(p.y);
  out.set_yaw(yaw);
  return out;
}

absl::Status ValidateOptions(const WorldModelOptions& options) {
  if (!(options.place_map_period_s > 0) || !(options.correction_period_s > 0) ||
      !(options.place_map_max_period_s >= options.place_map_period_s) || !(options.correction_min_change_m >= 0) ||
      !(options.place_map_still_m >= 0) || !(options.place_map_still_rad >= 0) ||
      !(options.place_map_settle_s >= 0)) {
    return absl::InvalidArgumentError(
        "world model options: periods must be > 0 (place_map_max_period_s >= place_map_period_s) and the minimum "
        "changes >= 0");
  }
  if (!std::isfinite(options.obstacle_min_height_m) || !std::isfinite(options.obstacle_max_height_m)) {
    return absl::InvalidArgumentError("world model options: obstacle_min_height_m and obstacle_max_height_m must be finite");
  }
  if (!std::isfinite(options.room_z_min_m) || !std::isfinite(options.room_z_max_m) ||
      options.room_z_max_m <= options.room_z_min_m) {
    return absl::InvalidArgumentError("world model options: need finite room_z_min_m < room_z_max_m");
  }
  return ValidateRoomRegionOptions(options.room_regions);
}

// Everything of the place map that RoomRegions::Compute reads, as numbers in a fixed
// order: equal vectors mean equal inputs (ids and positions of rooms and places, door
// geometry and p(d), placeholders' frontiers).
std::vector<double> RegionInputs(const place_map::PlaceMap& places) {
  std::vector<double> v;
  for (const place_map::Room& room : places.rooms()) {
    v.push_back(static_cast<double>(room.id));
    v.push_back(static_cast<double>(room.place_ids.size()));
    for (int64_t id : room.place_ids) v.push_back(static_cast<double>(id));
  }
  v.push_back(-1);
  for (const place_map::Place& p : places.places()) {
    v.insert(v.end(), {static_cast<double>(p.id), p.position.x, p.position.y});
  }
  v.push_back(-2);
  for (const place_map::Door& d : places.doors()) {
    v.insert(v.end(), {d.center.x, d.center.y, d.width_m, d.crossing_yaw_rad, d.probability});
  }
  v.push_back(-3);
  for (const place_map::Placeholder& h : places.placeholders()) {
    v.insert(v.end(), {h.frontier_centroid.x, h.frontier_centroid.y});
  }
  return v;
}

}  // namespace

absl::Status ValidateKnownMapStart(const KnownMapStart& start) {
  if (!mapping::IsFinite(start.X_map_base)) return absl::InvalidArgumentError("known map start: X_map_base not finite");
  if (!(start.search_radius_m >= 0 && start.search_radius_m <= 5)) {
    return absl::InvalidArgumentError(
        absl::StrCat("known map start: search_radius_m must be in [0, 5], got ", start.search_radius_m));
  }
  if (!(start.search_yaw_rad >= 0 && start.search_yaw_rad <= std::numbers::pi)) {
    return absl::InvalidArgumentError(
        absl::StrCat("known map start: search_yaw_rad must be in [0, pi], got ", start.search_yaw_rad));
  }
  if (start.max_attempts < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("known map start: max_attempts must be >= 1, got ", start.max_attempts));
  }
  return absl::OkStatus();
}

WorldModel::WorldModel(const WorldModelOptions& options, mapping::Mapper mapper, place_map::PlaceMap places,
                       semantics::ChainGraphModel semantics, DepthMap depth,
                       std::optional<PlaceEvidenceTracker> evidence)
    : options_(options),
      mapper_(std::move(mapper)),
      places_(std::move(places)),
      semantics_(std::move(semantics)),
      depth_(std::move(depth)),
      evidence_(std::move(evidence)) {}

absl::StatusOr<WorldModel> WorldModel::Create(const WorldModelOptions& options, knowledge::Knowledge knowledge,
                                              std::optional<place_properties::PlaceClassifiers> classifiers) {
  AVS_RETURN_IF_ERROR(ValidateOptions(options));
  AVS_ASSIGN_OR_RETURN(DepthMap depth, DepthMap::Create(options.depth));
  AVS_ASSIGN_OR_RETURN(mapping::Mapper mapper, mapping::Mapper::Create(options.mapper));
  AVS_ASSIGN_OR_RETURN(place_map::PlaceMap places, place_map::PlaceMap::Create(options.place_map));
  std::optional<PlaceEvidenceTracker> evidence;
  if (classifiers) evidence.emplace(std::move(*classifiers), knowledge, options.evidence);
  AVS_ASSIGN_OR_RETURN(semantics::ChainGraphModel model, semantics::ChainGraphModel::Create(std::move(knowledge)));
  return WorldModel(options, std::move(mapper), std::move(places), std::move(model), std::move(depth),
                    std::move(evidence));
}

KnownMapOptions WorldModel::KnownMapOptionsFor(const WorldModelOptions& options) {
  return {options.mapper.grid, options.place_map, options.depth.octree};
}

absl::StatusOr<WorldModel> WorldModel::CreateWithKnownMap(const WorldModelOptions& options,
                                                          knowledge::Knowledge knowledge,
                                                          std::optional<place_properties::PlaceClassifiers> classifiers,
                                                          const std::string& dir, const KnownMapStart& start) {
  AVS_RETURN_IF_ERROR(ValidateKnownMapStart(start));
  AVS_ASSIGN_OR_RETURN(KnownMap map, LoadKnownMap(dir, KnownMapOptionsFor(options)));
  return CreateWithKnownMap(options, std::move(knowledge), std::move(classifiers), std::move(map), start);
}

absl::StatusOr<WorldModel> WorldModel::CreateWithKnownMap(const WorldModelOptions& options,
                                                          knowledge::Knowledge knowledge,
                                                          std::optional<place_properties::PlaceClassifiers> classifiers,
                                                          KnownMap map, const KnownMapStart& start) {
  AVS_RETURN_IF_ERROR(ValidateOptions(options));
  AVS_RETURN_IF_ERROR(ValidateKnownMapStart(start));
  AVS_ASSIGN_OR_RETURN(DepthMap depth, DepthMap::Create(options.depth, std::move(map.octree)));
  // map→odom as if odom were at the start; the first odometry message says where it is.
  mapping::MapperOptions mapper_options = options.mapper;
  mapper_options.initial_X_map_odom = start.X_map_base;
  AVS_ASSIGN_OR_RETURN(mapping::Mapper mapper, mapping::Mapper::Create(mapper_options, std::move(map.grid)));
  // Regrouped with these options, whatever the map was loaded with.
  absl::StatusOr<place_map::PlaceMap> places =
      map.places ? place_map::PlaceMap::Restore(options.place_map, map.places->places(), map.places->paths(),
                                                map.places->doors(), map.places->dead_ends(), map.places->rooms())
                 : place_map::PlaceMap::Create(options.place_map);
  if (!places.ok()) return places.status();
  std::optional<PlaceEvidenceTracker> evidence;
  if (classifiers) evidence.emplace(std::move(*classifiers), knowledge, options.evidence);
  AVS_ASSIGN_OR_RETURN(semantics::ChainGraphModel model, semantics::ChainGraphModel::Create(std::move(knowledge)));
  WorldModel out(options, std::move(mapper), std::move(*places), std::move(model), std::move(depth),
                 std::move(evidence));
  out.known_start_ = start;
  out.stats_.start_localisation = StartLocalisation::kPending;
  // The map's rooms with their prior beliefs, before any telemetry.
  out.RefreshRegions(nullptr);
  out.RefreshBeliefs(0.0);
  return out;
}

absl::Status WorldModel::SaveKnownMap(const std::string& dir) const {
  if (!last_scan_s_) return absl::FailedPreconditionError("no laser scan mapped yet: no map to save");
  KnownMapContents contents;
  contents.grid = &mapper_.grid();
  contents.places = &places_;
  contents.octree = depth_.tree();
  contents.stamp_s = last_scan_s_;
  contents.X_map_base = mapper_.LatestX_map_base();
  return world_model::SaveKnownMap(dir, contents);
}

void WorldModel::RecordPath(const mapping::Pose2& X_map_base) {
  if (!robot_path_.empty()) {
    const mapping::Pose2& last = robot_path_.back();
    const double moved = std::hypot(X_map_base.p.x - last.p.x, X_map_base.p.y - last.p.y);
    const double turned = std::abs(std::remainder(X_map_base.yaw_rad - last.yaw_rad, 2 * M_PI));
    if (moved < kPathStepM && turned < kPathTurnRad) return;
  }
  robot_path_.push_back(X_map_base);
  if (robot_path_.size() > kPathMaxPoses) {
    // Every other pose of the older half: the shape stays, the recent part stays dense.
    std::vector<mapping::Pose2> thinned;
    thinned.reserve(kPathMaxPoses);
    const size_t half = robot_path_.size() / 2;
    for (size_t i = 0; i < half; i += 2) thinned.push_back(robot_path_[i]);
    thinned.insert(thinned.end(), robot_path_.begin() + static_cast<std::ptrdiff_t>(half), robot_path_.end());
    robot_path_ = std::move(thinned);
  }
}

absl::Status WorldModel::AddOdometry(const mapping::OdometrySample& sample) {
  if (known_start_ && !start_odometry_seen_) {
    // The start pose is the robot's pose now: map→odom follows from this odometry.
    AVS_RETURN_IF_ERROR(RestartMapper(known_start_->X_map_base * sample.X_odom_base.Inverse()));
    start_odometry_seen_ = true;
  }
  AVS_RETURN_IF_ERROR(mapper_.AddOdometry(sample));
  if (known_start_) {
    start_odometry_.push_back(sample);
    while (start_odometry_.size() > 2 &&
           start_odometry_.front().stamp_s < sample.stamp_s - mapper_.options().odometry_history_s) {
      start_odometry_.pop_front();
    }
  }
  return absl::OkStatus();
}

absl::Status WorldModel::RestartMapper(const mapping::Pose2& X_map_odom) {
  mapping::MapperOptions options = mapper_.options();
  options.initial_X_map_odom = X_map_odom;
  AVS_ASSIGN_OR_RETURN(mapping::Mapper mapper, mapping::Mapper::Create(options, mapper_.grid()));
  for (const mapping::OdometrySample& sample : start_odometry_) AVS_RETURN_IF_ERROR(mapper.AddOdometry(sample));
  mapper_ = std::move(mapper);
  return absl::OkStatus();
}

void WorldModel::LocaliseStart(const mapping::LaserScanSample& scan) {
  if (start_odometry_.empty() || !mapping::ValidateScan(scan).ok()) return;  // AddScan reports it
  // Odometry at the scan's stamp, interpolated like the mapper's.
  mapping::Pose2 X_odom_base = start_odometry_.back().X_odom_base;
  if (scan.stamp_s < start_odometry_.back().stamp_s) {
    auto after = std::upper_bound(start_odometry_.begin(), start_odometry_.end(), scan.stamp_s,
                                  [](double t, const mapping::OdometrySample& o) { return t < o.stamp_s; });
    if (after == start_odometry_.begin()) {
      X_odom_base = after->X_odom_base;
    } else {
      const mapping::OdometrySample& a = *std::prev(after);
      X_odom_base = mapping::Interpolate(a.X_odom_base, after->X_odom_base,
                                         (scan.stamp_s - a.stamp_s) / (after->stamp_s - a.stamp_s));
    }
  }
  const mapping::Pose2 predicted = mapper_.map_to_odom().X_map_odom * X_odom_base;
  const mapping::MapperOptions& mo = mapper_.options();
  const std::vector<mapping::Vec2> points = mapping::ScanToPoints(scan, mo.no_return_clear_m).hits_base;
  // The prior as the mapper weighs it (mapper.h): information in units of one point's squared residual.
  auto information = [&](double stddev_m, double stddev_rad) {
    const double var_r = mo.match_residual_stddev_m * mo.match_residual_stddev_m;
    const double wm = var_r / (stddev_m * stddev_m), wr = var_r / (stddev_rad * stddev_rad);
    return mapping::Matrix3{wm, 0, 0, 0, wm, 0, 0, 0, wr};
  };
  const KnownMapStart start = *known_start_;
  auto settle = [&](StartLocalisation how, const mapping::Pose2& X_map_base) {
    stats_.start_localisation = how;
    const mapping::Pose2 d = predicted.Inverse() * X_map_base;
    stats_.start_correction_m = mapping::Norm(d.p);
    stats_.start_correction_rad = std::abs(mapping::WrapAngle(d.yaw_rad));
    known_start_.reset();
    start_odometry_.clear();
  };
  const mapping::OccupancyGrid& grid = mapper_.grid();
  // The mapper's own window first: a wide search could trade a right start for an alias
  // (along a corridor). A match well inside that window is taken; one near its edge
  // suggests the start is beyond it, and the wide search decides, taken if it scores
  // at least as well.
  std::optional<mapping::MatchResult> near;
  absl::StatusOr<mapping::ScanMatcher> narrow = mapping::ScanMatcher::Create(mo.matcher);
  if (narrow.ok()) {
    mapping::MatchResult m = narrow->Match(
        grid, predicted, information(std::max(mo.initial_stddev_m, 0.01), std::max(mo.initial_stddev_rad, 0.01)),
        points);
    if (m.outcome == mapping::MatchOutcome::kMatched) near = m;
  }
  auto accept = [&](StartLocalisation how, const mapping::MatchResult& m) {
    if (absl::Status s = RestartMapper(m.X_map_base * X_odom_base.Inverse()); !s.ok()) {
      stats_.last_error = std::string(s.message());
      return false;
    }
    settle(how, m.X_map_base);
    return true;
  };
  if (near) {
    const mapping::Pose2 d = predicted.Inverse() * near->X_map_base;
    if (std::max(std::abs(d.p.x), std::abs(d.p.y)) < 0.5 * mo.matcher.linear_window_m &&
        std::abs(mapping::WrapAngle(d.yaw_rad)) < 0.5 * mo.matcher.angular_window_rad &&
        accept(StartLocalisation::kMapperWindow, *near)) {
      return;
    }
  }
  if (start.search_radius_m > 0 || start.search_yaw_rad > 0) {
    mapping::ScanMatcherOptions wide = mo.matcher;
    wide.linear_window_m = std::max(wide.linear_window_m, start.search_radius_m);
    wide.angular_window_rad = std::max(wide.angular_window_rad, start.search_yaw_rad);
    // Pyramid levels to span the window, so branch and bound prunes it quickly.
    const double cells = std::max(2.0 * wide.linear_window_m / grid.resolution_m(), 1.0);
    wide.branch_depth = std::clamp(static_cast<int>(std::ceil(std::log2(cells))), wide.branch_depth, 8);
    absl::StatusOr<mapping::ScanMatcher> matcher = mapping::ScanMatcher::Create(wide);
    if (matcher.ok()) {
      const mapping::MatchResult m = matcher->Match(
          grid, predicted, information(std::max(start.search_radius_m, 0.05), std::max(start.search_yaw_rad, 0.02)),
          points);
      if (m.outcome == mapping::MatchOutcome::kMatched && (!near || m.score >= near->score) &&
          accept(StartLocalisation::kWideSearch, m)) {
        return;
      }
    }
  }
  if (near && accept(StartLocalisation::kMapperWindow, *near)) return;
  if (++start_attempts_ < start.max_attempts) return;
  stats_.last_error = absl::StrCat("known map: none of the first ", start.max_attempts,
                                   " scans matched the map near the given start; keeping it");
  stats_.start_localisation = StartLocalisation::kFailed;
  known_start_.reset();
  start_odometry_.clear();
}

absl::StatusOr<std::optional<avs::v1::Transform2D>> WorldModel::Add(const avs::v1::Telemetry& telemetry) {
  auto reject = [&](absl::Status s) {
    ++stats_.rejected;
    stats_.last_error = std::string(s.message());
    return s;
  };
  if (!common::AllFinite(telemetry)) return reject(absl::InvalidArgumentError("non-finite telemetry"));
  if (telemetry.has_odometry()) {
    const auto& o = telemetry.odometry();
    mapping::OdometrySample sample;
    sample.stamp_s = Seconds(o.header().stamp());
    sample.X_odom_base = {{o.pose().x(), o.pose().y()}, o.pose().yaw()};
    if (absl::Status s = AddOdometry(sample); !s.ok()) return reject(s);
    ++stats_.odometry;
    RecordPath(mapper_.map_to_odom().X_map_odom * sample.X_odom_base);
    return std::optional<avs::v1::Transform2D>();
  }
  if (telemetry.has_depth_points()) {
    absl::StatusOr<DepthFrameOutcome> outcome =
        depth_.Add(telemetry.depth_points(), mapper_.map_to_odom().X_map_odom);
    if (!outcome.ok()) return reject(outcome.status());
    ++stats_.depth_frames;
    if (*outcome == DepthFrameOutcome::kIntegrated) ++stats_.depth_frames_integrated;
    return std::optional<avs::v1::Transform2D>();
  }
  if (telemetry.has_appearance()) {
    absl::StatusOr<place_properties::AppearanceDescriptor> d =
        place_properties::DescriptorFromProto(telemetry.appearance());
    if (!d.ok()) return reject(d.status());
    std::optional<mapping::Pose2> robot = mapper_.LatestX_map_base();
    const place_map::Place* place = robot ? PlaceNear(robot->p) : nullptr;
    if (evidence_ && place != nullptr) evidence_->AddDescriptor(place->id, place->position, robot->p, *d);
    return std::optional<avs::v1::Transform2D>();
  }
  if (telemetry.has_detection()) {
    if (absl::Status s = AddDetection(telemetry.detection()); !s.ok()) return reject(s);
    return std::optional<avs::v1::Transform2D>();
  }
  if (!telemetry.has_laser_scan()) return std::optional<avs::v1::Transform2D>();  // not for the map
  const auto& l = telemetry.laser_scan();
  mapping::LaserScanSample scan;
  scan.stamp_s = Seconds(l.header().stamp());
  scan.X_base_laser = {{l.sensor_pose().x(), l.sensor_pose().y()}, l.sensor_pose().yaw()};
  scan.angle_min_rad = l.angle_min();
  scan.angle_max_rad = l.angle_max();
  scan.angle_increment_rad = l.angle_increment();
  scan.range_min_m = l.range_min();
  scan.range_max_m = l.range_max();
  scan.ranges_m.assign(l.ranges().begin(), l.ranges().end());
  if (known_start_ && start_odometry_seen_) LocaliseStart(scan);
  absl::StatusOr<mapping::ScanUpdate> update = mapper_.AddScan(scan);
  if (!update.ok()) return reject(update.status());
  ++stats_.scans;
  last_scan_s_ = scan.stamp_s;
  if (update->match.outcome == mapping::MatchOutcome::kMatched) ++stats_.scans_matched;
  if (evidence_) {
    if (const place_map::Place* place = PlaceNear(update->X_map_base.p)) {
      evidence_->AddScan(place->id, place->position, update->X_map_base, scan);
    }
  }
  if (scan.stamp_s - last_refresh_s_ >= options_.place_map_period_s) {
    if (absl::Status s = Refresh(scan.stamp_s); !s.ok()) stats_.last_error = std::string(s.message());
  }
  // The correction, when it changed enough and one is due.
  const mapping::Pose2& X = update->map_to_odom.X_map_odom;
  const double change = std::hypot(X.p.x - last_sent_.p.x, X.p.y - last_sent_.p.y) +
                        std::abs(mapping::WrapAngle(X.yaw_rad - last_sent_.yaw_rad));
  if (scan.stamp_s - last_correction_s_ >= options_.correction_period_s &&
      (!sent_any_ || change >= options_.correction_min_change_m)) {
    last_correction_s_ = scan.stamp_s;
    last_sent_ = X;
    sent_any_ = true;
    avs::v1::Transform2D t;
    *t.mutable_header()->mutable_stamp() = Stamp(scan.stamp_s);
    t.mutable_header()->set_frame_id("map");
    t.set_child_frame_id("odom");
    *t.mutable_pose() = ToProto(X.p, X.yaw_rad);
    return std::optional<avs::v1::Transform2D>(t);
  }
  return std::optional<avs::v1::Transform2D>();
}

absl::Status WorldModel::Refresh(double stamp_s) {
  last_refresh_s_ = stamp_s;
  std::optional<mapping::Pose2> robot = mapper_.LatestX_map_base();
  if (!robot) return absl::FailedPreconditionError("no robot pose yet");
  const double moved = std::hypot(robot->p.x - last_refresh_pose_.p.x, robot->p.y - last_refresh_pose_.p.y);
  const double turned = std::abs(mapping::WrapAngle(robot->yaw_rad - last_refresh_pose_.yaw_rad));
  last_refresh_pose_ = *robot;
  const bool first = last_geometry_s_ < -1e17;
  if (first || moved >= options_.place_map_still_m || turned >= options_.place_map_still_rad) still_since_s_ = stamp_s;
  const double settled_at = still_since_s_ + options_.place_map_settle_s;
  if (stamp_s < settled_at || last_geometry_s_ < settled_at ||
      stamp_s - last_geometry_s_ >= options_.place_map_max_period_s) {
    last_geometry_s_ = stamp_s;
    AVS_ASSIGN_OR_RETURN(mapping::Costmap costmap,
                         mapping::Costmap::Build(mapper_.grid(), options_.costmap,
                                                 last_costmap_ ? &*last_costmap_ : nullptr, ObstacleCells()));
    {
      absl::StatusOr<mapping::ReachableCells> reach =
          mapping::ReachableCells::Compute(costmap, robot->p, mapping::PlannerOptions{});
      AVS_RETURN_IF_ERROR(places_.Update(*robot, mapper_.grid(), costmap, reach.ok() ? &*reach : nullptr).status());
      RefreshRegions(&costmap);
    }
    last_costmap_ = std::move(costmap);
  }
  RefreshBeliefs(stamp_s);
  return absl::OkStatus();
}

const std::vector<mapping::CellIndex>& WorldModel::ObstacleCells() {
  static const std::vector<mapping::CellIndex> kNone;
  if (!options_.depth_obstacles) return kNone;
  return depth_.TrackedObstacleCells(mapper_.grid(), options_.obstacle_min_height_m, options_.obstacle_max_height_m);
}

void WorldModel::RefreshRegions(const mapping::Costmap* costmap) {
  ++stats_.place_map_updates;
  // The rooms' extents with the place map, so both describe the same rooms. They are a
  // function of the cell states and the place map only: when neither changed since they
  // were computed, they are kept (a robot taking views changes log-odds, rarely states).
  const mapping::OccupancyGrid& grid = mapper_.grid();
  std::vector<mapping::CellState> states =
      costmap != nullptr && costmap->grid_revision() == grid.revision() ? costmap->states() : grid.StateArray();
  std::vector<double> inputs = RegionInputs(places_);
  if (regions_revision_ > 0 && grid.bounds().min == regions_box_.min && grid.bounds().max == regions_box_.max &&
      states == regions_states_ && inputs == regions_places_) {
    ++stats_.room_regions_reused;
    return;
  }
  absl::StatusOr<RoomRegions> regions = RoomRegions::Compute(grid, places_, options_.room_regions, costmap);
  if (regions.ok()) {
    regions_ = std::move(*regions);
    ++regions_revision_;
    regions_states_ = std::move(states);
    regions_box_ = grid.bounds();
    regions_places_ = std::move(inputs);
    std::erase_if(room_trees_, [&](const auto& entry) { return regions_.Find(entry.first) == nullptr; });
  } else {
    stats_.last_error = std::string(regions.status().message());
    regions_states_.clear();
    regions_places_.clear();  // recomputed next time
  }
}

void WorldModel::RefreshBeliefs(double stamp_s) {
  // The semantic model over the place map: per place the classifiers' evidence, per room the
  // objects detected in it and β (eqs. 1-2), connectivity, placeholders.
  semantics::PlaceMapDescription description;
  std::map<int64_t, std::map<std::string, int>> counts;
  for (const auto& [label, points] : detected_) {
    for (const mapping::Vec2& p : points) {
      if (std::optional<int64_t> room = regions_.RoomAt(p)) ++counts[*room][label];
    }
  }
  for (const place_map::Room& room : places_.rooms()) {
    semantics::RoomDescription d{room.id, {}, {}};
    if (evidence_) {
      for (int64_t id : room.place_ids) {
        absl::StatusOr<std::optional<semantics::PlaceEvidence>> e = evidence_->Evidence(id);
        if (e.ok() && e->has_value()) d.places.push_back(**e);
        if (!e.ok()) stats_.last_error = std::string(e.status().message());
      }
    }
    std::map<std::string, semantics::ObjectObservation> objects;
    for (const auto& [label, n] : counts[room.id]) {
      if (semantics_.knowledge().FindObject(label) >= 0) objects[label] = {label, n, 0.0};
    }
    for (const auto& [key, beta] : searched_) {
      if (key.first != room.id) continue;
      objects[key.second].label = key.second;
      objects[key.second].searched_fraction = beta;
    }
    for (auto& [label, o] : objects) d.objects.push_back(o);
    description.rooms.push_back(std::move(d));
  }
  description.adjacency = places_.RoomAdjacency();
  for (const place_map::Placeholder& h : places_.placeholders()) {
    description.placeholders.push_back({h.id, h.room_id, h.door_probability, h.open_space_probability});
  }
  if (!description.rooms.empty()) {
    absl::StatusOr<semantics::UpdateReport> report = semantics_.Update(description);
    if (report.ok()) {
      beliefs_ = semantics_.beliefs();
    } else {
      stats_.last_error = std::string(report.status().message());
    }
  }
  Snapshot(stamp_s);
}

void WorldModel::Snapshot(double stamp_s) {
  avs::v1::PlaceMap m;
  *m.mutable_header()->mutable_stamp() = Stamp(stamp_s);
  m.mutable_header()->set_frame_id("map");
  m.set_revision(++stats_.refreshes);
  for (const place_map::Place& p : places_.places()) {
    auto* out = m.add_places();
    out->set_id(static_cast<uint64_t>(p.id));
    *out->mutable_pose() = ToProto(p.position);
    out->set_room_id(static_cast<uint64_t>(p.room_id));
    if (evidence_) {
      absl::StatusOr<std::optional<place_properties::PlacePropertyProbabilities>> props = evidence_->Properties(p.id);
      if (props.ok() && props->has_value()) place_properties::FillPlaceProperties(**props, out->mutable_properties());
    }
  }
  for (const place_map::PlacePath& p : places_.paths()) {
    auto* out = m.add_paths();
    out->set_from_place_id(static_cast<uint64_t>(p.a));
    out->set_to_place_id(static_cast<uint64_t>(p.b));
    out->set_length_m(p.length_m);
  }
  for (const place_map::Door& d : places_.doors()) {
    auto* out = m.add_doors();
    out->set_id(static_cast<uint64_t>(d.id));
    *out->mutable_pose() = ToProto(d.center, d.crossing_yaw_rad);
    out->set_width_m(d.width_m);
    out->set_probability(d.probability);
  }
  const semantics::SemanticBeliefs* b = beliefs_ ? &*beliefs_ : nullptr;
  auto categories = [&](const std::vector<double>& p, auto* field) {
    for (size_t c = 0; b != nullptr && c < p.size() && c < b->categories.size(); ++c) {
      auto* cp = field->Add();
      cp->set_category(b->categories[c]);
      cp->set_probability(p[c]);
    }
  };
  for (const place_map::Room& r : places_.rooms()) {
    auto* out = m.add_rooms();
    out->set_id(static_cast<uint64_t>(r.id));
    for (int64_t id : r.place_ids) out->add_place_ids(static_cast<uint64_t>(id));
    if (b == nullptr) continue;
    for (const semantics::RoomBelief& rb : b->rooms) {
      if (rb.room_id != r.id) continue;
      categories(rb.category, out->mutable_category());
      for (size_t o = 0; o < rb.unsearched_object.size() && o < b->target_labels.size(); ++o) {
        auto* ob = out->add_objects();
        ob->set_label(b->target_labels[o]);
        ob->set_probability(rb.unsearched_object[o]);
      }
    }
  }
  for (const place_map::Placeholder& h : places_.placeholders()) {
    auto* out = m.add_placeholders();
    out->set_id(static_cast<uint64_t>(h.id));
    *out->mutable_pose() = ToProto(h.position);
    out->set_place_id(static_cast<uint64_t>(h.place_id));
    out->set_open_space_probability(h.open_space_probability);
    out->set_door_probability(h.door_probability);
    out->set_width_m(h.frontier_width_m);
    if (b == nullptr) continue;
    for (const semantics::PlaceholderBelief& pb : b->placeholders) {
      if (pb.placeholder_id != h.id) continue;
      out->set_new_room_probability(pb.new_room);
      categories(pb.category, out->mutable_new_room_category());
      for (size_t o = 0; o < pb.object.size() && o < b->target_labels.size(); ++o) {
        auto* ob = out->add_objects();
        ob->set_label(b->target_labels[o]);
        ob->set_probability(pb.object[o]);
      }
    }
  }
  snapshot_ = std::move(m);
}

const place_map::Place* WorldModel::PlaceNear(mapping::Vec2 p) const {
  const place_map::Place* best = nullptr;
  double best_d = options_.evidence.max_distance_m;
  for (const place_map::Place& place : places_.places()) {
    const double d = std::hypot(place.position.x - p.x, place.position.y - p.y);
    if (d <= best_d) best_d = d, best = &place;
  }
  return best;
}

absl::Status WorldModel::AddDetection(const avs::v1::Detection& detection) {
  if (detection.label().empty()) return absl::InvalidArgumentError("detection without a label");
  const std::string& frame = detection.header().frame_id();
  mapping::Vec2 p{detection.position().x(), detection.position().y()};
  if (frame == "odom") {
    p = mapper_.map_to_odom().X_map_odom * p;
  } else if (frame != "map") {
    return absl::InvalidArgumentError(absl::StrCat("detection in frame '", frame, "' (want map or odom)"));
  }
  std::vector<mapping::Vec2>& seen = detected_[detection.label()];
  for (const mapping::Vec2& q : seen) {
    if (std::hypot(q.x - p.x, q.y - p.y) < options_.detection_merge_m) return absl::OkStatus();
  }
  seen.push_back(p);
  return absl::OkStatus();
}

int WorldModel::Detections(int64_t room_id, const std::string& label) const {
  auto it = detected_.find(label);
  if (it == detected_.end()) return 0;
  int n = 0;
  for (const mapping::Vec2& p : it->second) n += regions_.RoomAt(p) == std::optional<int64_t>(room_id) ? 1 : 0;
  return n;
}

absl::Status WorldModel::SetSearchedFraction(int64_t room_id, const std::string& label, double beta) {
  if (!(beta >= 0 && beta <= 1)) return absl::InvalidArgumentError(absl::StrCat("searched fraction ", beta));
  if (semantics_.knowledge().FindObject(label) < 0) {
    return absl::InvalidArgumentError(absl::StrCat("unknown label '", label, "'"));
  }
  searched_[{room_id, label}] = beta;
  return absl::OkStatus();
}

absl::Status WorldModel::MarkDeadEnd(int64_t placeholder_id) {
  for (const place_map::Placeholder& h : places_.placeholders()) {
    if (h.id == placeholder_id) return places_.AddDeadEnd(h.frontier_centroid);
  }
  return absl::NotFoundError(absl::StrCat("no placeholder ", placeholder_id, " in the place map"));
}

const octomap::OcTree* WorldModel::RoomOcTree(int64_t room_id) const {
  if (regions_.Find(room_id) == nullptr) return nullptr;
  CachedRoomTree& cached = room_trees_[room_id];
  if (cached.depth_revision != depth_.revision() || cached.regions_revision != regions_revision_) {
    cached.tree = depth_.CropRoom(regions_, room_id, options_.room_z_min_m, options_.room_z_max_m);
    cached.depth_revision = depth_.revision();
    cached.regions_revision = regions_revision_;
  }
  return cached.tree.get();
}

absl::StatusOr<views::RoomBounds> WorldModel::RoomBoundsOf(int64_t room_id) const {
  const RoomRegion* region = regions_.Find(room_id);
  if (region == nullptr) return absl::NotFoundError(absl::StrCat("no room ", room_id, " in the place map"));
  if (region->outline.size() < 3) {
    return absl::FailedPreconditionError(absl::StrCat("room ", room_id, " has no mapped free space yet"));
  }
  views::RoomBounds bounds;
  bounds.polygon.reserve(region->outline.size());
  for (const mapping::Vec2& v : region->outline) bounds.polygon.push_back({v.x, v.y});
  bounds.z_min_m = options_.room_z_min_m;
  bounds.z_max_m = options_.room_z_max_m;
  return bounds;
}

absl::StatusOr<avs::v1::OccupancyGrid> WorldModel::ExportOccupancyGrid() const {
  if (!last_scan_s_) return absl::FailedPreconditionError("no laser scan mapped yet");
  return OccupancyGridToProto(mapper_.grid(), Stamp(*last_scan_s_));
}

absl::StatusOr<avs::v1::GetOctoMapResponse> WorldModel::ExportOctoMap(int64_t room_id) const {
  const octomap::OcTree* tree = nullptr;
  if (room_id == 0) {
    tree = depth_.tree();
    if (tree == nullptr) return absl::FailedPreconditionError("no depth data yet");
  } else {
    if (regions_.Find(room_id) == nullptr) {
      return absl::NotFoundError(absl::StrCat("no room ", room_id, " in the place map"));
    }
    tree = RoomOcTree(room_id);
    if (tree == nullptr) return absl::FailedPreconditionError(absl::StrCat("no depth data in room ", room_id, " yet"));
  }
  avs::v1::GetOctoMapResponse out;
  *out.mutable_header()->mutable_stamp() = Stamp(depth_.last_stamp_s().value_or(0.0));
  out.mutable_header()->set_frame_id("map");
  out.set_room_id(static_cast<uint64_t>(room_id));
  out.set_resolution_m(tree->getResolution());
  AVS_ASSIGN_OR_RETURN(std::string binary, OcTreeToBinary(*tree));
  out.set_octomap_binary(std::move(binary));
  const OcTreeCellCounts counts = CountOcTreeCells(*tree);
  out.set_occupied_cells(counts.occupied);
  out.set_free_cells(counts.free);
  return out;
}

}  // namespace avs::offboard::world_model
