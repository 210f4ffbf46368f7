// Updating the room's object distribution after a PROCESSVIEW without a detection (paper §VI-D,
// §VII-A: "we set the probability of the cells covered in this viewpoint to a low value based on
// the sensor model, and update the β parameter accordingly").
//
// Sensor model: the detector misses an object in a covered cell with probability q(d), d the
// distance from the camera to the cell's aim point: q = miss_probability_near up to
// near_range_m, then rising linearly to miss_probability_far at the camera's max range. The
// defaults (0.1 everywhere) are the detector's specification (DESIGN.md §9: recall >= 0.9 within
// 2 m). By Bayes' rule, after a miss each covered cell's probability is multiplied by q(d) and
// the distribution renormalised; the removed share Δ raises the searched fraction,
// β <- 1 - (1 - β)(1 - Δ), which the chain graph uses in eqs. (1)-(2).
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "octomap/OcTree.h"
#include "offboard/views/coverage.h"
#include "offboard/views/target_distribution.h"
#include "offboard/views/view_geometry.h"

namespace avs::offboard::views {

struct SensorModel {
  double miss_probability_near = 0.1;  // false-negative rate within near_range_m, [0, 1]
  double miss_probability_far = 0.1;   // false-negative rate at the camera's max range, [0, 1]
  double near_range_m = 1.0;

  // q(d) for a camera whose detection range ends at max_range_m.
  double MissProbability(double distance_m, double max_range_m) const;
};

absl::Status ValidateSensorModel(const SensorModel& model);

struct MissUpdate {
  int cells_updated = 0;        // covered cells whose weight was scaled
  double removed_fraction = 0;  // Δ: share of the distribution (before the view) removed
  double beta_before = 0;       // searched fraction before and after
  double beta = 0;
};

// Applies the sensor model for `view` (the view actually processed) to `distribution`: the cells
// it covers (coverage.h) are scaled by q(d), the rest renormalised, β updated. Errors as
// ScoreViews and ValidateSensorModel.
absl::StatusOr<MissUpdate> ApplyMissedView(const octomap::OcTree& tree, const View& view, const CameraModel& camera,
                                           const SensorModel& sensor, TargetDistribution* distribution);

}  // namespace avs::offboard::views
