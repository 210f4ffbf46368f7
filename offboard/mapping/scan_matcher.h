// Scan-to-map pose correction: where is the robot in the map, given a laser scan
// and a predicted pose (the last corrected pose moved by the odometry delta)?
//
// Method, in three steps on a window of the occupancy grid around the prediction:
//  1. Likelihood field (Thrun, Burgard & Fox, "Probabilistic Robotics", §6.4):
//     for every cell the distance d to the nearest surface, truncated at
//     max_distance_m, and the per-point likelihood s = exp(−d² / 2σ²). The
//     nearest occupied cell comes from an exact Euclidean feature transform
//     (distance_transform.h); the distance is measured to its surfel — a short
//     segment through the cell's mean hit position (occupancy_grid.h) along the
//     line of the neighbouring cells' means (a point where they are not on a
//     line) — so walls are placed to a fraction of a cell, and the field is not
//     scalloped between hits that lie a cell or more apart.
//  2. Correlative search (Olson, "Real-time correlative scan matching", ICRA 2009)
//     over a window of translations (linear_window_m, one-cell steps) and
//     rotations (angular_window_rad, steps of acos(1 − r²/2d_max²), Hess et al.
//     eq. 7) for the pose maximising Σ s, found exactly with branch and bound over
//     a multi-resolution pyramid of max-filtered likelihood grids (Hess, Kohler,
//     Rapp & Andor, "Real-Time Loop Closure in 2D LIDAR SLAM", ICRA 2016, §V and
//     Algorithm 3: the level-h grid holds the maximum over 2^h × 2^h cells, so a
//     coarse score bounds every finer pose below it).
//  3. Gauss–Newton refinement (Levenberg–Marquardt damped) of the distance
//     residuals d(T·p_i) under a Huber loss on the bicubically (Catmull–Rom)
//     interpolated distance field — scan-to-distance-transform registration
//     (Fitzgibbon, "Robust registration of 2D and 3D point sets", IVC 2003) and
//     the smoothed-map Gauss–Newton of Hector SLAM (Kohlbrecher et al., SSRR
//     2011, §IV-A) — with a prior towards the prediction that keeps degenerate
//     directions (a long corridor) where odometry put them. It runs from the
//     search's best pose and from the prediction and keeps the lower cost: along
//     a corridor the field has ripples a cell apart, and the prior, not the
//     search's tie-breaking, should choose between them. (Point-to-line
//     residuals against the surfels, as in Censi's PL-ICP, were tried: their
//     Hessian is better conditioned, but nearest-surfel correspondences drag
//     the pose along walls, and the 100 m drive drifted 2–3× further.)
//
// Points: one return per cell of the base frame (so dense returns near the
// robot do not outweigh distant structure), and of those only the ones that at
// the prediction fall on observed cells and not past the mapped end of a wall
// (along it), as one fixed set for all three steps. The map says nothing about
// the others: they are mostly returns from surfaces the map has not seen yet.
// Counting points as they enter or leave the explored part, or measuring
// returns on a wall's unseen continuation to its last mapped piece, would favour
// poses that push returns back into mapped space — in a corridor, where the map
// ends where the previous scans ended, the robot would lag behind itself.
//
// Acceptance: the score is the mean likelihood s of those points. A match is
// rejected (the prediction is returned) if the score is below min_score; it is
// skipped if fewer than min_points points fall on observed cells (the map does
// not overlap the scan yet).
//
// Not thread-safe (owns scratch buffers); use one per mapper. Pure: no clock.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/mapping/distance_transform.h"
#include "offboard/mapping/geometry.h"
#include "offboard/mapping/occupancy_grid.h"

namespace avs::offboard::mapping {

struct ScanMatcherOptions {
  // Correlative search window around the prediction (half widths).
  double linear_window_m = 0.2;
  double angular_window_rad = 5.0 * std::numbers::pi / 180.0;
  // Levels of the branch-and-bound pyramid above the grid's resolution.
  int branch_depth = 3;
  // Likelihood field: σ of the per-point Gaussian and the distance at which the
  // field is truncated.
  double score_sigma_m = 0.05;
  double max_distance_m = 0.3;
  // Acceptance (see the header comment).
  double min_score = 0.6;
  int min_points = 30;
  // Returns farther than this are not matched.
  double max_range_m = std::numeric_limits<double>::infinity();
  // Gauss–Newton refinement.
  bool refine = true;
  int max_iterations = 25;
  double huber_delta_m = 0.05;
  // Weight of the prior towards the prediction, per m² and per rad², relative
  // to one point's squared distance residual — for Match() without an
  // information matrix (the mapper passes one instead).
  double translation_prior_weight = 10.0;
  double rotation_prior_weight = 10.0;
};

absl::Status ValidateScanMatcherOptions(const ScanMatcherOptions& options);

enum class MatchOutcome : uint8_t {
  kMatched,    // pose corrected
  kLowScore,   // best pose scored below min_score: rejected
  kNoOverlap,  // too few points on observed cells: not attempted
};
const char* MatchOutcomeName(MatchOutcome outcome);

struct MatchResult {
  MatchOutcome outcome = MatchOutcome::kNoOverlap;
  // The corrected pose if matched, else the prediction.
  Pose2 X_map_base;
  // Mean likelihood of the matched points (see the header comment) at the
  // returned pose (at the best pose for kLowScore), in [0, 1].
  double score = 0.0;
  int points = 0;             // after range filtering and one-per-cell thinning
  int points_observed = 0;    // of those, the ones matched (observed, not past a wall's end)
  int candidates_scored = 0;  // correlative search effort
  int iterations = 0;         // Gauss–Newton iterations
  // Gauss–Newton Hessian Σ w·JᵀJ of the data term alone at the returned pose
  // (zero unless matched with refinement), in the same units as the prior
  // information: how well the scan pins each direction down (a corridor:
  // hardly along it). It is the curvature of the cost the matcher minimises,
  // which flattens at the optimum (distances are unsigned), so it understates
  // the information a point-to-line model would claim; the mapper's
  // match_residual_stddev_m is tuned against it.
  Matrix3 hessian{};
};

class ScanMatcher {
 public:
  static absl::StatusOr<ScanMatcher> Create(const ScanMatcherOptions& options);

