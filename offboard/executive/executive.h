// The search executive (DESIGN.md §3 step 7; paper §VII): runs one object search on one
// robot from start to end — found (a detection of the target confirmed), exhausted (nothing
// left worth searching), cancelled, timed out, or failed — and streams a SearchEvent for every
// decision with its reason, every action's start and end, every detection, and the beliefs.
//
// Strategies (avs.v1.SearchMethod):
//   INFORMED    ours, the paper's: the switching planner (offboard/planner/switching_planner.h).
//               Each plan's first action is executed (a MOVE to the place an EXPLORE starts
//               from is folded into the EXPLORE's drive):
//                 MOVE(a→b)          drive to place b (a grid path, FollowPath);
//                 EXPLORE(h)         drive to placeholder h's approach point (on, if h closes
//                                    on the way: the robot must stand in the new space for
//                                    the place map to make a room of it);
//                 CALCULATEVIEWS(r)  look around (turn in place so the fixed depth camera maps
//                                    the room in 3-D), then CALCULATEVIEWS on the room's
//                                    OctoMap (offboard/views/view_planner.h, eq. 4);
//                 SEARCHOBJECT(r)    the contingent session: the view POMDP orders PROCESSVIEW
//                                    commands (each a planned drive to the view, then the
//                                    view command); after a view without the target the
//                                    covered cells are scaled by the sensor model's miss
//                                    probability and β is updated (offboard/views/
//                                    sensor_update.h); a view the robot could not get to (or
//                                    that failed) observed nothing and leaves the session.
//               The planner replans when an action ends, when an assumption breaks or the map
//               changes while driving (checked every world_poll_s), and after a room search.
//   UNINFORMED  the paper's baseline (§VIII-A): no semantics; every room is searched in the
//               order the robot comes upon it (CALCULATEVIEWS + its views in greedy order),
//               then the nearest placeholder is explored; until none is left.
//   FRONTIER    nearest-frontier exploration: drive to the nearest placeholder, look around
//               there (PROCESSVIEW at four headings), repeat; opportunistic detections count.
//   With a known map (MAP_MODE_KNOWN: the world model starts from a saved map, which has
//   rooms and few or no placeholders) the two baselines also go to the rooms of the map
//   the robot has not stood in yet — the nearest of those rooms' places or the nearest
//   placeholder, whichever is nearer — so the uninformed search goes on "until there are
//   no rooms left that have not been searched" (§VIII-A) and the frontier search looks
//   around in every room.
//
// Every command goes through the SearchEnvironment (the server implements it over the robot's
// session and world model); the executive owns no threads and no sockets. Run() blocks until
// the search ends; Ended() is polled between and during actions so a cancel or a timeout stops
// the robot within world_poll_s.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "avs/v1/command.pb.h"
#include "avs/v1/map.pb.h"
#include "avs/v1/search.pb.h"
#include "octomap/OcTree.h"
#include "offboard/executive/search_world.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/mapping/costmap.h"
#include "offboard/planner/switching_planner.h"
#include "offboard/views/sensor_update.h"
#include "offboard/views/view_planner.h"

