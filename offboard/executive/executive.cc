#include "offboard/executive/executive.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "offboard/mapping/path_planner.h"
#include "offboard/views/target_distribution.h"

namespace avs::offboard::executive {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

avs::v1::ActionType ActionTypeOf(planner::SearchActionType type) {
  switch (type) {
    case planner::SearchActionType::kMove:
      return avs::v1::ACTION_TYPE_MOVE;
    case planner::SearchActionType::kExplore:
      return avs::v1::ACTION_TYPE_EXPLORE;
    case planner::SearchActionType::kCalculateViews:
      return avs::v1::ACTION_TYPE_CALCULATE_VIEWS;
    case planner::SearchActionType::kSearchObject:
      return avs::v1::ACTION_TYPE_SEARCH_OBJECT;
  }
  return avs::v1::ACTION_TYPE_UNSPECIFIED;
}

uint64_t SubjectOf(const planner::SearchAction& a) {
  switch (a.type) {
    case planner::SearchActionType::kMove:
      return static_cast<uint64_t>(a.to_place);
    case planner::SearchActionType::kExplore:
      return static_cast<uint64_t>(a.placeholder_id);
    default:
      return static_cast<uint64_t>(a.room_id >= 0 ? a.room_id : a.placeholder_id);
  }
}

std::string ActionText(const planner::SearchAction& a) {
  switch (a.type) {
    case planner::SearchActionType::kMove:
      return absl::StrFormat("MOVE place %d -> place %d (%.0f s)", a.from_place, a.to_place, a.cost_s);
    case planner::SearchActionType::kExplore:
      return absl::StrFormat("EXPLORE placeholder %d (%.0f s)", a.placeholder_id, a.cost_s);
    case planner::SearchActionType::kCalculateViews:
      return a.in_new_room() ? absl::StrFormat("CALCULATEVIEWS in the new room behind placeholder %d (%.0f s)",
                                               a.placeholder_id, a.cost_s)
                             : absl::StrFormat("CALCULATEVIEWS room %d (%.0f s)", a.room_id, a.cost_s);
    case planner::SearchActionType::kSearchObject:
      return a.in_new_room()
                 ? absl::StrFormat("SEARCHOBJECT in the new room behind placeholder %d (%.0f s, p=%.2f)",
                                   a.placeholder_id, a.cost_s, a.success_probability)
                 : absl::StrFormat("SEARCHOBJECT room %d (%.0f s, p=%.2f)", a.room_id, a.cost_s,
                                   a.success_probability);
  }
  return "?";
}

const avs::v1::Room* FindRoom(const avs::v1::PlaceMap& map, int64_t id) {
  for (const auto& r : map.rooms()) {
    if (static_cast<int64_t>(r.id()) == id) return &r;
  }
  return nullptr;
}

const avs::v1::Place* FindPlace(const avs::v1::PlaceMap& map, int64_t id) {
  for (const auto& p : map.places()) {
    if (static_cast<int64_t>(p.id()) == id) return &p;
  }
  return nullptr;
}

const avs::v1::Placeholder* FindPlaceholder(const avs::v1::PlaceMap& map, int64_t id) {
  for (const auto& h : map.placeholders()) {
    if (static_cast<int64_t>(h.id()) == id) return &h;
  }
  return nullptr;
}

// The room the robot is in: that of its nearest place.
int64_t RobotRoom(const WorldSnapshot& snap) {
  const int64_t place = NearestPlace(snap.place_map, snap.robot_x_m, snap.robot_y_m);
  const avs::v1::Place* p = place >= 0 ? FindPlace(snap.place_map, place) : nullptr;
  return p != nullptr ? static_cast<int64_t>(p->room_id()) : -1;
}

// The nearest placeholder by straight-line distance, skipping `excluded`.
const avs::v1::Placeholder* NearestPlaceholder(const WorldSnapshot& snap, const std::vector<int64_t>& excluded,
                                               double* distance_m) {
  const avs::v1::Placeholder* next = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& h : snap.place_map.placeholders()) {
    if (std::count(excluded.begin(), excluded.end(), static_cast<int64_t>(h.id())) > 0) continue;
    const double d = std::hypot(h.pose().x() - snap.robot_x_m, h.pose().y() - snap.robot_y_m);
    if (d < best) best = d, next = &h;
  }
  *distance_m = best;
  return next;
}

// Known map: the nearest place (straight-line distance) of a room none of whose places the
// robot has stood at, skipping `abandoned` rooms; its room in `room_id`.
const avs::v1::Place* NearestUnvisitedRoomPlace(const WorldSnapshot& snap, const std::set<int64_t>& visited,
                                                const std::set<int64_t>& abandoned, int64_t* room_id,
                                                double* distance_m) {
  const avs::v1::Place* best = nullptr;
  *distance_m = std::numeric_limits<double>::infinity();
  for (const avs::v1::Room& r : snap.place_map.rooms()) {
    const int64_t id = static_cast<int64_t>(r.id());
    if (abandoned.count(id) > 0) continue;
    bool seen = false;
    for (uint64_t p : r.place_ids()) seen = seen || visited.count(static_cast<int64_t>(p)) > 0;
    if (seen) continue;
    for (uint64_t pid : r.place_ids()) {
      const avs::v1::Place* p = FindPlace(snap.place_map, static_cast<int64_t>(pid));
      if (p == nullptr) continue;
      const double d = std::hypot(p->pose().x() - snap.robot_x_m, p->pose().y() - snap.robot_y_m);
      if (d < *distance_m) *distance_m = d, best = p, *room_id = id;
    }
  }
  return best;
}

// The legs of `corners` (corners[0] is where the robot stands, left out) sampled at most
// `spacing_m` apart — wider if needed so that at most `max_points` come out — each corner
// kept, the last point the goal (ExecutiveOptions::path_waypoint_spacing_m says why).
std::vector<mapping::Vec2> SampledLegs(const std::vector<mapping::Vec2>& corners, double spacing_m, int max_points) {
  std::vector<mapping::Vec2> out;
  if (corners.size() < 2) return out;
  const size_t legs = corners.size() - 1;
  const size_t budget = std::max<size_t>(static_cast<size_t>(std::max(max_points, 1)), legs);
  double length = 0.0;
  for (size_t i = 0; i < legs; ++i) {
    length += std::hypot(corners[i + 1].x - corners[i].x, corners[i + 1].y - corners[i].y);
  }
  // Each leg of length l takes ceil(l / s) points <= l / s + 1: s >= length / (budget - legs)
  // keeps the total within the budget.
  double s = spacing_m > 0 ? spacing_m : length;
  if (budget > legs) s = std::max(s, length / static_cast<double>(budget - legs));
  for (size_t i = 0; i < legs; ++i) {
    const mapping::Vec2 a = corners[i], b = corners[i + 1];
    const double l = std::hypot(b.x - a.x, b.y - a.y);
    const int k = budget > legs ? std::max(1, static_cast<int>(std::ceil(l / s - 1e-9))) : 1;
    for (int j = 1; j <= k; ++j) {
      const double t = static_cast<double>(j) / k;
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    }
  }
  return out;
}

mapping::Pose2 PoseOf(const avs::v1::Pose2D& p) { return {{p.x(), p.y()}, p.yaw()}; }

// A detection placed in the map with correction `from` (pose of odom in map), placed with
// `to` instead: the same point in odom.
void Replace(avs::v1::Detection* d, const avs::v1::Pose2D& from, const avs::v1::Pose2D& to) {
  const mapping::Vec2 p =
      PoseOf(to) * (PoseOf(from).Inverse() * mapping::Vec2{d->position().x(), d->position().y()});
  d->mutable_position()->set_x(p.x);
  d->mutable_position()->set_y(p.y);
}

double Distance3(const avs::v1::Vector3& a, double x, double y, double z) {
  return std::hypot(std::hypot(a.x() - x, a.y() - y), a.z() - z);
}

// Whether the straight line from `a` to `b` keeps `clearance_m` from every obstacle the
// costmap holds: every cell along it (sampled at half the resolution) traversable and that far
// from the nearest occupied cell.
bool StraightLineClear(const mapping::Costmap& costmap, mapping::Vec2 a, mapping::Vec2 b, double clearance_m) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.5 * costmap.resolution_m()))));
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const mapping::CellIndex c = costmap.CellAt({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    if (!costmap.Traversable(c) || costmap.ClearanceM(c) < clearance_m) return false;
  }
  return true;
}

}  // namespace

