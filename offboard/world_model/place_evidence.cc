#include "offboard/world_model/place_evidence.h"

#include <cmath>

namespace avs::offboard::world_model {
namespace {

double Dist(mapping::Vec2 a, mapping::Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

PlaceEvidenceTracker::PlaceEvidenceTracker(place_properties::PlaceClassifiers classifiers,
                                           const knowledge::Knowledge& knowledge, PlaceEvidenceOptions options)
    : classifiers_(std::move(classifiers)), options_(options) {
  for (int p = 0; p < knowledge::kNumProperties; ++p) classes_[p] = knowledge.properties[p].classes;
}

void PlaceEvidenceTracker::AddScan(int64_t place_id, mapping::Vec2 place_xy, const mapping::Pose2& X_map_base,
                                   const mapping::LaserScanSample& scan) {
  if (Dist(place_xy, X_map_base.p) > options_.max_distance_m) return;
  Record& r = places_[place_id];
  r.xy = place_xy;
  if (static_cast<int>(r.scans.size()) >= options_.max_scans_per_place) return;
  for (const place_properties::PlaceScan& kept : r.scans) {
    // Headings of the kept scans, in the map frame (X_place_base has the place's axes).
    if (std::abs(std::remainder(kept.X_place_base.yaw_rad - X_map_base.yaw_rad, 2 * M_PI)) <
        options_.min_heading_change_rad) {
      return;
    }
  }
  place_properties::PlaceScan s;
  s.X_place_base = {{X_map_base.p.x - place_xy.x, X_map_base.p.y - place_xy.y}, X_map_base.yaw_rad};
  s.scan = scan;
  r.scans.push_back(std::move(s));
  r.dirty = true;
}

void PlaceEvidenceTracker::AddDescriptor(int64_t place_id, mapping::Vec2 place_xy, const mapping::Vec2& robot_xy,
                                         const place_properties::AppearanceDescriptor& descriptor) {
  if (Dist(place_xy, robot_xy) > options_.max_distance_m) return;
  Record& r = places_[place_id];
  r.xy = place_xy;
  r.descriptors.push_back(descriptor);
  while (static_cast<int>(r.descriptors.size()) > options_.max_descriptors_per_place) r.descriptors.pop_front();
  r.dirty = true;
}

absl::Status PlaceEvidenceTracker::Refresh(int64_t place_id, Record& r) {
  if (!r.dirty) return absl::OkStatus();
  place_properties::ScanFeaturesInput in;
  in.scans = r.scans;
  const std::vector<place_properties::AppearanceDescriptor> descriptors(r.descriptors.begin(), r.descriptors.end());
  absl::StatusOr<place_properties::PlacePropertyProbabilities> p = classifiers_.Classify(in, descriptors);
  if (!p.ok()) return p.status();
  semantics::PlaceEvidence e;
  e.place_id = place_id;
  absl::StatusOr<std::vector<double>> shape = place_properties::InClassOrder(p->shape, classes_[0]);
  absl::StatusOr<std::vector<double>> size = place_properties::InClassOrder(p->size, classes_[1]);
  absl::StatusOr<std::vector<double>> appearance = place_properties::InClassOrder(p->appearance, classes_[2]);
  if (!shape.ok()) return shape.status();
  if (!size.ok()) return size.status();
  if (!appearance.ok()) return appearance.status();
  e.shape = std::move(*shape);
  e.size = std::move(*size);
  e.appearance = std::move(*appearance);
  r.properties = std::move(*p);
  r.evidence = std::move(e);
  r.dirty = false;
  return absl::OkStatus();
}

absl::StatusOr<std::optional<semantics::PlaceEvidence>> PlaceEvidenceTracker::Evidence(int64_t place_id) {
  auto it = places_.find(place_id);
  if (it == places_.end()) return std::optional<semantics::PlaceEvidence>();
  absl::Status s = Refresh(place_id, it->second);
  if (!s.ok()) return s;
  return it->second.evidence;
}

absl::StatusOr<std::optional<place_properties::PlacePropertyProbabilities>> PlaceEvidenceTracker::Properties(
    int64_t place_id) {
  auto it = places_.find(place_id);
  if (it == places_.end()) return std::optional<place_properties::PlacePropertyProbabilities>();
  absl::Status s = Refresh(place_id, it->second);
  if (!s.ok()) return s;
  return it->second.properties;
}

int PlaceEvidenceTracker::scans(int64_t place_id) const {
  auto it = places_.find(place_id);
  return it == places_.end() ? 0 : static_cast<int>(it->second.scans.size());
}

int PlaceEvidenceTracker::descriptors(int64_t place_id) const {
  auto it = places_.find(place_id);
  return it == places_.end() ? 0 : static_cast<int>(it->second.descriptors.size());
}

}  // namespace avs::offboard::world_model