namespace avs::offboard::executive {

// What the world model knows now, copied out under its lock.
struct WorldSnapshot {
  avs::v1::PlaceMap place_map;
  double robot_x_m = 0.0, robot_y_m = 0.0, robot_yaw_rad = 0.0;  // map frame
  avs::v1::Transform2D map_to_odom;
  std::shared_ptr<const mapping::Costmap> costmap;  // only when asked for
};

struct RoomGeometry {
  std::shared_ptr<const octomap::OcTree> tree;  // the room's OctoMap (10 cm)
  views::RoomBounds bounds;
};

class SearchEnvironment {
 public:
  virtual ~SearchEnvironment() = default;
  // FAILED_PRECONDITION until the robot's telemetry has built a model.
  virtual absl::StatusOr<WorldSnapshot> Snapshot(bool with_costmap) = 0;
  virtual absl::StatusOr<RoomGeometry> RoomGeometryOf(int64_t room_id) = 0;
  // Sends a command to the robot (id assigned by the session) and waits for its ack:
  // the accepted command's id, or an error (rejected, not connected, no ack).
  virtual absl::StatusOr<uint64_t> Send(avs::v1::Command command) = 0;
  // Waits up to `timeout_s` (on the environment's clock) for the command's result;
  // DEADLINE_EXCEEDED if it has not ended by then.
  virtual absl::StatusOr<avs::v1::CommandResult> WaitResult(uint64_t command_id, double timeout_s) = 0;
  // Seconds on the environment's monotonic clock: wall time on the server, simulated time in
  // the benchmark (which steps the simulation inside WaitResult and Sleep).
  virtual double NowS() = 0;
  virtual void Sleep(double seconds) = 0;
  virtual void Emit(avs::v1::SearchEvent event) = 0;
  // β of a room for the target after views without a detection, for the semantic model
  // (eqs. 1-2: not finding the object is evidence about the room's category).
  virtual void ReportSearchedFraction(int64_t room_id, const std::string& label, double beta) = 0;
  // Placeholder `placeholder_id` leads nowhere: the robot stood at it, looked around, and it
  // stayed open. The world model makes its frontier a dead end (PlaceMap::AddDeadEnd), which
  // a known map saved later keeps, so no later search is sent there either.
  virtual void ReportDeadEnd(int64_t placeholder_id) = 0;
  // True once the search was cancelled or timed out from outside.
  virtual bool Ended() = 0;
};

struct ExecutiveOptions {
  planner::SwitchingPlannerOptions planner;  // planner.search.reward_s is replaced by reward_s
  // R of §VII-B (seconds): what finding the target is worth. About ten times the longest mean
  // search of the paper's experiment (36 min): giving up only pays once nothing plausible is
  // left, and cheap but unlikely plans do not crowd out likely ones (§VII-B).
  double reward_s = 20000.0;
  SearchWorldOptions world;
  views::ViewPlannerOptions views;
  // How a room's p(O) is spread over its OctoMap (target_distribution.h): the weights of
  // support surfaces, floor and other occupied cells, and the share unknown_mass_fraction of
  // the mass on the room's cells the depth camera has not seen yet.
  views::DistributionOptions distribution;
  views::SensorModel sensor;
  double drive_speed_mps = 0.4;
  double goal_tolerance_m = 0.3;
  // Drives follow the planned path's legs sampled at most this far apart (up to
  // max_path_waypoints: the link's FollowPath limit is 256). The robot's pure pursuit aims at
  // the first waypoint a lookahead (0.5 m) away: given only the corners it turns for the next
  // corner half a metre early and cuts every corner by up to the lookahead — in a doorway,
  // into the jamb, where its obstacle avoidance holds it (BLOCKED). Sampled legs keep it on the
  // planned path, whose clearance the costmap's inflation chose.
  double path_waypoint_spacing_m = 0.1;
  int max_path_waypoints = 250;
  // PROCESSVIEW (§VII-A: move to the viewpoint, then detect). The robot's own drive to a view
  // is a straight line; where that line passes closer than view_line_clearance_m to what the
  // costmap holds (a chair between two views), the executive drives there first on a planned
  // path, to within view_goal_tolerance_m (the robot's goal tolerance, firmware_config
  // control.goal_tolerance_m), so that the view command itself has at most a turn left to do.
  // view_line_clearance_m: the robot's obstacle avoidance keeps robot_radius + safety_margin
  // (0.25 + 0.1 m) from laser returns, which lie up to half a cell diagonal (0.035 m) nearer than
  // the occupied cells' centres the costmap measures from; less and it stops the robot short
  // (BLOCKED). A clear line is driven as the robot does it, without a planned path.
  double view_goal_tolerance_m = 0.15;
  double view_line_clearance_m = 0.4;
  // Views are only placed where the robot keeps this much room to the nearest obstacle: its
  // radius plus the onboard safety margin (firmware_config: 0.25 + 0.1 m) plus slack, or the
  // robot's own obstacle avoidance would stop it short of the view (BLOCKED).
  double view_clearance_m = 0.5;
  double detection_min_confidence = 0.5;
  // A detection of the target is a candidate until a second view confirms it: the robot
  // looks at it again from confirm_distance_m (or from where it stands, if the way there
  // is not clear) and the search is FOUND only if that view detects the target within
  // confirm_radius_m of the candidate. What a second viewpoint rarely repeats: an ORB
  // match on something else (a homography that happens to fit), and a true detection
  // placed wrongly because the map→odom correction the view was sent with no longer held
  // at the capture (on three_rooms, odometry drifting while the body was pressed against
  // a table put the box 4.1 m from where it was). The object itself survives it, within
  // the detector's recall. A place whose candidates failed
  // confirm_attempts_per_location times gives no more candidates (no more views aimed at
  // it). Off: the first detection is the find.
  bool confirm_detections = true;
  double confirm_distance_m = 1.2;
  double confirm_radius_m = 0.5;
  int confirm_attempts_per_location = 2;
  // The second view need not be the aimed one: with confirm_by_agreement, a view's detection
  // within confirm_radius_m of one an earlier view made from at least confirm_min_baseline_m
  // away (camera positions; turning on the spot is one viewpoint, from which a look-alike
  // repeats) is the find too, whether or not an aimed view missed the target in between, and
  // also at a place that gives no more candidates. Why: the detector's recall on a small
  // target seen the way a search's views see it is far below its recall facing the target
  // (detector_benchmark's in-situ set, targets placed in cas_floor and seen from all sides
  // at 1.2-2 m: stapler 0.50, mug 0.74, cereal box 0.98, against 0.91-1.0 facing them on
  // the lab table), so an aimed view that misses is weak evidence against a detection; two
  // viewpoints placing it together are what the rule asks for, and the detector's false
  // detections are 0 % of that set's frames and of the negative views.
  bool confirm_by_agreement = true;
  double confirm_min_baseline_m = 0.3;
  // A room's views are planned on its 3-D map as it is at CALCULATEVIEWS; the robot maps
  // more of the room while it takes them (a desk behind the one it came in by). When they
  // are all processed without the target and β, the searched fraction over the room's map
  // as it is then (every processed view's miss applied to a fresh distribution), lies
  // regrown_beta_drop or more below β over the map the views were planned on, the room is
  // not exhausted: it is open to a new CALCULATEVIEWS round, whose distribution starts with
  // those misses applied. At most max_view_rounds rounds per room. The informed search only:
  // the uninformed baseline searches each room once, as the paper's (§VIII-A).
  int max_view_rounds = 3;
  double regrown_beta_drop = 0.1;
  double detector_recall = 0.9;  // p(detect | in view): the POMDP's detection probability
  // p(detect | in view) for a target label where it is not detector_recall (e.g. as measured in
  // situ: detector_benchmark's detector_recall_in_situ_<label>). A search for that label plans
  // with it (the POMDP, a room's success probability) and updates the room's distribution after
  // a miss with a sensor model that misses with 1 − it at every distance (replacing `sensor`'s
  // miss probabilities). Values in (0, 1].
  std::map<std::string, double> target_recall;
  double view_process_s = 5.0;   // pan/tilt, settle, capture, detect at a view
  double turn_rate_radps = 0.8;  // for travel times between views
  int look_around_turns = 3;     // CALCULATEVIEWS: turns of 2π / turns in place first
  // EXPLORE: a placeholder still open after the robot reached it and looked around, its
  // approach point still within this of the robot, leads nowhere and is dropped.
  double frontier_stuck_m = 0.5;
  // A frontier whose placeholder comes back with a new id after the robot went for it (its
  // reachability flips with the robot's side of a passage the costmap calls too narrow) is
  // gone for at most this many distinct placeholders explored within explore_location_m of
  // one another; then placeholders there are left out (no livelock between two places).
  int explore_attempts_per_location = 3;
  double explore_location_m = 1.0;
  double world_poll_s = 0.5;     // during an action: cancel check and world update
  double wait_for_map_s = 20.0;  // at the start: wait this long for the first place
  int max_consecutive_failures = 4;
  int max_decisions = 400;
};

// The outcome of Run().
struct SearchOutcome {
  avs::v1::SearchState state = avs::v1::SEARCH_STATE_FAILED;
  std::string reason;
  std::optional<avs::v1::Detection> found;
  int decisions = 0;
  int views = 0;
  double trajectory_m = 0.0;
};

class SearchExecutive {
 public:
  SearchExecutive(avs::v1::Search search, knowledge::Knowledge knowledge, SearchEnvironment* env,
                  ExecutiveOptions options = {});