avs::v1::Plan PlanToProto(const planner::SearchPlan& plan) {
  avs::v1::Plan out;
  out.set_cost_s(plan.cost_s);
  out.set_success_probability(plan.probability);
  out.set_objective_s(plan.objective);
  for (const planner::SearchAssumption& a : plan.assumptions) {
    avs::v1::PlanStep* step = out.add_steps();
    step->set_probability(a.probability);
    step->set_value(a.type == planner::AssumptionType::kRoomCategory || a.type == planner::AssumptionType::kNewRoom
                        ? a.category_name
                        : plan.target_label);
    switch (a.type) {
      case planner::AssumptionType::kRoomCategory:
        step->set_action(avs::v1::ACTION_TYPE_ASSUME_CATEGORY);
        step->set_subject_id(static_cast<uint64_t>(a.room_id));
        step->set_text(absl::StrFormat("assume room %d is a %s (p=%.2f)", a.room_id, a.category_name, a.probability));
        break;
      case planner::AssumptionType::kTargetInRoom:
        step->set_action(avs::v1::ACTION_TYPE_ASSUME_OBJECT);
        step->set_subject_id(static_cast<uint64_t>(a.room_id));
        step->set_text(absl::StrFormat("assume the %s is in room %d (p=%.2f)", plan.target_label, a.room_id,
                                       a.probability));
        break;
      case planner::AssumptionType::kNewRoom:
        step->set_action(avs::v1::ACTION_TYPE_ASSUME_NEW_ROOM);
        step->set_subject_id(static_cast<uint64_t>(a.placeholder_id));
        step->set_text(absl::StrFormat("assume a new %s behind placeholder %d (p=%.2f)", a.category_name,
                                       a.placeholder_id, a.probability));
        break;
      case planner::AssumptionType::kTargetInNewRoom:
        step->set_action(avs::v1::ACTION_TYPE_ASSUME_OBJECT);
        step->set_subject_id(static_cast<uint64_t>(a.placeholder_id));
        step->set_text(absl::StrFormat("assume the %s is in the new room behind placeholder %d (p=%.2f)",
                                       plan.target_label, a.placeholder_id, a.probability));
        break;
    }
  }
  for (const planner::SearchAction& a : plan.actions) {
    avs::v1::PlanStep* step = out.add_steps();
    step->set_action(ActionTypeOf(a.type));
    step->set_subject_id(SubjectOf(a));
    step->set_cost_s(a.cost_s);
    step->set_probability(a.success_probability);
    step->set_text(ActionText(a));
  }
  return out;
}

SearchExecutive::SearchExecutive(avs::v1::Search search, knowledge::Knowledge knowledge, SearchEnvironment* env,
                                 ExecutiveOptions options)
    : search_(std::move(search)),
      knowledge_(std::move(knowledge)),
      env_(env),
      options_(std::move(options)),
      detector_recall_(options_.detector_recall),
      sensor_(options_.sensor) {
  if (const auto it = options_.target_recall.find(search_.target_label()); it != options_.target_recall.end()) {
    detector_recall_ = it->second;
    sensor_.miss_probability_near = sensor_.miss_probability_far = 1.0 - it->second;
  }
}

int SearchExecutive::decisions() const {
  std::lock_guard<std::mutex> lock(mu_);
  return decisions_;
}
int SearchExecutive::views() const {
  std::lock_guard<std::mutex> lock(mu_);
  return views_;
}
double SearchExecutive::trajectory_m() const {
  std::lock_guard<std::mutex> lock(mu_);
  return trajectory_m_;
}

bool SearchExecutive::Found() const {
  std::lock_guard<std::mutex> lock(mu_);
  return found_.has_value();
}

void SearchExecutive::OnDetection(const avs::v1::Detection& detection) {
  if (detection.label() != search_.target_label() || detection.confidence() < options_.detection_min_confidence) {
    return;
  }
  bool first = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    first = !found_ && !candidate_;
  }
  if (!first) return;
  avs::v1::SearchEvent e;
  *e.mutable_detection() = detection;
  env_->Emit(std::move(e));
  OfferCandidate(detection);
}

void SearchExecutive::OfferCandidate(const avs::v1::Detection& detection, const views::View* from) {
  if (detection.label() != search_.target_label() || detection.confidence() < options_.detection_min_confidence) {
    return;
  }
  std::string agreed;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (found_) return;
    const avs::v1::Vector3& p = detection.position();
    if (from != nullptr && detection.header().frame_id() == "map") {
      const std::optional<Sighting> earlier = RecordSighting(detection, *from);
      if (earlier) {
        found_ = detection;
        candidate_.reset();
        candidate_view_.reset();
        agreed = AgreementNote(detection, *from, *earlier);
      }
    }
    if (agreed.empty()) {
      if (candidate_) return;
      // The robot's stream reports in the odom frame: Confirm() checks those once in the map.
      if (detection.header().frame_id() != "odom" && GaveUpAt(p.x(), p.y(), p.z())) return;
      candidate_ = detection;
      candidate_view_.reset();
      if (from != nullptr) candidate_view_ = *from;
    }
  }
  if (!agreed.empty()) EmitNote(agreed);
}

std::string SearchExecutive::AgreementNote(const avs::v1::Detection& detection, const views::View& from,
                                           const Sighting& earlier) {
  const avs::v1::Vector3& p = detection.position();
  return absl::StrFormat("%s confirmed: two views %.1f m apart placed it %.2f m apart, at (%.2f, %.2f, %.2f)",
                         detection.label(), std::hypot(from.x_m - earlier.camera_x, from.y_m - earlier.camera_y),
                         Distance3(p, earlier.x, earlier.y, earlier.z), p.x(), p.y(), p.z());
}

std::optional<SearchExecutive::Sighting> SearchExecutive::RecordSighting(const avs::v1::Detection& detection,
                                                                       const views::View& from) {
  if (!options_.confirm_detections || !options_.confirm_by_agreement) return std::nullopt;
  const avs::v1::Vector3& p = detection.position();
  for (const Sighting& s : sightings_) {
    if (Distance3(p, s.x, s.y, s.z) <= options_.confirm_radius_m &&
        std::hypot(from.x_m - s.camera_x, from.y_m - s.camera_y) >= options_.confirm_min_baseline_m) {
      return s;
    }
  }
  sightings_.push_back(Sighting{p.x(), p.y(), p.z(), from.x_m, from.y_m});
  return std::nullopt;
}

SearchExecutive::RejectedSite* SearchExecutive::RejectedSiteAt(double x, double y, double z) {
  for (RejectedSite& r : rejected_) {
    if (std::hypot(std::hypot(x - r.x, y - r.y), z - r.z) <= options_.confirm_radius_m) return &r;
  }
  return nullptr;
}

bool SearchExecutive::GaveUpAt(double x, double y, double z) {
  const RejectedSite* site = RejectedSiteAt(x, y, z);
  return site != nullptr && site->count >= options_.confirm_attempts_per_location;
}

bool SearchExecutive::CandidatePending() const {
  std::lock_guard<std::mutex> lock(mu_);
  return candidate_.has_value() && !found_;
}

