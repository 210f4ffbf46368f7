#include "offboard/views/sensor_update.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::views {

double SensorModel::MissProbability(double distance_m, double max_range_m) const {
  if (distance_m <= near_range_m || max_range_m <= near_range_m) return miss_probability_near;
  const double s = std::clamp((distance_m - near_range_m) / (max_range_m - near_range_m), 0.0, 1.0);
  return miss_probability_near + s * (miss_probability_far - miss_probability_near);
}

absl::Status ValidateSensorModel(const SensorModel& m) {
  for (const auto& [q, name] : {std::pair{m.miss_probability_near, "miss_probability_near"},
                                std::pair{m.miss_probability_far, "miss_probability_far"}}) {
    if (!std::isfinite(q) || q < 0.0 || q > 1.0) {
      return absl::InvalidArgumentError(absl::StrCat("sensor model: ", name, " must be in [0, 1], got ", q));
    }
  }
  if (!std::isfinite(m.near_range_m) || m.near_range_m < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("sensor model: near_range_m must be finite and >= 0, got ", m.near_range_m));
  }
  return absl::OkStatus();
}

absl::StatusOr<MissUpdate> ApplyMissedView(const octomap::OcTree& tree, const View& view, const CameraModel& camera,
                                           const SensorModel& sensor, TargetDistribution* distribution) {
  if (distribution == nullptr) return absl::InvalidArgumentError("missed view: distribution is null");
  AVS_RETURN_IF_ERROR(ValidateSensorModel(sensor));
  AVS_ASSIGN_OR_RETURN(const std::vector<ViewCoverage> coverage,
                       ScoreViews(tree, *distribution, std::span<const View>(&view, 1), camera));
  const std::vector<uint32_t>& covered = coverage.front().targets;
  std::vector<double> miss(covered.size());
  const auto cells = distribution->cells();
  for (size_t k = 0; k < covered.size(); ++k) {
    const octomap::point3d& a = cells[covered[k]].aim_m;
    const double d = std::hypot(a.x() - view.x_m, a.y() - view.y_m, a.z() - view.z_m);
    miss[k] = sensor.MissProbability(d, camera.max_range_m);
  }
  MissUpdate update;
  update.beta_before = distribution->searched_fraction();
  AVS_ASSIGN_OR_RETURN(update.removed_fraction, distribution->ScaleCells(covered, miss));
  update.cells_updated = static_cast<int>(covered.size());
  update.beta = distribution->searched_fraction();
  return update;
}

}  // namespace avs::offboard::views