  // Runs the search to its end (blocking). The caller records the terminal state.
  SearchOutcome Run();
  // An opportunistic detection from the robot's telemetry (any thread).
  void OnDetection(const avs::v1::Detection& detection);

  // Progress so far (any thread).
  int decisions() const;
  int views() const;
  double trajectory_m() const;

 private:
  enum class Drive { kReached, kFailed, kEnded, kPreempted };
  struct RoomViews {
    std::vector<views::View> views;  // in the greedy order
    std::vector<double> gains;       // share of the distribution each covers first
    std::shared_ptr<const octomap::OcTree> tree;
    std::optional<views::TargetDistribution> distribution;
    double covered_fraction = 0.0;
  };

  SearchOutcome RunInformed();
  SearchOutcome RunUninformed();
  SearchOutcome RunFrontier();
  // The baselines' loop: `here` acts where the robot is (true: look again), else the
  // nearest placeholder is explored; until none is left.
  SearchOutcome ExploreLoop(const std::string& name, const std::function<bool(const WorldSnapshot&)>& here);

  absl::StatusOr<WorldSnapshot> WaitForMap();
  absl::StatusOr<planner::ObjectSearchWorld> BuildWorld(const WorldSnapshot& snap) const;
  // Drives to (x, y) (yaw: turn to it there) on a path planned over the costmap, to within
  // `tolerance_m` (negative: goal_tolerance_m). `poll` is called every world_poll_s with a
  // fresh snapshot; returning true preempts the drive.
  // A drive the robot reports BLOCKED is retried once after Unstick().
  Drive DriveTo(double x, double y, std::optional<double> yaw,
                const std::function<bool(const WorldSnapshot&)>& poll = nullptr, bool retry_blocked = true,
                double tolerance_m = -1.0);
  // Drives a short way into open space (clearance view_clearance_m).
  Drive Unstick();
  Drive RunCommand(avs::v1::Command command, double timeout_s,
                   const std::function<bool(const WorldSnapshot&)>& poll, avs::v1::CommandResult* result);
  Drive LookAround();
  // After a short wait for the place map's next refresh: whether the placeholder is still
  // open with its approach point within frontier_stuck_m of the robot.
  bool StillThere(int64_t placeholder_id);
  // `snap` must carry the costmap (reachability of the candidate views).
  absl::Status CalculateViews(int64_t room_id, const WorldSnapshot& snap);
  // PROCESSVIEW at a view: a planned drive there if the straight line to it is not clear
  // (view_line_clearance_m), then the view command. A view command the robot's obstacle
  // avoidance ends BLOCKED is tried once more after Unstick() (with a new drive there).
  // True if the target was detected (found_ is set); Cancelled if the search ended;
  // Unavailable if the view was not processed (not reached, or the robot failed it).
  // With `confirming`, the view is Confirm()'s: the target's detections are appended there
  // (no candidate, no confirmation); true if there are any.
  absl::StatusOr<bool> ProcessView(const views::View& view, uint64_t view_id,
                                   std::vector<avs::v1::Detection>* confirming = nullptr);
  // A detection of the target from a view or the robot's stream: the candidate, unless one is
  // already there, the target was found, or the place gave up its candidates.
  // `from`: the view that detected it (null: the robot's stream).
  void OfferCandidate(const avs::v1::Detection& detection, const views::View* from = nullptr);
  // The rejected site within confirm_radius_m of (x, y, z) (map frame), or null; and
  // whether candidates there failed confirm_attempts_per_location times. Both need mu_.
  struct RejectedSite;
  RejectedSite* RejectedSiteAt(double x, double y, double z);
  bool GaveUpAt(double x, double y, double z);
  // confirm_by_agreement: an earlier view's sighting that agrees with this detection (map
  // frame) from a viewpoint confirm_min_baseline_m away, if there is one; else the detection
  // is kept as a sighting from `from`'s camera position. Needs mu_.
  struct Sighting;
  std::optional<Sighting> RecordSighting(const avs::v1::Detection& detection, const views::View& from);
  static std::string AgreementNote(const avs::v1::Detection& detection, const views::View& from,
                                   const Sighting& earlier);
  // A candidate from the robot's stream waits for Confirm() (a drive stops for it).
  bool CandidatePending() const;
  // The candidate, if any, checked with a second view (ExecutiveOptions::confirm_detections);
  // found_ when it holds. True if the target is found.
  bool Confirm();
  // The contingent session over the room's views (`planner` null: the uninformed baseline,
  // every view in the greedy order). True if the target was found.
  absl::StatusOr<bool> SearchRoom(int64_t room_id, planner::SwitchingPlanner* planner);
  void ApplyMiss(int64_t room_id, const views::View& view);
  // The target's distribution over the room's map `geometry` (p: the room's p(O)), with the
  // misses of the views processed there so far applied.
  absl::StatusOr<views::TargetDistribution> RoomDistribution(int64_t room_id, const RoomGeometry& geometry,
                                                             double p) const;
  // The room's views all ended without the target: reopens it for a new CALCULATEVIEWS round
  // if its map grew (max_view_rounds, regrown_beta_drop). True if reopened.
  bool ReopenIfMapGrew(int64_t room_id);
  double RoomTargetProbability(const avs::v1::PlaceMap& map, int64_t room_id) const;