bool SearchExecutive::Confirm() {
  std::optional<avs::v1::Detection> c;
  std::optional<views::View> detected_from;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (found_) return true;
    c = std::move(candidate_);
    candidate_.reset();
    detected_from = std::move(candidate_view_);
    candidate_view_.reset();
    if (c && !options_.confirm_detections) found_ = std::move(c);
    if (found_ || !c) return found_.has_value();
  }
  absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(true);
  if (!snap.ok()) {
    EmitNote(absl::StrCat("the candidate could not be confirmed: ", snap.status().message()));
    return false;
  }
  // The robot's stream reports in the odom frame; views in the map frame.
  mapping::Vec2 p{c->position().x(), c->position().y()};
  if (c->header().frame_id() == "odom") p = PoseOf(snap->map_to_odom.pose()) * p;
  const double z = c->position().z();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (GaveUpAt(p.x, p.y, z)) return false;
  }
  const mapping::Vec2 robot{snap->robot_x_m, snap->robot_y_m};
  const double d = std::hypot(robot.x - p.x, robot.y - p.y);
  // From confirm_distance_m of it: on the line back to the robot, else up to 90° either side
  // of that line, at the first point where the costmap leaves the robot room (a planned
  // path takes it there, ProcessView); else from where it stands, aimed at it. If the robot
  // cannot get to that view, the view that detected it is taken again (a new capture with
  // the correction of now; where the candidate was misplaced it lands elsewhere). Only a
  // view taken counts for or against the candidate.
  auto aimed_from = [&](mapping::Vec2 from) {
    views::View v;
    v.x_m = from.x;
    v.y_m = from.y;
    v.yaw_rad = std::atan2(p.y - v.y_m, p.x - v.x_m);
    v.tilt_rad = std::atan2(z - v.z_m, std::max(std::hypot(p.x - v.x_m, p.y - v.y_m), 0.1));
    return v;
  };
  std::vector<views::View> poses;
  if (snap->costmap != nullptr) {
    const double back = d > 1e-3 ? std::atan2(robot.y - p.y, robot.x - p.x) : snap->robot_yaw_rad + kPi;
    for (double turn : {0.0, 0.5, -0.5, 1.0, -1.0, 1.5, -1.5}) {
      const mapping::Vec2 q{p.x + options_.confirm_distance_m * std::cos(back + turn),
                            p.y + options_.confirm_distance_m * std::sin(back + turn)};
      const mapping::CellIndex cell = snap->costmap->CellAt(q);
      if (snap->costmap->bounds().Contains(cell) && snap->costmap->Traversable(cell) &&
          snap->costmap->ClearanceM(cell) >= options_.view_clearance_m) {
        poses.push_back(aimed_from(q));
        break;
      }
    }
  }
  const bool from_here = poses.empty();
  if (from_here) poses.push_back(aimed_from(robot));
  if (detected_from) {
    poses.push_back(*detected_from);
  } else if (!from_here) {
    poses.push_back(aimed_from(robot));
  }
  const avs::v1::Detection* match = nullptr;
  std::vector<avs::v1::Detection> seen;
  const views::View* taken = nullptr;
  absl::StatusOr<bool> r = absl::UnavailableError("no confirming view");
  for (const views::View& v : poses) {
    EmitNote(absl::StrFormat("%s detected at (%.2f, %.2f, %.2f): confirming it from (%.2f, %.2f), %.1f m away",
                             c->label(), p.x, p.y, z, v.x_m, v.y_m, std::hypot(p.x - v.x_m, p.y - v.y_m)));
    seen.clear();
    r = ProcessView(v, next_view_id_++, &seen);
    if (!r.ok() && r.status().code() == absl::StatusCode::kCancelled) return false;
    if (r.ok()) {
      taken = &v;
      break;
    }
  }
  for (const avs::v1::Detection& det : seen) {
    if (det.confidence() < options_.detection_min_confidence) continue;
    const double e = Distance3(det.position(), p.x, p.y, z);
    if (e <= options_.confirm_radius_m && (match == nullptr || det.confidence() > match->confidence())) match = &det;
  }
  std::string agreed;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (match != nullptr) {
      found_ = *match;
    } else if (r.ok()) {
      RejectedSite* site = RejectedSiteAt(p.x, p.y, z);
      if (site == nullptr) site = &rejected_.emplace_back(RejectedSite{p.x, p.y, z, 0});
      ++site->count;
      // What the view did see elsewhere is a sighting like any view's, and may agree with
      // an earlier one.
      for (const avs::v1::Detection& det : seen) {
        if (det.confidence() < options_.detection_min_confidence || det.header().frame_id() != "map") continue;
        if (const std::optional<Sighting> earlier = RecordSighting(det, *taken)) {
          found_ = det;
          agreed = AgreementNote(det, *taken, *earlier);
          break;
        }
      }
    }
  }
  if (match != nullptr) {
    EmitNote(absl::StrFormat("%s confirmed: the second view saw it %.2f m from the first", c->label(),
                             Distance3(match->position(), p.x, p.y, z)));
    return true;
  }
  EmitNote(absl::StrFormat("%s at (%.2f, %.2f, %.2f) not confirmed (%s)%s", c->label(), p.x, p.y, z,
                           r.ok() ? "the second view did not see it there" : std::string(r.status().message()),
                           agreed.empty() ? ": the search goes on" : ""));
  if (agreed.empty()) return false;
  EmitNote(agreed);
  return true;
}

SearchOutcome SearchExecutive::Run() {
  const avs::v1::SearchMethod method = search_.method();
  if (method == avs::v1::SEARCH_METHOD_UNINFORMED) return RunUninformed();
  if (method == avs::v1::SEARCH_METHOD_FRONTIER) return RunFrontier();
  return RunInformed();
}

SearchOutcome SearchExecutive::Finish(avs::v1::SearchState state, std::string reason) {
  SearchOutcome out;
  out.state = state;
  out.reason = std::move(reason);
  std::lock_guard<std::mutex> lock(mu_);
  out.found = found_;
  out.decisions = decisions_;
  out.views = views_;
  out.trajectory_m = trajectory_m_;
  if (found_) out.state = avs::v1::SEARCH_STATE_FOUND;
  return out;
}

// ---- events ----------------------------------------------------------------------------

void SearchExecutive::EmitDecision(const planner::ReplanResult& result) {
  avs::v1::SearchEvent e;
  avs::v1::Decision* d = e.mutable_decision();
  *d->mutable_plan() = PlanToProto(result.plan);
  std::string trigger = planner::ReplanReasonName(result.reason);
  if (!result.detail.empty()) absl::StrAppend(&trigger, ": ", result.detail);
  absl::StrAppend(&trigger, ". ", result.plan.Explain());
  d->set_trigger(std::move(trigger));
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++decisions_;
  }
  env_->Emit(std::move(e));
}

void SearchExecutive::EmitNote(const std::string& trigger) {
  avs::v1::SearchEvent e;
  e.mutable_decision()->set_trigger(trigger);
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++decisions_;
  }
  env_->Emit(std::move(e));
}

void SearchExecutive::EmitAction(avs::v1::ActionType type, uint64_t subject, uint64_t command_id,
                                 avs::v1::CommandOutcome outcome) {
  avs::v1::SearchEvent e;
  e.mutable_action()->set_action(type);
  e.mutable_action()->set_subject_id(subject);
  e.mutable_action()->set_command_id(command_id);
  e.mutable_action()->set_outcome(outcome);
  env_->Emit(std::move(e));
}

void SearchExecutive::EmitBeliefs(const avs::v1::PlaceMap& map) {
  if (map.revision() == last_beliefs_revision_) return;
  last_beliefs_revision_ = map.revision();
  avs::v1::SearchEvent e;
  *e.mutable_beliefs() = map;
  env_->Emit(std::move(e));
}

void SearchExecutive::NoteRobot(const WorldSnapshot& snap) {
  if (have_last_) {
    const double d = std::hypot(snap.robot_x_m - last_x_, snap.robot_y_m - last_y_);
    std::lock_guard<std::mutex> lock(mu_);
    trajectory_m_ += d;
  }
  last_x_ = snap.robot_x_m;
  last_y_ = snap.robot_y_m;
  have_last_ = true;
}

// ---- world -----------------------------------------------------------------------------

absl::StatusOr<WorldSnapshot> SearchExecutive::WaitForMap() {
  const double deadline = env_->NowS() + options_.wait_for_map_s;
  absl::Status last = absl::FailedPreconditionError("no telemetry from the robot yet");
  while (env_->NowS() < deadline && !env_->Ended()) {
    absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(false);
    if (snap.ok() && snap->place_map.places_size() > 0) return snap;
    if (!snap.ok()) last = snap.status();
    env_->Sleep(0.1);
  }
  return absl::DeadlineExceededError(
      absl::StrCat("the robot's place map has no place after ", options_.wait_for_map_s, " s (", last.message(), ")"));
}

