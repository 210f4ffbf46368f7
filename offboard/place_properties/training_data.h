// Labelled places from generated worlds, for training and evaluating the place-property
// classifiers (avs-train-place-classifiers and the tests; not part of avs::place_properties,
// which does not link the simulator).
//
// For each world seed: a floor from the world generator (tools/sim/worldgen; layout cycling
// double_loaded, l_shaped, two_corridors_lobby with the seed, 6–20 rooms, all doors open,
// appearance varied; the category mix below), then in every room `places_per_room` places at uniformly random points
// of the room where a disc of clearance_m (0.35 m: the robot's 0.25 m plus the margin the
// generator keeps drivable) touches nothing from the floor to 1.5 m — so every place is one
// the robot can stand on and reach. At each place, with the robot at a random heading θ:
//   - two laser scans (tools/sim/world LaserSim, the Hokuyo model: 240°, 0.36°, 5.6 m, 1 cm
//     noise) at θ and θ + π — the single scan is what the robot sees passing through, the pair
//     covers the full turn;
//   - views_per_place RGB images (tools/sim/render, 640×480, 45° HFOV, camera at 1.4 m; each
//     view at its own random heading and a tilt of 0–15° down), each reduced to its
//     appearance descriptor (onboard/perception).
// Labels are the place's room's classes by offboard/knowledge/annotate.h, exactly as
// avs-learn-knowledge annotates rooms: shape from the outline, size from the area, appearance
// from the category whose default look is nearest to the room's look (the world's overrides
// applied), as indices into the knowledge's class lists.
//
// Randomness from worldgen::Rng streams of the world seed: a seed gives the same places,
// scans and images on every run.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/appearance_features.h"
#include "offboard/place_properties/scan_features.h"
#include "offboard/place_properties/trainer.h"
#include "tools/sim/world/geometry2d.h"

namespace avs::offboard::place_properties {

struct DatasetOptions {
  uint64_t first_seed = 1;
  int worlds = 1;
  int places_per_room = 4;
  int views_per_place = 3;
  double clearance_m = 0.35;
  bool render = true;  // false: no images (appearance samples empty), much faster
  // Training floors: every category but offices gets rooms / 7 rooms (at least 1), offices the
  // rest, instead of the generator's office-heavy default mix — more samples of the rare
  // classes. The classifiers' calibration is class-balanced, so this costs nothing in
  // calibration; held-out floors keep the default mix (the floors the robot will meet).
  bool enrich_categories = false;
};

struct PlaceSample {
  int world = 0;  // index of the world in the dataset (the CV group)
  uint64_t seed = 0;
  std::string world_name;
  std::string room_id;
  std::string category;      // the room's category name
  sim::Pose2 X_map_base;     // the robot at the place (heading of the first scan)
  std::array<int, knowledge::kNumProperties> label{};  // class index per property
  ScanFeaturesInput one_scan;   // the scan at θ
  ScanFeaturesInput two_scans;  // the scans at θ and θ + π
  std::vector<AppearanceDescriptor> views;
};

struct Dataset {
  std::vector<PlaceSample> places;
  int rooms = 0;
};

// InvalidArgument for bad options (worlds < 1, places or views < 1 / < 0, clearance
// outside [0.25, 1]), or a knowledge whose class lists lack a class the annotation rules
// produce; Internal if the generator, renderer or descriptor fail.
absl::StatusOr<Dataset> GenerateDataset(const DatasetOptions& options, const knowledge::Knowledge& knowledge);

// Per property, the labelled feature vectors of the places: for shape and size one sample
// from the single scan (kSingle) and one from the pair (kFull); for appearance one from the
// first view alone (kSingle) and one from the mean of all views (kFull; none without views,
// and only one sample if there is one view). Groups are the world indices.
enum class Variants { kSingle, kFull, kBoth };
struct PropertySamples {
  std::array<LabelledSamples, knowledge::kNumProperties> property;
};
absl::StatusOr<PropertySamples> ToSamples(const std::vector<PlaceSample>& places, Variants variants = Variants::kBoth);

}  // namespace avs::offboard::place_properties
