// One robot's model of the world on the server (DESIGN.md §3 steps 1-4): its
// telemetry goes into the occupancy map with scan-to-map pose correction
// (offboard/mapping), the place map is updated from the grid
// (offboard/place_map), and the chain-graph model (offboard/semantics) turns
// the place map into room-category and object beliefs. The result is an
// avs.v1.PlaceMap for SearchService.GetPlaceMap and the corrections to send
// the robot as map→odom (REP-105).
//
// Depth points go into a 3-D OcTree of the whole floor (depth_map.h: one global
// tree, rooms cropped from it on demand, so rooms may merge and split freely);
// each room's extent on the grid comes from the place map and the occupancy grid
// (room_regions.h: the free space its places reach without crossing a door, plus
// the surfaces around it), refreshed with the place map. RoomOcTree and
// RoomBoundsOf give CALCULATEVIEWS (offboard/views, paper §VI-D, §VII-A) a
// room's 3-D grid and its bounds; ExportOccupancyGrid and ExportOctoMap feed
// SearchService.GetOccupancyGrid / GetOctoMap (map_export.h).
//
// The "known map" condition (paper §VIII; issue 5 item 6, issue 7 item 5): a map
// saved by SaveKnownMap (known_map.h) starts another run through
// CreateWithKnownMap — the grid, the place map's geometry and the 3-D map; beliefs
// start from the priors and are inferred from the new run's observations.
//
// Pure: no gRPC, no threads, no wall clock; time is the robot's telemetry
// stamps (SaveKnownMap and the CreateWithKnownMap that takes a directory touch files). Malformed or out-of-order telemetry is rejected with a Status and
// counted; nothing in the model changes then.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "avs/v1/map.pb.h"
#include "avs/v1/search.pb.h"
#include "avs/v1/telemetry.pb.h"
#include "octomap/OcTree.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/mapper.h"
#include "offboard/place_map/place_map.h"
#include "offboard/semantics/chain_graph_model.h"
#include "offboard/views/view_geometry.h"
#include "offboard/place_properties/classifier.h"
#include "offboard/world_model/depth_map.h"
#include "offboard/world_model/known_map.h"
#include "offboard/world_model/place_evidence.h"
#include "offboard/world_model/room_regions.h"