void SearchExecutive::NoteExplore(const avs::v1::Placeholder& h) {
  for (ExploreSite& site : explore_sites_) {
    if (std::hypot(site.x - h.pose().x(), site.y - h.pose().y()) < options_.explore_location_m) {
      std::vector<uint64_t>& ids = site.placeholder_ids;
      if (std::find(ids.begin(), ids.end(), h.id()) == ids.end()) ids.push_back(h.id());
      return;
    }
  }
  explore_sites_.push_back({h.pose().x(), h.pose().y(), {h.id()}});
}

bool SearchExecutive::ClosedWhereItWas(const avs::v1::PlaceMap& map, int64_t placeholder_id, double x,
                                       double y) const {
  if (FindPlaceholder(map, placeholder_id) != nullptr) return false;
  for (const avs::v1::Placeholder& h : map.placeholders()) {
    if (std::hypot(h.pose().x() - x, h.pose().y() - y) < options_.explore_location_m) return false;
  }
  return true;
}

std::vector<int64_t> SearchExecutive::ExcludedPlaceholders(const avs::v1::PlaceMap& map) const {
  std::vector<int64_t> out = abandoned_placeholders_;
  for (const avs::v1::Placeholder& h : map.placeholders()) {
    for (const ExploreSite& site : explore_sites_) {
      if (static_cast<int>(site.placeholder_ids.size()) >= options_.explore_attempts_per_location &&
          std::hypot(site.x - h.pose().x(), site.y - h.pose().y()) < options_.explore_location_m) {
        out.push_back(static_cast<int64_t>(h.id()));
        break;
      }
    }
  }
  return out;
}

absl::StatusOr<planner::ObjectSearchWorld> SearchExecutive::BuildWorld(const WorldSnapshot& snap) const {
  SearchWorldInput in;
  in.place_map = &snap.place_map;
  in.knowledge = &knowledge_;
  in.target_label = search_.target_label();
  in.robot_x_m = snap.robot_x_m;
  in.robot_y_m = snap.robot_y_m;
  in.rooms = &rooms_;
  const std::vector<int64_t> excluded = ExcludedPlaceholders(snap.place_map);
  in.excluded_placeholders = &excluded;
  SearchWorldOptions o = options_.world;
  o.uniform_categories = o.uniform_categories || search_.method() == avs::v1::SEARCH_METHOD_UNINFORMED;
  return BuildSearchWorld(in, o);
}

double SearchExecutive::RoomTargetProbability(const avs::v1::PlaceMap& map, int64_t room_id) const {
  // p(target in the unsearched part of the room) = Σ_c p(C_r = c) (1 − (1 − P_exists(c))^(1−β)),
  // eq. (2) marginalised over the room's category.
  const avs::v1::Room* room = FindRoom(map, room_id);
  const int target = knowledge_.FindObject(search_.target_label());
  if (room == nullptr || target < 0) return 0.0;
  auto it = rooms_.find(room_id);
  const double beta = it != rooms_.end() ? it->second.searched_fraction : 0.0;
  double p = 0.0, sum = 0.0;
  for (const auto& c : room->category()) {
    const int ci = knowledge_.FindCategory(c.category());
    if (ci < 0) continue;
    p += c.probability() * planner::UnsearchedPresence(knowledge_.objects[target].presence[ci], beta);
    sum += c.probability();
  }
  return sum > 0 ? std::clamp(p / sum, 0.0, 1.0) : 0.0;
}

// ---- commands --------------------------------------------------------------------------

SearchExecutive::Drive SearchExecutive::RunCommand(avs::v1::Command command, double timeout_s,
                                                    const std::function<bool(const WorldSnapshot&)>& poll,
                                                    avs::v1::CommandResult* result) {
  const avs::v1::ActionType type =
      command.has_process_view() ? avs::v1::ACTION_TYPE_PROCESS_VIEW : avs::v1::ACTION_TYPE_MOVE;
  const uint64_t subject = command.has_process_view() ? command.process_view().view_id() : 0;
  absl::StatusOr<uint64_t> id = env_->Send(std::move(command));
  if (!id.ok()) {
    EmitNote(absl::StrCat("command not taken: ", id.status().message()));
    return Drive::kFailed;
  }
  const double deadline = env_->NowS() + timeout_s;
  while (true) {
    const double now = env_->NowS();
    absl::StatusOr<avs::v1::CommandResult> r =
        env_->WaitResult(*id, std::max(0.0, std::min(deadline - now, options_.world_poll_s)));
    if (r.ok()) {
      if (result != nullptr) *result = *r;
      EmitAction(type, subject, *id, r->outcome());
      // Why the robot ended it (for a safety stop: which watchdog, with its figures). A
      // view's reason reaches the notes in ProcessView's error; a drive's has no other way.
      if (type != avs::v1::ACTION_TYPE_PROCESS_VIEW && r->outcome() != avs::v1::COMMAND_OUTCOME_SUCCEEDED &&
          !r->message().empty()) {
        EmitNote(absl::StrCat("FollowPath command ", *id, " ended ", avs::v1::CommandOutcome_Name(r->outcome()), ": ",
                              r->message()));
      }
      return r->outcome() == avs::v1::COMMAND_OUTCOME_SUCCEEDED ? Drive::kReached : Drive::kFailed;
    }
    if (r.status().code() != absl::StatusCode::kDeadlineExceeded) {
      EmitNote(absl::StrCat("lost track of command ", *id, ": ", r.status().message()));
      return Drive::kFailed;
    }
    const bool ended = env_->Ended() || Found() || CandidatePending();
    if (ended || env_->NowS() >= deadline) {
      avs::v1::Command stop;
      stop.mutable_stop();
      (void)env_->Send(std::move(stop));
      EmitAction(type, subject, *id, avs::v1::COMMAND_OUTCOME_PREEMPTED);
      if (!ended) EmitNote(absl::StrFormat("command %d took longer than %.0f s: stopped", *id, timeout_s));
      return ended ? Drive::kEnded : Drive::kFailed;
    }
    absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(false);
    if (snap.ok()) {
      NoteRobot(*snap);
      if (poll && poll(*snap)) {
        EmitAction(type, subject, *id, avs::v1::COMMAND_OUTCOME_PREEMPTED);
        return Drive::kPreempted;  // the next command preempts this one on the robot
      }
    }
  }
}

SearchExecutive::Drive SearchExecutive::DriveTo(double x, double y, std::optional<double> yaw,
                                                 const std::function<bool(const WorldSnapshot&)>& poll,
                                                 bool retry_blocked, double tolerance_m) {
  const double tolerance = tolerance_m >= 0 ? tolerance_m : options_.goal_tolerance_m;
  absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(true);
  if (!snap.ok() || snap->costmap == nullptr) return Drive::kFailed;
  NoteRobot(*snap);
  mapping::PlannerOptions po;
  po.max_speed_mps = options_.drive_speed_mps;
  po.goal_tolerance_m = tolerance;
  absl::StatusOr<mapping::Path> path =
      mapping::PlanPath(*snap->costmap, {snap->robot_x_m, snap->robot_y_m}, snap->robot_yaw_rad, {x, y}, po);
  avs::v1::Command command;
  avs::v1::FollowPath* follow = command.mutable_follow_path();
  if (path.ok()) {
    for (const mapping::Vec2& p :
         SampledLegs(path->waypoints, options_.path_waypoint_spacing_m, options_.max_path_waypoints)) {
      auto* w = follow->add_waypoints();
      w->set_x(p.x);
      w->set_y(p.y);
    }
  }
  if (follow->waypoints_size() == 0) {
    if (!path.ok() && std::hypot(x - snap->robot_x_m, y - snap->robot_y_m) > tolerance) {
      EmitNote(absl::StrFormat("no path to (%.2f, %.2f): %s%s", x, y, std::string(path.status().message()),
                               retry_blocked ? "; moving into open space and planning again" : ""));
      // The robot may stand where the inflated map cuts it off (in a doorway, by a wall):
      // from open space nearby the way may be clear. Once; then the goal is unreachable.
      if (!retry_blocked || Unstick() != Drive::kReached) return Drive::kFailed;
      return DriveTo(x, y, yaw, poll, /*retry_blocked=*/false, tolerance_m);
    }
    auto* w = follow->add_waypoints();  // here already: at most a turn
    w->set_x(snap->robot_x_m);
    w->set_y(snap->robot_y_m);
  }
  if (yaw) {
    follow->mutable_waypoints(follow->waypoints_size() - 1)->set_yaw(*yaw);
    follow->set_align_yaw(true);
  }
  *follow->mutable_map_to_odom() = snap->map_to_odom;
  follow->set_max_speed_mps(options_.drive_speed_mps);
  follow->set_goal_tolerance_m(tolerance);
  const double expected_s = path.ok() ? path->time_s : 2 * kPi / options_.turn_rate_radps;
  avs::v1::CommandResult result;
  const Drive d = RunCommand(command, 3 * expected_s + 20.0, poll, &result);
  if (d != Drive::kFailed || result.outcome() != avs::v1::COMMAND_OUTCOME_BLOCKED || !retry_blocked) return d;
  // Blocked: the robot's obstacle avoidance holds it (it stands too close to something).
  // Back into open space, then try once more.
  if (Unstick() != Drive::kReached) return Drive::kFailed;
  return DriveTo(x, y, yaw, poll, /*retry_blocked=*/false, tolerance_m);
}