  // `points_base` are laser returns in the base frame; X_map_base_predicted the
  // prior pose. The grid is read only.
  MatchResult Match(const OccupancyGrid& grid, const Pose2& X_map_base_predicted, const std::vector<Vec2>& points_base);
  // The same with the prior given as an information matrix (cost
  // ½·ΔᵀWΔ, Δ = pose − prediction, in units of one point's squared residual)
  // instead of the options' diagonal weights; the mapper derives it from the
  // odometry's uncertainty (mapper.h).
  MatchResult Match(const OccupancyGrid& grid, const Pose2& X_map_base_predicted, const Matrix3& prior_information,
                    const std::vector<Vec2>& points_base);

  const ScanMatcherOptions& options() const { return options_; }
  // How often the likelihood fields were rebuilt (they are reused while the
  // grid's revision does not change and they cover the scan).
  int64_t fields_built() const { return fields_built_; }

 private:
  explicit ScanMatcher(const ScanMatcherOptions& options) : options_(options) {}

  struct Candidate {
    int rotation = 0;
    int dx = 0;
    int dy = 0;
    float score = 0.0f;
  };

  // A piece of surface: a segment of 2·half_length through `mean` along
  // `tangent` (unit), or the point `mean` when half_length is 0.
  struct Surfel {
    Vec2 mean;
    Vec2 tangent{1.0, 0.0};
    double half_length = 0.0;
    // Distance to p; *beyond_end receives how far p lies past the segment's
    // end along it (0 for a point surfel).
    double DistanceTo(Vec2 p, double* beyond_end) const;
  };

  void BuildFields(const OccupancyGrid& grid, CellIndex window_min, int width, int height);
  void BuildSurfels(const OccupancyGrid& grid, CellIndex window_min);
  float ScoreCandidate(int level, const Candidate& c) const;
  Candidate BranchAndBound(int linear_cells);
  // Returns the final cost.
  double Refine(const Pose2& X_prior, const Matrix3& W, Pose2* X, int* iterations, Matrix3* data_hessian) const;
  // Distance (m) and its gradient (per m) at a map point, bicubic.
  double DistanceAt(Vec2 p_map, Vec2* gradient) const;
  // Mean likelihood of points_ at a pose.
  double ScoreAt(const Pose2& X_map_base) const;

  // How much larger than one scan needs the fields are built, so that the
  // following scans (until the next insertion changes the grid) reuse them.
  static constexpr double kFieldCacheMarginM = 1.0;
  struct FieldCache {
    const OccupancyGrid* grid = nullptr;
    uint64_t revision = 0;
    double resolution_m = 0.0;
    CellIndex window_min;
  };

  ScanMatcherOptions options_;
  FieldCache cache_;
  int64_t fields_built_ = 0;
  // Per-match state.
  std::vector<Vec2> points_;
  double resolution_m_ = 0.05;
  Vec2 window_origin_m_;  // map position of the window's cell (0, 0) corner
  int width_ = 0;
  int height_ = 0;
  std::vector<float> distance_m_;                 // truncated distance field
  std::vector<std::vector<float>> score_levels_;  // level h: max over 2^h × 2^h cells
  std::vector<uint8_t> source_;
  std::vector<float> squared_;
  std::vector<int> nearest_;
  std::vector<Vec2> means_;          // hit means of the window's occupied cells
  std::vector<Surfel> surfels_;      // per occupied window cell
  std::vector<uint8_t> beyond_end_;  // nearest surface is a wall that ends before this cell
  DistanceTransform transform_;
  // Branch and bound: rotated point cells per rotation.
  double angle_step_rad_ = 0.0;
  int rotations_ = 0;                            // per side
  std::vector<std::vector<int>> rotated_cells_;  // rotation → (x0, y0, x1, y1, …)
  int candidates_scored_ = 0;
};

}  // namespace avs::offboard::mapping