namespace avs::offboard::world_model {

struct WorldModelOptions {
  mapping::MapperOptions mapper;
  // keep_clear_m: the shipped robot's robot_radius_m + safety_margin_m (firmware_config/robot.yaml).
  mapping::CostmapOptions costmap = {.keep_clear_m = 0.35};
  place_map::PlaceMapOptions place_map;
  // The place map and the beliefs are refreshed at most this often (robot time)...
  double place_map_period_s = 0.5;
  // ... the map's parts (costmap, place map, room regions) too, except while the robot stands
  // still (moved less than place_map_still_m and turned less than place_map_still_rad between
  // refreshes): once it stood place_map_settle_s and they were refreshed after that, they are
  // refreshed only every place_map_max_period_s until it moves (a robot taking views barely
  // changes the grid). The beliefs are refreshed every time.
  double place_map_still_m = 0.02;
  double place_map_still_rad = 0.02;
  double place_map_settle_s = 1.0;
  double place_map_max_period_s = 3.0;
  // A map→odom correction goes to the robot when it moved this much since the last one sent...
  double correction_min_change_m = 0.02;
  // ... and at most this often.
  double correction_period_s = 0.2;
  // The 3-D map from depth points, and the rooms' extents on the grid.
  DepthMapOptions depth;
  RoomRegionOptions room_regions;
  // Heights of a room's cells (RoomBoundsOf, RoomOcTree): the floor's voxel layer
  // up to above the tallest furniture.
  double room_z_min_m = -0.1;
  double room_z_max_m = 2.6;
  // What the laser's one plane (0.3 m up) does not see and the robot's body (up to its
  // mast, 1.5 m) meets: table tops, chair seats, shelves. Cells of the 3-D map occupied
  // between these heights are obstacles of the costmaps (DepthMap::ObstacleCells,
  // costmap.h extra obstacles): planned paths and views keep the robot's radius from
  // them. The floor's voxel layer lies below the lower bound. Off by default: on cas_floor
  // it kept the informed search from all but one collision in six episodes, but changes
  // what the robot sees on its way enough to change the paper's Fig. 11 (d) run (the
  // kitchen taken for an office and searched; tools/bench/RESULTS.md).
  bool depth_obstacles = false;
  double obstacle_min_height_m = 0.15;
  double obstacle_max_height_m = 1.5;
  PlaceEvidenceOptions evidence;
  // Detections of one label closer than this are one object.
  double detection_merge_m = 0.5;
};

// Where the robot starts in a known map (WorldModel::CreateWithKnownMap).
struct KnownMapStart {
  // base_link in the map's frame when the robot's first odometry message arrives. The
  // robot's odom frame may be anywhere: map→odom is X_map_base · X_odom_base⁻¹ then.
  mapping::Pose2 X_map_base;
  // How wrong X_map_base may be. The first scan is matched at X_map_base within the
  // mapper's own window (MapperOptions::matcher); if that fails, within these half
  // widths (the same correlative search, wider), and the start is corrected. 0 and 0:
  // X_map_base is trusted to within the mapper's window.
  double search_radius_m = 1.0;
  double search_yaw_rad = 0.5;
  // Scans tried so before giving up (the robot may start facing what the map lacks).
  int max_attempts = 10;
};
absl::Status ValidateKnownMapStart(const KnownMapStart& start);

enum class StartLocalisation : uint8_t {
  kNone,          // not a known map
  kPending,       // no scan has been localised in the known map yet
  kMapperWindow,  // the first scan matched at the given start
  kWideSearch,    // matched within KnownMapStart's windows: the start was corrected
  kFailed,        // none of the first max_attempts scans matched: the given start stands
};

struct WorldModelStats {
  uint64_t odometry = 0;
  uint64_t scans = 0;
  uint64_t scans_matched = 0;
  uint64_t rejected = 0;  // malformed, non-finite or out-of-order
  uint64_t place_map_updates = 0;  // the map parts refreshed (see place_map_min_motion_m)
  // ... of which the room regions were those of the previous refresh: the grid's cell
  // states and the place map were the same, so they were kept rather than recomputed.
  uint64_t room_regions_reused = 0;
  uint64_t refreshes = 0;          // beliefs and snapshot refreshed: the snapshot's revision
  uint64_t depth_frames = 0;             // accepted (see depth_map().stats() for more)
  uint64_t depth_frames_integrated = 0;  // passed the motion filter
  std::string last_error;
  // Known map only: how the start was localised and how far it was corrected.
  StartLocalisation start_localisation = StartLocalisation::kNone;
  double start_correction_m = 0.0;
  double start_correction_rad = 0.0;
};

class WorldModel {
 public:
  // With `classifiers`, each place's laser scans and the appearance descriptors of the
  // images taken there are classified (place_evidence.h) and go into the chain graph as the
  // place's shape, size and appearance evidence (§VI-B); without, rooms are categorised by
  // connectivity, priors and detections only.
  static absl::StatusOr<WorldModel> Create(const WorldModelOptions& options, knowledge::Knowledge knowledge,
                                           std::optional<place_properties::PlaceClassifiers> classifiers = {});

  // Starts from a known map (paper §VIII "known map"; known_map.h): the mapper from its
  // grid (scans are matched against it and still update it; the grid's resolution is
  // the map's, its other options options.mapper.grid), the place map from its places,
  // paths, doors and rooms (placeholders are found on the grid's frontiers at the first
  // refresh), the depth map from its 3-D map (at options.depth.octree.resolution_m, else
  // InvalidArgument). Nothing else is carried over: room categories start from the
  // priors and are inferred from this run's observations as with Create. place_map()
  // holds the map's rooms with their prior beliefs at once (stamp 0, before telemetry).
  // `start` says where the robot is (see KnownMapStart; stats().start_localisation
  // reports how the first scans settled it).
  static absl::StatusOr<WorldModel> CreateWithKnownMap(const WorldModelOptions& options, knowledge::Knowledge knowledge,
                                                       std::optional<place_properties::PlaceClassifiers> classifiers,
                                                       KnownMap map, const KnownMapStart& start);
  // The same, loading the archive in `dir` with KnownMapOptionsFor(options) first.
  static absl::StatusOr<WorldModel> CreateWithKnownMap(const WorldModelOptions& options, knowledge::Knowledge knowledge,
                                                       std::optional<place_properties::PlaceClassifiers> classifiers,
                                                       const std::string& dir, const KnownMapStart& start);
  // How CreateWithKnownMap loads an archive for these options.
  static KnownMapOptions KnownMapOptionsFor(const WorldModelOptions& options);