SearchExecutive::Drive SearchExecutive::Unstick() {
  absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(true);
  if (!snap.ok() || snap->costmap == nullptr) return Drive::kFailed;
  const mapping::Costmap& costmap = *snap->costmap;
  // The nearest cell within 1.5 m with the clearance views get, the robot's cell excluded.
  const mapping::Vec2 here{snap->robot_x_m, snap->robot_y_m};
  const double step = costmap.resolution_m();
  std::optional<mapping::Vec2> best;
  double best_d = 1.5;
  for (double dy = -1.5; dy <= 1.5; dy += step) {
    for (double dx = -1.5; dx <= 1.5; dx += step) {
      const double d = std::hypot(dx, dy);
      if (d < 0.3 || d >= best_d) continue;
      const mapping::Vec2 p{here.x + dx, here.y + dy};
      const mapping::CellIndex c = costmap.CellAt(p);
      if (costmap.Traversable(c) && costmap.ClearanceM(c) >= options_.view_clearance_m) best = p, best_d = d;
    }
  }
  if (!best) {
    EmitNote("blocked, and no open space within 1.5 m to back into");
    return Drive::kFailed;
  }
  EmitNote(absl::StrFormat("blocked: moving into open space at (%.2f, %.2f) first", best->x, best->y));
  avs::v1::Command command;
  avs::v1::FollowPath* follow = command.mutable_follow_path();
  auto* w = follow->add_waypoints();
  w->set_x(best->x);
  w->set_y(best->y);
  *follow->mutable_map_to_odom() = snap->map_to_odom;
  follow->set_max_speed_mps(0.2);
  follow->set_goal_tolerance_m(0.15);
  return RunCommand(std::move(command), 30.0, nullptr, nullptr);
}

bool SearchExecutive::StillThere(int64_t placeholder_id) {
  env_->Sleep(2 * options_.world_poll_s);  // the place map refreshes every 0.5 s of robot time
  absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(false);
  if (!snap.ok()) return false;
  const avs::v1::Placeholder* h = FindPlaceholder(snap->place_map, placeholder_id);
  // A frontier that moved on as the robot came (its id kept: it is within the place map's
  // match distance of where it was) is progress, not a dead end: only one whose approach
  // point is still where the robot stands is.
  return h != nullptr && std::hypot(h->pose().x() - snap->robot_x_m, h->pose().y() - snap->robot_y_m) <
                             options_.frontier_stuck_m;
}

SearchExecutive::Drive SearchExecutive::LookAround() {
  for (int k = 1; k <= options_.look_around_turns; ++k) {
    absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(false);
    if (!snap.ok()) return Drive::kFailed;
    const double yaw = Wrap(snap->robot_yaw_rad + 2 * kPi / options_.look_around_turns);
    const Drive d = DriveTo(snap->robot_x_m, snap->robot_y_m, yaw);
    if (d != Drive::kReached) return d;
  }
  return Drive::kReached;
}

absl::StatusOr<bool> SearchExecutive::ProcessView(const views::View& view, uint64_t view_id,
                                                  std::vector<avs::v1::Detection>* confirming) {
  avs::v1::CommandResult result;
  avs::v1::Pose2D sent_correction;  // the map→odom correction the view command carried
  for (int attempt = 0;; ++attempt) {
    absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(true);
    if (!snap.ok()) return snap.status();
    const mapping::Vec2 robot{snap->robot_x_m, snap->robot_y_m}, at{view.x_m, view.y_m};
    if (std::hypot(at.x - robot.x, at.y - robot.y) > options_.view_goal_tolerance_m &&
        (snap->costmap == nullptr ||
         !StraightLineClear(*snap->costmap, robot, at, options_.view_line_clearance_m))) {
      // The robot's own view drive is a straight line, and on this one stands a table or a
      // chair: get there on a planned path first (BLOCKED or no path: Unstick, once).
      const Drive d = DriveTo(view.x_m, view.y_m, std::nullopt, nullptr, /*retry_blocked=*/true,
                              options_.view_goal_tolerance_m);
      if (d == Drive::kEnded) return absl::CancelledError("the search ended");
      if (d != Drive::kReached) {
        return absl::UnavailableError(absl::StrFormat(
            "view %d was not processed: the robot could not get to (%.2f, %.2f)", view_id, view.x_m, view.y_m));
      }
      snap = env_->Snapshot(false);
      if (!snap.ok()) return snap.status();
    }
    avs::v1::Command command;
    avs::v1::ProcessView* pv = command.mutable_process_view();
    pv->set_view_id(view_id);
    // The robot stands where the camera should be and faces the view; the pan-tilt unit adds
    // the tilt (the camera's offset on the robot is small against the 2 m detection range).
    pv->mutable_pose()->set_x(view.x_m);
    pv->mutable_pose()->set_y(view.y_m);
    pv->mutable_pose()->set_yaw(view.yaw_rad);
    *pv->mutable_map_to_odom() = snap->map_to_odom;
    sent_correction = snap->map_to_odom.pose();
    pv->set_pan_rad(0.0);
    pv->set_tilt_rad(view.tilt_rad);
    pv->add_labels(search_.target_label());
    const double travel =
        std::hypot(view.x_m - snap->robot_x_m, view.y_m - snap->robot_y_m) / options_.drive_speed_mps;
    const Drive d = RunCommand(std::move(command), 3 * travel + 30.0 + 3 * options_.view_process_s, nullptr, &result);
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++views_;
    }
    if (d == Drive::kEnded) return absl::CancelledError("the search ended");
    if (d == Drive::kReached) break;
    const std::string why = absl::StrCat("view ", view_id, " was not processed: ",
                                         avs::v1::CommandOutcome_Name(result.outcome()),
                                         result.message().empty() ? "" : " (" + result.message() + ")");
    // BLOCKED at the view: the robot's obstacle avoidance holds it (something the costmap did
    // not show when the view was chosen, or odometry drift). Once more from open space; never
    // the same blocked view again and again.
    if (result.outcome() != avs::v1::COMMAND_OUTCOME_BLOCKED || attempt > 0) return absl::UnavailableError(why);
    EmitNote(why);
    if (Unstick() != Drive::kReached) return absl::UnavailableError(why);
  }
  // The robot placed the view's detections in the map with the correction the command
  // carried (link: the view's map_to_odom). Odometry drifts on while the robot drives to the
  // view and turns there, and the world model's correction follows it: re-placed with the
  // correction now, the detections sit where the robot's odometry at the capture says, as
  // the map has it now.
  absl::StatusOr<WorldSnapshot> now =
      result.detections().empty() ? absl::NotFoundError("nothing to place") : env_->Snapshot(false);
  for (avs::v1::Detection det : result.detections()) {
    if (now.ok() && det.header().frame_id() == "map") Replace(&det, sent_correction, now->map_to_odom.pose());
    avs::v1::SearchEvent e;
    *e.mutable_detection() = det;
    env_->Emit(std::move(e));
    if (det.label() != search_.target_label()) continue;
    if (confirming != nullptr) {
      confirming->push_back(det);
    } else {
      OfferCandidate(det, &view);
    }
  }
  if (confirming != nullptr) return !confirming->empty();
  return Confirm();
}

// ---- CALCULATEVIEWS and SEARCHOBJECT ---------------------------------------------------