  void EmitDecision(const planner::ReplanResult& result);
  void EmitNote(const std::string& trigger);
  void EmitAction(avs::v1::ActionType type, uint64_t subject, uint64_t command_id,
                  avs::v1::CommandOutcome outcome);
  void EmitBeliefs(const avs::v1::PlaceMap& map);
  void NoteRobot(const WorldSnapshot& snap);
  bool Found() const;
  SearchOutcome Finish(avs::v1::SearchState state, std::string reason);

  const avs::v1::Search search_;
  const knowledge::Knowledge knowledge_;
  SearchEnvironment* const env_;
  const ExecutiveOptions options_;
  // The target's p(detect | in view) and sensor model: options_.target_recall's if it has the
  // target label, else options_.detector_recall and options_.sensor.
  double detector_recall_;
  views::SensorModel sensor_;

  std::map<int64_t, RoomRecord> rooms_;
  std::map<int64_t, RoomViews> room_views_;
  // Per room, the views processed without a detection over every CALCULATEVIEWS round, and
  // the rounds so far.
  std::map<int64_t, std::vector<views::View>> missed_views_;
  std::map<int64_t, int> view_rounds_;
  std::vector<int64_t> abandoned_placeholders_;
  // Known map: places the robot stood at (the nearest place at each step of the baselines'
  // loop, and the place driven to); a room with none of them is still to be visited. Rooms
  // whose place could not be reached are left out.
  std::set<int64_t> visited_places_;
  std::set<int64_t> abandoned_rooms_;
  // Where EXPLOREs went (placeholder approach points) and how often (explore_location_m).
  struct ExploreSite {
    double x = 0, y = 0;
    std::vector<uint64_t> placeholder_ids;  // distinct placeholders explored there
  };
  std::vector<ExploreSite> explore_sites_;
  void NoteExplore(const avs::v1::Placeholder& h);
  // abandoned_placeholders_ and the placeholders of `map` at sites explored too often.
  std::vector<int64_t> ExcludedPlaceholders(const avs::v1::PlaceMap& map) const;
  // Placeholder `placeholder_id`, whose approach point was (x, y), is gone from `map` and no
  // other placeholder is within explore_location_m of that point: the frontier there closed
  // (rather than moved on under a new id).
  bool ClosedWhereItWas(const avs::v1::PlaceMap& map, int64_t placeholder_id, double x, double y) const;
  uint64_t last_beliefs_revision_ = 0;
  double last_x_ = 0, last_y_ = 0;
  bool have_last_ = false;
  uint64_t next_view_id_ = 1;

  mutable std::mutex mu_;  // guards the fields below (read by other threads)
  std::optional<avs::v1::Detection> found_;
  std::optional<avs::v1::Detection> candidate_;  // as reported: map frame (views) or odom (stream)
  std::optional<views::View> candidate_view_;     // the view that detected it, if a view did
  struct RejectedSite {
    double x = 0, y = 0, z = 0;
    int count = 0;  // candidates there that the second view did not confirm
  };
  std::vector<RejectedSite> rejected_;
  // Every detection of the target a view made (map frame) and where that view's camera stood
  // (confirm_by_agreement).
  struct Sighting {
    double x = 0, y = 0, z = 0;
    double camera_x = 0, camera_y = 0;
  };
  std::vector<Sighting> sightings_;
  int decisions_ = 0;
  int views_ = 0;
  double trajectory_m_ = 0.0;
};

// The planner's plan as the avs.v1.Plan of a Decision event: assumptions first, then actions.
avs::v1::Plan PlanToProto(const planner::SearchPlan& plan);

}  // namespace avs::offboard::executive