  // Writes the map as a known-map archive into `dir` (known_map.h): the grid, the place
  // map's geometry, the 3-D map if there is one, the newest scan's stamp and the robot's
  // pose. FailedPrecondition before any scan was mapped; Internal if a file cannot be
  // written.
  absl::Status SaveKnownMap(const std::string& dir) const;

  // The search's searched fraction β of a room for a label (eqs. 1-2): the executive reports
  // it after each view without a detection; it takes effect at the next refresh.
  absl::Status SetSearchedFraction(int64_t room_id, const std::string& label, double beta);
  // Placeholder `placeholder_id` leads nowhere: the robot stood at it, looked around and it
  // stayed open. Its frontier becomes a dead end of the place map (PlaceMap::AddDeadEnd; kept
  // in a saved known map), so it is no placeholder from the next refresh on. NotFound if there
  // is no such placeholder now.
  absl::Status MarkDeadEnd(int64_t placeholder_id);
  // Landmark and target detections counted per room and label (distinct instances: within
  // detection_merge_m of one already counted is the same object).
  int Detections(int64_t room_id, const std::string& label) const;

  // Takes one telemetry message. Returns a correction to send to the robot when
  // one is due. Errors (the message is ignored and counted): InvalidArgument for
  // malformed data, OutOfRange for stamps out of order. DepthPoints are
  // validated and integrated as depth_map.h says, placed with the mapper's
  // current map→odom; they never yield a correction.
  absl::StatusOr<std::optional<avs::v1::Transform2D>> Add(const avs::v1::Telemetry& telemetry);

  // The place map with its beliefs, as of the last refresh.
  const avs::v1::PlaceMap& place_map() const { return snapshot_; }
  // The robot's path in the map frame (see PlaceMap.robot_path): a pose every
  // kPathStepM of travel or kPathTurnRad of turning, thinned to at most kPathMaxPoses.
  const std::vector<mapping::Pose2>& robot_path() const { return robot_path_; }
  static constexpr double kPathStepM = 0.1, kPathTurnRad = 0.3;
  static constexpr size_t kPathMaxPoses = 20000;
  const mapping::Mapper& mapper() const { return mapper_; }
  const place_map::PlaceMap& places() const { return places_; }
  const semantics::ChainGraphModel& semantics() const { return semantics_; }
  const WorldModelStats& stats() const { return stats_; }
  const DepthMap& depth_map() const { return depth_; }
  // The whole 3-D map (every room and what no room holds yet); nullptr before
  // the first depth frame.
  const octomap::OcTree* octree() const { return depth_.tree(); }
  // The rooms' extents as of the last place-map refresh (same rooms as place_map()).
  const RoomRegions& room_regions() const { return regions_; }
  // The 3-D map's obstacles as grid cells (obstacle_min_height_m, obstacle_max_height_m;
  // DepthMap::TrackedObstacleCells), for every costmap built on mapper().grid(). Brought
  // up to date where depth frames were integrated since the previous call; the reference
  // stays valid until the next call. Not thread-safe (it fills the cache).
  const std::vector<mapping::CellIndex>& ObstacleCells();

  // Room `room_id`'s 3-D grid: the map's cells in its region and between
  // room_z_min_m and room_z_max_m (DepthMap::CropRoom). nullptr for an unknown
  // room or one with no mapped cell yet. Built on the first call after the map or
  // the rooms changed and cached: the pointer stays valid until the next Add() or
  // the next RoomOcTree() call for the same room after a change. Not thread-safe
  // (it fills the cache), like the rest of the class.
  const octomap::OcTree* RoomOcTree(int64_t room_id) const;
  // The room's bounds for view planning: its region's outline (room_regions.h;
  // a simple polygon, exact at grid resolution) between room_z_min_m and
  // room_z_max_m. NotFound for a room the place map does not have;
  // FailedPrecondition if its region is empty (no free space reached yet).
  absl::StatusOr<views::RoomBounds> RoomBoundsOf(int64_t room_id) const;