absl::Status SearchExecutive::CalculateViews(int64_t room_id, const WorldSnapshot& snap) {
  absl::StatusOr<RoomGeometry> geometry = env_->RoomGeometryOf(room_id);
  if (!geometry.ok()) return geometry.status();
  if (geometry->tree == nullptr) return absl::FailedPreconditionError(absl::StrCat("room ", room_id, ": no OctoMap"));
  if (snap.costmap == nullptr) return absl::InvalidArgumentError("CALCULATEVIEWS needs a snapshot with the costmap");
  const double p = RoomTargetProbability(snap.place_map, room_id);
  // A later round plans for what the earlier rounds' views did not rule out.
  absl::StatusOr<views::TargetDistribution> dist = RoomDistribution(room_id, *geometry, p);
  if (!dist.ok()) return dist.status();
  const int round = ++view_rounds_[room_id];
  const mapping::Costmap* costmap = snap.costmap.get();
  const views::RoomBounds bounds = geometry->bounds;
  const double clearance = options_.view_clearance_m;
  mapping::PlannerOptions po;
  po.max_speed_mps = options_.drive_speed_mps;
  absl::StatusOr<mapping::ReachableCells> reach =
      mapping::ReachableCells::Compute(*costmap, {snap.robot_x_m, snap.robot_y_m}, po);
  if (!reach.ok()) return reach.status();
  views::ReachableFn reachable = [&](double x, double y) {
    const mapping::CellIndex c = costmap->CellAt({x, y});
    return bounds.ContainsXY(x, y) && reach->Reachable(c) && costmap->ClearanceM(c) >= clearance;
  };
  const double speed = options_.drive_speed_mps, turn = options_.turn_rate_radps;
  views::TravelCostFn travel = [speed, turn](const views::Pose2& a, const views::Pose2& b) {
    return std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / speed + std::abs(Wrap(b.yaw_rad - a.yaw_rad)) / turn;
  };
  views::ViewPlannerOptions vo = options_.views;
  vo.greedy.processing_time_s = options_.view_process_s;
  absl::StatusOr<views::ViewPlanResult> plan =
      views::PlanViews(*geometry->tree, *dist, bounds, {snap.robot_x_m, snap.robot_y_m, snap.robot_yaw_rad}, reachable,
                       travel, vo);
  if (!plan.ok()) return plan.status();
  RoomViews rv;
  rv.tree = geometry->tree;
  rv.covered_fraction = plan->plan.covered_fraction;
  for (const views::PlannedView& v : plan->plan.views) {
    rv.views.push_back(v.view);
    rv.gains.push_back(v.gain);
  }
  rv.distribution = std::move(*dist);
  RoomRecord& rec = rooms_[room_id];
  rec.views_calculated = true;
  rec.search_s = plan->plan.total_cost_s;
  rec.search_success_probability = rv.covered_fraction * detector_recall_;
  EmitNote(absl::StrFormat("CALCULATEVIEWS room %d%s: %d views of %d candidates cover %.0f%% of where the %s may be "
                           "(p=%.2f in the room), %.0f s to process",
                           room_id,
                           round > 1 ? absl::StrFormat(" (round %d, β=%.2f so far)", round,
                                                       rv.distribution->searched_fraction())
                                     : "",
                           static_cast<int>(rv.views.size()), plan->num_candidates,
                           100 * rv.covered_fraction, search_.target_label(), p, rec.search_s));
  room_views_[room_id] = std::move(rv);
  return absl::OkStatus();
}

void SearchExecutive::ApplyMiss(int64_t room_id, const views::View& view) {
  auto it = room_views_.find(room_id);
  if (it == room_views_.end() || !it->second.distribution || it->second.tree == nullptr) return;
  absl::StatusOr<views::MissUpdate> update =
      views::ApplyMissedView(*it->second.tree, view, options_.views.camera, sensor_, &*it->second.distribution);
  if (!update.ok()) return;
  missed_views_[room_id].push_back(view);
  rooms_[room_id].searched_fraction = update->beta;
  env_->ReportSearchedFraction(room_id, search_.target_label(), update->beta);
}

absl::StatusOr<views::TargetDistribution> SearchExecutive::RoomDistribution(int64_t room_id,
                                                                          const RoomGeometry& geometry,
                                                                          double p) const {
  absl::StatusOr<views::TargetDistribution> dist =
      views::SpreadObjectProbability(*geometry.tree, geometry.bounds, std::max(p, 1e-9), options_.distribution);
  if (!dist.ok()) return dist.status();
  auto it = missed_views_.find(room_id);
  if (it == missed_views_.end()) return dist;
  for (const views::View& v : it->second) {
    (void)views::ApplyMissedView(*geometry.tree, v, options_.views.camera, sensor_, &*dist);
  }
  return dist;
}

bool SearchExecutive::ReopenIfMapGrew(int64_t room_id) {
  if (view_rounds_[room_id] >= options_.max_view_rounds) return false;
  absl::StatusOr<RoomGeometry> geometry = env_->RoomGeometryOf(room_id);
  if (!geometry.ok() || geometry->tree == nullptr) return false;
  absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(false);
  if (!snap.ok()) return false;
  absl::StatusOr<views::TargetDistribution> dist =
      RoomDistribution(room_id, *geometry, RoomTargetProbability(snap->place_map, room_id));
  if (!dist.ok()) return false;
  RoomRecord& rec = rooms_[room_id];
  const double beta_now = dist->searched_fraction();
  if (beta_now > rec.searched_fraction - options_.regrown_beta_drop) return false;
  EmitNote(absl::StrFormat("room %d: its map grew while the robot looked; its views searched β=%.2f of the map they "
                           "were planned on, %.2f of the map now: the room is open to new views",
                           room_id, rec.searched_fraction, beta_now));
  rec.searched_fraction = beta_now;
  rec.views_calculated = false;
  rec.search_s = -1.0;  // the planner's defaults until the new round's views are known
  rec.search_success_probability = -1.0;
  env_->ReportSearchedFraction(room_id, search_.target_label(), beta_now);
  room_views_.erase(room_id);
  return true;
}

