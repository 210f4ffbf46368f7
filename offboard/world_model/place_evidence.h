// The place properties of paper §VI-B for the semantic model: for every place, the laser scans
// taken there (shape, size) and the appearance descriptors of the camera images taken there
// (appearance) go through the trained classifiers (offboard/place_properties), and the
// classifiers' probabilities become the place's soft evidence in the chain graph
// (semantics::PlaceEvidence) and its avs.v1.PlaceProperties.
//
// What is kept per place (bounded): up to max_scans_per_place scans, a new one only if its
// heading differs from every kept one by at least min_heading_change_rad (a turn on the spot
// completes the picture of the room; a robot driving through adds one scan); and the newest
// max_descriptors_per_place descriptors ("confidences are accumulated across all views
// acquired within a place", §VI-B — here the descriptors are averaged, then classified).
// A place's classification is recomputed only when its inputs changed.
//
// Pure; not thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "avs/v1/map.pb.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/classifier.h"
#include "offboard/semantics/place_map_description.h"

namespace avs::offboard::world_model {

struct PlaceEvidenceOptions {
  int max_scans_per_place = 3;
  double min_heading_change_rad = 1.0;
  int max_descriptors_per_place = 6;
  // Observations farther than this from the place they are filed under are dropped.
  double max_distance_m = 0.6;
};

class PlaceEvidenceTracker {
 public:
  PlaceEvidenceTracker(place_properties::PlaceClassifiers classifiers, const knowledge::Knowledge& knowledge,
                       PlaceEvidenceOptions options = {});

  // A scan taken at X_map_base near place `place_id` at `place_xy`.
  void AddScan(int64_t place_id, mapping::Vec2 place_xy, const mapping::Pose2& X_map_base,
               const mapping::LaserScanSample& scan);
  void AddDescriptor(int64_t place_id, mapping::Vec2 place_xy, const mapping::Vec2& robot_xy,
                     const place_properties::AppearanceDescriptor& descriptor);

  // The place's evidence in the knowledge's class order (empty vectors: not observed), and its
  // class probabilities. nullopt if nothing was observed there.
  absl::StatusOr<std::optional<semantics::PlaceEvidence>> Evidence(int64_t place_id);
  absl::StatusOr<std::optional<place_properties::PlacePropertyProbabilities>> Properties(int64_t place_id);

  int scans(int64_t place_id) const;
  int descriptors(int64_t place_id) const;

 private:
  struct Record {
    mapping::Vec2 xy;
    std::vector<place_properties::PlaceScan> scans;
    std::deque<place_properties::AppearanceDescriptor> descriptors;
    bool dirty = true;
    std::optional<place_properties::PlacePropertyProbabilities> properties;
    std::optional<semantics::PlaceEvidence> evidence;
  };
  absl::Status Refresh(int64_t place_id, Record& record);

  place_properties::PlaceClassifiers classifiers_;
  std::array<std::vector<std::string>, knowledge::kNumProperties> classes_;
  PlaceEvidenceOptions options_;
  std::map<int64_t, Record> places_;
};

}  // namespace avs::offboard::world_model
