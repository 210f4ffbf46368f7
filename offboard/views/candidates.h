// Candidate views for CALCULATEVIEWS (paper §VII-A: "the set of candidate viewpoints is
// determined by randomly sampling the reachable space"): camera positions drawn uniformly from
// the room polygon where the caller's 2-D predicate says the robot can stand, each combined with
// every pan (evenly spaced headings) and every tilt, at the camera's height.
//
// The reachability predicate comes from the 2-D map (free, inflated by the robot's radius,
// connected to the robot); this module does not depend on the mapping library. Deterministic for
// a given seed (std::mt19937_64, no clock).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/views/view_geometry.h"

namespace avs::offboard::views {

// True if the robot can stand at (x, y) in the map frame and reach it.
using ReachableFn = std::function<bool(double x_m, double y_m)>;

struct CandidateOptions {
  int num_positions = 42;                             // sampled camera positions
  int num_pans = 8;                                   // headings per position, 2π / num_pans apart (45° = HFOV)
  std::vector<double> tilts_rad = {-0.6, -0.3, 0.0};  // per heading; positive up
  double camera_height_m = 1.4;                       // DESIGN.md §6, the paper's camera at 1.4 m
  double min_separation_m = 0.0;                      // reject positions closer than this to an earlier one
  int max_attempts = 20000;                           // draws before giving up on finding positions
  uint64_t seed = 1;
};

absl::Status ValidateCandidateOptions(const CandidateOptions& options);

// num_positions * num_pans * tilts_rad.size() views, position-major. InvalidArgument for bad
// bounds or options or a null predicate; FailedPrecondition if max_attempts draws found no
// reachable position; fewer positions than asked are returned if some (not all) were found.
absl::StatusOr<std::vector<View>> SampleCandidateViews(const RoomBounds& bounds, const ReachableFn& reachable,
                                                       const CandidateOptions& options = {});

}  // namespace avs::offboard::views