absl::StatusOr<bool> SearchExecutive::SearchRoom(int64_t room_id, planner::SwitchingPlanner* planner) {
  auto it = room_views_.find(room_id);
  if (it == room_views_.end() || it->second.views.empty()) {
    rooms_[room_id].exhausted = true;
    EmitNote(absl::StrCat("SEARCHOBJECT room ", room_id, ": no views to process"));
    return false;
  }
  const RoomViews& rv = it->second;
  const uint64_t base_id = next_view_id_;
  next_view_id_ += rv.views.size();
  const int n = static_cast<int>(rv.views.size());
  if (planner == nullptr) {
    // The uninformed baseline: every view in the greedy order.
    for (int k = 0; k < n && !env_->Ended(); ++k) {
      absl::StatusOr<bool> seen = ProcessView(rv.views[k], base_id + k);
      if (!seen.ok() && seen.status().code() == absl::StatusCode::kCancelled) return seen.status();
      if (!seen.ok()) EmitNote(std::string(seen.status().message()));
      if (seen.ok() && *seen) return true;
      if (seen.ok()) ApplyMiss(room_id, rv.views[k]);  // a view not processed observed nothing
    }
    rooms_[room_id].exhausted = true;  // the paper's baseline searches each room once
    return false;
  }
  absl::StatusOr<WorldSnapshot> snap = env_->Snapshot(false);
  if (!snap.ok()) return snap.status();
  const double p_room = RoomTargetProbability(snap->place_map, room_id);
  planner::ViewSearchProblem problem;
  const double speed = options_.drive_speed_mps, turn = options_.turn_rate_radps;
  auto travel = [&](double x0, double y0, double yaw0, const views::View& b) {
    return std::hypot(b.x_m - x0, b.y_m - y0) / speed + std::abs(Wrap(b.yaw_rad - yaw0)) / turn;
  };
  for (int k = 0; k < n; ++k) {
    planner::CandidateView v;
    v.id = static_cast<int64_t>(base_id + k);
    v.probability = std::clamp(p_room * rv.gains[k], 0.0, 1.0);
    v.detection_probability = detector_recall_;
    v.process_s = options_.view_process_s;
    problem.views.push_back(v);
    problem.travel_from_robot_s.push_back(travel(snap->robot_x_m, snap->robot_y_m, snap->robot_yaw_rad, rv.views[k]));
  }
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      problem.travel_between_s.push_back(a == b ? 0.0
                                                : travel(rv.views[a].x_m, rv.views[a].y_m, rv.views[a].yaw_rad,
                                                         rv.views[b]));
    }
  }
  absl::StatusOr<planner::ViewDecision> decision = planner->BeginRoomSearch(problem);
  if (!decision.ok()) return decision.status();
  while (decision->type == planner::ViewDecisionType::kProcessView) {
    if (env_->Ended()) return absl::CancelledError("the search ended");
    const int k = static_cast<int>(decision->view_id - static_cast<int64_t>(base_id));
    EmitNote(absl::StrFormat("contingent session, room %d: PROCESSVIEW %d next (p(target in the views)=%.2f, "
                             "expected %.0f s to find it with p=%.2f)",
                             room_id, decision->view_id, decision->room_probability, decision->expected_time_s,
                             decision->found_probability));
    absl::StatusOr<bool> seen = ProcessView(rv.views[k], static_cast<uint64_t>(decision->view_id));
    if (!seen.ok() && seen.status().code() == absl::StatusCode::kCancelled) return seen.status();
    if (seen.ok()) {
      if (!*seen) ApplyMiss(room_id, rv.views[k]);
      decision = planner->OnViewProcessed(decision->view_id, *seen);
    } else {
      // Not processed: nothing was observed (no miss for β nor for the POMDP's belief), and
      // the view leaves the session so that it is not tried again and again.
      EmitNote(absl::StrCat(seen.status().message(), "; the room search goes on without it"));
      decision = planner->OnViewUnreachable(decision->view_id);
    }
    if (!decision.ok()) return decision.status();
  }
  const bool found = decision->type == planner::ViewDecisionType::kFound || Found();
  // However the session ended, it reasoned over the views planned on the room's map then.
  if (!found && ReopenIfMapGrew(room_id)) return false;
  if (!found) {
    rooms_[room_id].exhausted = true;
    const char* why = decision->type == planner::ViewDecisionType::kGiveUp       ? "leaving is better than looking on"
                      : decision->type == planner::ViewDecisionType::kRoomUnlikely ? "the target is unlikely here now"
                                                                                  : "every view was looked at";
    EmitNote(absl::StrFormat("room %d searched without the %s: %s (β=%.2f)", room_id, search_.target_label(), why,
                             rooms_[room_id].searched_fraction));
  }
  return found;
}

// ---- strategies ------------------------------------------------------------------------

SearchOutcome SearchExecutive::RunInformed() {
  absl::StatusOr<WorldSnapshot> snap = WaitForMap();
  if (!snap.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(snap.status().message()));
  NoteRobot(*snap);
  EmitBeliefs(snap->place_map);
  planner::SwitchingPlannerOptions planner_options = options_.planner;
  planner_options.search.reward_s = options_.reward_s;
  planner::SwitchingPlanner planner(planner_options);
  absl::StatusOr<planner::ObjectSearchWorld> world = BuildWorld(*snap);
  if (!world.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(world.status().message()));
  absl::StatusOr<planner::ReplanResult> result = planner.Start(*world);
  if (!result.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(result.status().message()));
  EmitDecision(*result);
  int failures = 0;
  for (int step = 0; step < options_.max_decisions; ++step) {
    if (env_->Ended()) return Finish(avs::v1::SEARCH_STATE_CANCELLED, "ended from outside");
    if (Confirm() || result->target_found) return Finish(avs::v1::SEARCH_STATE_FOUND, "the target was detected");
    const planner::SearchPlan& plan = result->plan;
    if (plan.give_up || plan.actions.empty()) {
      return Finish(avs::v1::SEARCH_STATE_EXHAUSTED, "no plan is worth more than giving up: " + plan.Explain());
    }
    // MOVE(a→b) then EXPLORE(h) from b: the planner's EXPLORE starts at the place h hangs off
    // (its travel times are over the place graph), but the drive to h's approach point is
    // planned on the grid from wherever the robot is, and the grid's shortest path from here is
    // no longer than through b. One drive does both (the planner replans when it ends).
    const bool explore_from_here = plan.actions.size() > 1 && plan.actions[0].type == planner::SearchActionType::kMove &&
                                   plan.actions[1].type == planner::SearchActionType::kExplore &&
                                   plan.actions[1].place_id == plan.actions[0].to_place;
    const planner::SearchAction action = plan.actions[explore_from_here ? 1 : 0];
    EmitAction(ActionTypeOf(action.type), SubjectOf(action), 0, avs::v1::COMMAND_OUTCOME_UNSPECIFIED);
    bool ok = false;
    bool preempted = false;
    // While driving: world updates may break the plan's assumptions or change the map.
    planner::ReplanResult polled;
    auto poll = [&](const WorldSnapshot& s) {
      EmitBeliefs(s.place_map);
      absl::StatusOr<planner::ObjectSearchWorld> w = BuildWorld(s);
      if (!w.ok()) return false;
      absl::StatusOr<planner::ReplanResult> r = planner.OnWorldUpdated(*w);
      if (!r.ok() || !r->replanned) return false;
      EmitDecision(*r);
      if (!r->plan_changed) return false;
      polled = *r;
      return true;
    };
    absl::StatusOr<WorldSnapshot> now = env_->Snapshot(false);
    if (!now.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(now.status().message()));
    switch (action.type) {
      case planner::SearchActionType::kMove: {
        const avs::v1::Place* to = FindPlace(now->place_map, action.to_place);
        if (to == nullptr) break;
        const Drive d = DriveTo(to->pose().x(), to->pose().y(), std::nullopt, poll);
        ok = d == Drive::kReached;
        preempted = d == Drive::kPreempted;
        break;
      }
      case planner::SearchActionType::kExplore: {
        const avs::v1::Placeholder* h = FindPlaceholder(now->place_map, action.placeholder_id);
        if (h == nullptr) break;
        NoteExplore(*h);
        // EXPLORE(h) ends inside what lay behind h. A placeholder that closes while the robot
        // drives to it — the laser now sees the space behind it and leaves no frontier there —
        // is seen but not explored: no place stands behind it yet, and the place map makes
        // rooms of places (§VI-A), so a room seen through its door but never entered never
        // becomes a room to categorise and search. The drive goes on to h's approach point
        // without replanning on the way; the planner replans when it ends.
        const double hx = h->pose().x(), hy = h->pose().y();
        bool closed = false;
        auto explore_poll = [&](const WorldSnapshot& s) {
          if (!ClosedWhereItWas(s.place_map, action.placeholder_id, hx, hy)) return poll(s);
          if (!closed) {
            EmitNote(absl::StrFormat("placeholder %d closed as the robot came: driving on to where it was (%.2f, %.2f)",
                                     action.placeholder_id, hx, hy));
          }
          closed = true;
          EmitBeliefs(s.place_map);
          return false;
        };
        const Drive d = DriveTo(hx, hy, std::nullopt, explore_poll);
        ok = d == Drive::kReached;
        preempted = d == Drive::kPreempted;
        if (!ok && !preempted) abandoned_placeholders_.push_back(action.placeholder_id);
        if (ok && StillThere(action.placeholder_id)) {
          // At the frontier and it is still open: look around so the laser sees past it; if
          // that shows nothing new either, there is nothing to explore there.
          if (LookAround() == Drive::kEnded) continue;
          if (StillThere(action.placeholder_id)) {
            abandoned_placeholders_.push_back(action.placeholder_id);
            env_->ReportDeadEnd(action.placeholder_id);
            EmitNote(absl::StrCat("placeholder ", action.placeholder_id,
                                  " stays open with the robot at it: nothing to explore there, dropped"));
          }
        }
        break;
      }
      case planner::SearchActionType::kCalculateViews: {
        if (action.in_new_room()) break;  // the world changes once the robot is in it
        const Drive d = LookAround();
        if (d == Drive::kEnded) continue;
        absl::StatusOr<WorldSnapshot> after = env_->Snapshot(true);
        absl::Status s = after.ok() ? CalculateViews(action.room_id, *after) : after.status();
        if (!s.ok()) {
          EmitNote(absl::StrCat("CALCULATEVIEWS room ", action.room_id, " failed: ", s.message()));
          RoomRecord& rec = rooms_[action.room_id];
          rec.views_calculated = true;
          rec.exhausted = true;  // nothing to look at: do not plan to search it
        }
        ok = s.ok();
        break;
      }
      case planner::SearchActionType::kSearchObject: {
        absl::StatusOr<bool> found = SearchRoom(action.room_id, &planner);
        if (!found.ok() && found.status().code() == absl::StatusCode::kCancelled) continue;
        ok = found.ok();
        if (found.ok() && *found) return Finish(avs::v1::SEARCH_STATE_FOUND, "the target was detected");
        break;
      }
    }
    if (preempted) {
      result = polled;
      failures = 0;
      continue;
    }
    failures = ok ? 0 : failures + 1;
    if (failures >= options_.max_consecutive_failures) {
      return Finish(avs::v1::SEARCH_STATE_FAILED,
                    absl::StrCat(failures, " actions in a row failed; the last: ", ActionText(action)));
    }
    absl::StatusOr<WorldSnapshot> after = env_->Snapshot(false);
    if (!after.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(after.status().message()));
    NoteRobot(*after);
    EmitBeliefs(after->place_map);
    world = BuildWorld(*after);
    if (!world.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(world.status().message()));
    result = planner.OnActionEnded(*world, ok);
    if (!result.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(result.status().message()));
    EmitDecision(*result);
  }
  return Finish(avs::v1::SEARCH_STATE_FAILED, absl::StrCat("no end after ", options_.max_decisions, " decisions"));
}

