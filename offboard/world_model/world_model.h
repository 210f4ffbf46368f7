// One robot's model of the world on the server (DESIGN.md §3 steps 1-4): its
// telemetry goes into the occupancy map with scan-to-map pose correction
// (offboard/mapping), the place map is updated from the grid
// (offboard/place_map), and the chain-graph model (offboard/semantics) turns
// the place map into room-category and object beliefs. The result is an
// avs.v1.PlaceMap for SearchService.GetPlaceMap and the corrections to send
// the robot as map→odom (REP-105).
//
// Pure: no gRPC, no threads, no wall clock; time is the robot's telemetry
// stamps. Malformed or out-of-order telemetry is rejected with a Status and
// counted; nothing in the model changes then.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "avs/v1/map.pb.h"
#include "avs/v1/telemetry.pb.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/mapper.h"
#include "offboard/place_map/place_map.h"
#include "offboard/semantics/chain_graph_model.h"

namespace avs::offboard::world_model {

struct WorldModelOptions {
  mapping::MapperOptions mapper;
  mapping::CostmapOptions costmap;
  place_map::PlaceMapOptions place_map;
  // The place map and the beliefs are refreshed at most this often (robot time).
  double place_map_period_s = 0.5;
  // A map→odom correction goes to the robot when it moved this much since the last one sent...
  double correction_min_change_m = 0.02;
  // ... and at most this often.
  double correction_period_s = 0.2;
};

struct WorldModelStats {
  uint64_t odometry = 0;
  uint64_t scans = 0;
  uint64_t scans_matched = 0;
  uint64_t rejected = 0;  // malformed, non-finite or out-of-order
  uint64_t place_map_updates = 0;
  std::string last_error;
};

class WorldModel {
 public:
  static absl::StatusOr<WorldModel> Create(const WorldModelOptions& options, knowledge::Knowledge knowledge);

  // Takes one telemetry message. Returns a correction to send to the robot when
  // one is due. Errors (the message is ignored and counted): InvalidArgument for
  // malformed data, OutOfRange for stamps out of order.
  absl::StatusOr<std::optional<avs::v1::Transform2D>> Add(const avs::v1::Telemetry& telemetry);

  // The place map with its beliefs, as of the last refresh.
  const avs::v1::PlaceMap& place_map() const { return snapshot_; }
  const mapping::Mapper& mapper() const { return mapper_; }
  const place_map::PlaceMap& places() const { return places_; }
  const semantics::ChainGraphModel& semantics() const { return semantics_; }
  const WorldModelStats& stats() const { return stats_; }

 private:
  WorldModel(const WorldModelOptions& options, mapping::Mapper mapper, place_map::PlaceMap places,
             semantics::ChainGraphModel semantics);
  absl::Status Refresh(double stamp_s);
  void Snapshot(double stamp_s);

  WorldModelOptions options_;
  mapping::Mapper mapper_;
  place_map::PlaceMap places_;
  semantics::ChainGraphModel semantics_;
  std::optional<semantics::SemanticBeliefs> beliefs_;
  avs::v1::PlaceMap snapshot_;
  double last_refresh_s_ = -1e18;
  double last_correction_s_ = -1e18;
  mapping::Pose2 last_sent_;
  bool sent_any_ = false;
  WorldModelStats stats_;
};

}  // namespace avs::offboard::world_model
