#include "offboard/views/candidates.h"

#include <cmath>
#include <random>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::views {

absl::Status ValidateCandidateOptions(const CandidateOptions& o) {
  if (o.num_positions <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("candidates: num_positions must be > 0, got ", o.num_positions));
  }
  if (o.num_pans <= 0)
    return absl::InvalidArgumentError(absl::StrCat("candidates: num_pans must be > 0, got ", o.num_pans));
  if (o.tilts_rad.empty()) return absl::InvalidArgumentError("candidates: tilts_rad is empty");
  for (double t : o.tilts_rad) {
    if (!std::isfinite(t) || std::abs(t) >= 0.5 * kPi) {
      return absl::InvalidArgumentError(absl::StrCat("candidates: tilt ", t, " rad is not in (-pi/2, pi/2)"));
    }
  }
  if (!std::isfinite(o.camera_height_m) || o.camera_height_m <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("candidates: camera_height_m must be > 0, got ", o.camera_height_m));
  }
  if (!std::isfinite(o.min_separation_m) || o.min_separation_m < 0.0) {
    return absl::InvalidArgumentError("candidates: min_separation_m must be finite and >= 0");
  }
  if (o.max_attempts <= 0) return absl::InvalidArgumentError("candidates: max_attempts must be > 0");
  return absl::OkStatus();
}

absl::StatusOr<std::vector<View>> SampleCandidateViews(const RoomBounds& bounds, const ReachableFn& reachable,
                                                       const CandidateOptions& options) {
  AVS_RETURN_IF_ERROR(ValidateRoomBounds(bounds));
  AVS_RETURN_IF_ERROR(ValidateCandidateOptions(options));
  if (!reachable) return absl::InvalidArgumentError("candidates: reachability predicate is null");
  double x0, y0, x1, y1;
  bounds.BoundingBox(&x0, &y0, &x1, &y1);
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1);
  std::vector<Point2> positions;
  const double min_sep_sq = options.min_separation_m * options.min_separation_m;
  for (int attempt = 0; attempt < options.max_attempts && static_cast<int>(positions.size()) < options.num_positions;
       ++attempt) {
    const Point2 p{ux(rng), uy(rng)};
    if (!bounds.ContainsXY(p.x_m, p.y_m) || !reachable(p.x_m, p.y_m)) continue;
    bool too_close = false;
    for (const Point2& q : positions) {
      const double dx = p.x_m - q.x_m, dy = p.y_m - q.y_m;
      if (dx * dx + dy * dy < min_sep_sq) {
        too_close = true;
        break;
      }
    }
    if (!too_close) positions.push_back(p);
  }
  if (positions.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("candidates: no reachable position in the room after ", options.max_attempts, " draws"));
  }
  std::vector<View> views;
  views.reserve(positions.size() * options.num_pans * options.tilts_rad.size());
  for (const Point2& p : positions) {
    for (int k = 0; k < options.num_pans; ++k) {
      const double yaw = -kPi + 2.0 * kPi * k / options.num_pans;
      for (double tilt : options.tilts_rad) views.push_back(View{p.x_m, p.y_m, options.camera_height_m, yaw, tilt});
    }
  }
  return views;
}

}  // namespace avs::offboard::views