SearchOutcome SearchExecutive::ExploreLoop(const std::string& name,
                                           const std::function<bool(const WorldSnapshot&)>& here) {
  absl::StatusOr<WorldSnapshot> snap = WaitForMap();
  if (!snap.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(snap.status().message()));
  const bool known_map = search_.map_mode() == avs::v1::MAP_MODE_KNOWN;
  int failures = 0;
  // The placeholder the robot reached and found still open: a dead end if it is still
  // there once the robot has looked around (`here`). 0: none (placeholder ids are > 0).
  int64_t unconfirmed_dead_end = 0;
  for (int step = 0; step < options_.max_decisions; ++step) {
    if (env_->Ended()) return Finish(avs::v1::SEARCH_STATE_CANCELLED, "ended from outside");
    if (Confirm()) return Finish(avs::v1::SEARCH_STATE_FOUND, "the target was detected");
    snap = env_->Snapshot(false);
    if (!snap.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(snap.status().message()));
    NoteRobot(*snap);
    if (known_map) visited_places_.insert(NearestPlace(snap->place_map, snap->robot_x_m, snap->robot_y_m));
    if (here(*snap)) continue;
    if (Confirm()) return Finish(avs::v1::SEARCH_STATE_FOUND, "the target was detected");
    if (unconfirmed_dead_end > 0 && StillThere(unconfirmed_dead_end)) env_->ReportDeadEnd(unconfirmed_dead_end);
    unconfirmed_dead_end = 0;
    snap = env_->Snapshot(false);
    if (!snap.ok()) return Finish(avs::v1::SEARCH_STATE_FAILED, std::string(snap.status().message()));
    // Then the nearest placeholder (straight-line distance: no semantics, no travel model)
    // or, on a known map, the nearest room not visited yet, whichever is nearer.
    double best = 0;
    const avs::v1::Placeholder* next = NearestPlaceholder(*snap, ExcludedPlaceholders(snap->place_map), &best);
    if (known_map) {
      double room_d = 0;
      int64_t room = -1;
      const avs::v1::Place* place =
          NearestUnvisitedRoomPlace(*snap, visited_places_, abandoned_rooms_, &room, &room_d);
      if (place != nullptr && (next == nullptr || room_d < best)) {
        const int64_t place_id = static_cast<int64_t>(place->id());
        EmitNote(absl::StrFormat("%s: going to room %d of the known map, not visited yet (place %d, %.1f m)", name,
                                 room, place_id, room_d));
        EmitAction(avs::v1::ACTION_TYPE_MOVE, static_cast<uint64_t>(place_id), 0,
                   avs::v1::COMMAND_OUTCOME_UNSPECIFIED);
        const Drive d = DriveTo(place->pose().x(), place->pose().y(), std::nullopt);
        if (d == Drive::kReached) {
          visited_places_.insert(place_id);  // no second drive there, whatever room the robot ends up in
          failures = 0;
        } else if (d != Drive::kEnded) {
          abandoned_rooms_.insert(room);
          if (++failures >= options_.max_consecutive_failures) {
            return Finish(avs::v1::SEARCH_STATE_FAILED, absl::StrCat(failures, " destinations in a row unreachable"));
          }
        }
        continue;
      }
    }
    if (next == nullptr) {
      return Finish(avs::v1::SEARCH_STATE_EXHAUSTED, known_map ? "no placeholder and no unvisited room left"
                                                               : "no placeholder left");
    }
    NoteExplore(*next);
    const int64_t id = static_cast<int64_t>(next->id());
    EmitNote(absl::StrFormat("%s: exploring the nearest placeholder %d (%.1f m)", name, id, best));
    EmitAction(avs::v1::ACTION_TYPE_EXPLORE, static_cast<uint64_t>(id), 0, avs::v1::COMMAND_OUTCOME_UNSPECIFIED);
    const Drive d = DriveTo(next->pose().x(), next->pose().y(), std::nullopt);
    if (d != Drive::kReached && d != Drive::kEnded) {
      abandoned_placeholders_.push_back(id);
      if (++failures >= options_.max_consecutive_failures) {
        return Finish(avs::v1::SEARCH_STATE_FAILED, absl::StrCat(failures, " placeholders in a row unreachable"));
      }
    } else {
      failures = 0;
      // Reached and still open where the robot stands: driving there again would change
      // nothing (the next step looks around here anyway, and what it opens up gets new ids).
      if (d == Drive::kReached && StillThere(id)) {
        abandoned_placeholders_.push_back(id);
        unconfirmed_dead_end = id;
        EmitNote(absl::StrCat(name, ": placeholder ", id, " stays open with the robot at it, dropped"));
      }
    }
  }
  return Finish(avs::v1::SEARCH_STATE_FAILED, absl::StrCat("no end after ", options_.max_decisions, " decisions"));
}

SearchOutcome SearchExecutive::RunUninformed() {
  // Search the room the robot is in, if it has not been searched yet; then explore.
  return ExploreLoop("uninformed", [this](const WorldSnapshot& snap) {
    const int64_t room = RobotRoom(snap);
    if (room <= 0 || rooms_[room].exhausted) return false;
    EmitNote(absl::StrCat("uninformed: searching room ", room, ", the room the robot is in"));
    if (LookAround() == Drive::kEnded) return true;
    absl::StatusOr<WorldSnapshot> after = env_->Snapshot(true);
    absl::Status s = after.ok() ? CalculateViews(room, *after) : after.status();
    if (!s.ok()) EmitNote(absl::StrCat("CALCULATEVIEWS room ", room, " failed: ", s.message()));
    (void)SearchRoom(room, /*planner=*/nullptr);
    rooms_[room].exhausted = true;
    return true;
  });
}

SearchOutcome SearchExecutive::RunFrontier() {
  // Look around wherever the robot gets to: PROCESSVIEW at four headings (the camera's 45°
  // out to 2 m each); then on to the nearest frontier.
  return ExploreLoop("frontier", [this](const WorldSnapshot& snap) {
    for (int k = 0; k < 4 && !Found() && !env_->Ended(); ++k) {
      views::View v;
      v.x_m = snap.robot_x_m;
      v.y_m = snap.robot_y_m;
      v.yaw_rad = Wrap(snap.robot_yaw_rad + k * kPi / 2);
      v.tilt_rad = -0.3;
      absl::StatusOr<bool> seen = ProcessView(v, next_view_id_++);
      // As in SearchRoom: a view the robot did not process says why.
      if (!seen.ok() && seen.status().code() != absl::StatusCode::kCancelled) {
        EmitNote(std::string(seen.status().message()));
      }
    }
    return false;
  });
}

}  // namespace avs::offboard::executive