  // Exports (map_export.h). The grid cropped to its observed cells, stamped with
  // the newest scan; FailedPrecondition before any scan was mapped.
  absl::StatusOr<avs::v1::OccupancyGrid> ExportOccupancyGrid() const;
  // room_id 0: the whole map; else the room's tree. NotFound for an unknown room;
  // FailedPrecondition when there is no depth data (in the room) yet.
  absl::StatusOr<avs::v1::GetOctoMapResponse> ExportOctoMap(int64_t room_id) const;

 private:
  WorldModel(const WorldModelOptions& options, mapping::Mapper mapper, place_map::PlaceMap places,
             semantics::ChainGraphModel semantics, DepthMap depth, std::optional<PlaceEvidenceTracker> evidence);
  // The place within reach of `p` (PlaceEvidenceOptions::max_distance_m), or nullptr.
  const place_map::Place* PlaceNear(mapping::Vec2 p) const;
  absl::Status AddDetection(const avs::v1::Detection& detection);
  absl::Status AddOdometry(const mapping::OdometrySample& sample);
  void RecordPath(const mapping::Pose2& X_map_base);
  // The place map from the robot's pose (when due: place_map_still_m), then RefreshRegions,
  // and RefreshBeliefs always.
  absl::Status Refresh(double stamp_s);
  // The room regions from the current place map (`costmap`, of the current grid, or null:
  // RoomRegions::Compute).
  void RefreshRegions(const mapping::Costmap* costmap);
  // The semantic model and the snapshot from the current place map and regions.
  void RefreshBeliefs(double stamp_s);
  // Known map: settles the start pose with the first scans (KnownMapStart).
  void LocaliseStart(const mapping::LaserScanSample& scan);
  // A new mapper on the same grid with map→odom X_map_odom, fed the odometry so far.
  absl::Status RestartMapper(const mapping::Pose2& X_map_odom);
  void Snapshot(double stamp_s);

  WorldModelOptions options_;
  mapping::Mapper mapper_;
  place_map::PlaceMap places_;
  semantics::ChainGraphModel semantics_;
  std::optional<semantics::SemanticBeliefs> beliefs_;
  avs::v1::PlaceMap snapshot_;
  double last_refresh_s_ = -1e18;
  double last_geometry_s_ = -1e18;  // the map parts' last refresh
  double still_since_s_ = -1e18;    // the robot stood still since (see place_map_still_m)
  mapping::Pose2 last_refresh_pose_;
  double last_correction_s_ = -1e18;
  mapping::Pose2 last_sent_;
  bool sent_any_ = false;
  WorldModelStats stats_;
  std::optional<double> last_scan_s_;
  DepthMap depth_;
  RoomRegions regions_;
  uint64_t regions_revision_ = 0;
  // What regions_ were computed from (RoomRegions::Compute depends on nothing else):
  // the grid's cell states over its stored box and the place map's rooms, places,
  // doors and placeholders (RegionInputs in world_model.cc).
  std::vector<mapping::CellState> regions_states_;
  mapping::CellBox regions_box_;
  std::vector<double> regions_places_;
  // The costmap of the last map-parts refresh, reused by the next when no cell
  // changed state (Costmap::Build).
  std::optional<mapping::Costmap> last_costmap_;
  // RoomOcTree's cache: a room's crop and the map and region revisions it is of.
  struct CachedRoomTree {
    std::unique_ptr<octomap::OcTree> tree;
    uint64_t depth_revision = 0;
    uint64_t regions_revision = 0;
  };
  mutable std::map<int64_t, CachedRoomTree> room_trees_;
  std::optional<PlaceEvidenceTracker> evidence_;
  // Distinct detected objects (map frame) per label, and β per (room, label).
  std::map<std::string, std::vector<mapping::Vec2>> detected_;
  std::map<std::pair<int64_t, std::string>, double> searched_;
  // Known map: the start until it is settled, and the odometry received meanwhile.
  std::optional<KnownMapStart> known_start_;
  bool start_odometry_seen_ = false;
  int start_attempts_ = 0;
  std::deque<mapping::OdometrySample> start_odometry_;
  std::vector<mapping::Pose2> robot_path_;
};

}  // namespace avs::offboard::world_model
