// Geometric features of the laser scans taken at one place, for the shape and size
// classifiers of the place properties (paper §VI-B: "geometrical room shape and size
// obtained from laser range data"; the features are of the kind of the laser features of the
// multi-modal place classification the paper's property models come from, [41], [1]).
//
// Input: one or more scans (sensor_msgs/LaserScan semantics, as in
// offboard/mapping/laser_scan.h), each with the pose of the robot in the *place frame*
// (the place's position is the origin; the heading is arbitrary). A single 240° Hokuyo scan
// sees two thirds of the turn; two scans with opposite headings, or a robot turning on the
// spot, give the full 360°. Every feature below is invariant to rotations of the place frame.
//
// Beams (REP-117, as offboard/mapping): NaN makes the input invalid; -inf or a range below
// range_min_m is "too close to measure" and the beam is dropped; +inf or a range above
// range_max_m is "no return": the beam counts as *open* and its end point is put at
// range_max_m along the ray (the room goes on at least that far).
//
// The range profile. Beam end points are expressed in the place frame and binned by bearing
// from the origin into kBearingBins bins of 0.5°; each bin keeps its nearest end point (two
// scans seeing the same wall agree; the nearer of two readings is the one free space
// certainly reaches). A bin without a beam is *unobserved*. Runs of unobserved bins up to
// kMaxBridgedGapBins wide are bridged (the polygon goes straight from one observed bin to the
// next); wider runs are closed through the origin (the polygon returns to the place, because
// nothing is known about that sector), so a 240° scan gives a 240° "pie".
//
// The scan polygon: the observed bins' end points in bearing order, plus the origin at every
// wide gap. It is star-shaped from the origin, hence simple and counter-clockwise. Features
// about the room's outline are computed on the polygon of the *closed* profile: a grey-scale
// morphological closing (a max filter then a min filter over kClosingWindowBins bins) of the
// bin distances, which removes narrow inward spikes (chair and table legs, a bin) but keeps
// walls and doorways wider than the window; the clutter features compare the raw polygon with
// it.
//
// Features (ScanFeatures fields; ScanFeatureNames() lists them in vector order):
//   coverage_fraction    observed bins / kBearingBins: 2/3 for one 240° scan, 1 for a full turn.
//   open_fraction        the "max range ratio": observed bins whose nearest beam had no return
//                        / observed bins. High in corridors and big rooms.
//   range_mean_m         mean distance of the observed bins from the origin (raw profile; open
//                        bins at range_max_m).
//   range_std_m          standard deviation of the same.
//   range_max_hit_m      the largest distance of a bin with a return (0 if there is none).
//   area_m2              area of the closed polygon (shoelace).
//   perimeter_m          perimeter of the closed polygon (including the edges to the origin at
//                        wide gaps).
//   compactness          4π·area / perimeter²: 1 for a disc, π/4 for a square seen from its
//                        centre, small for long or ragged outlines.
//   eccentricity         √(1 − λ₂/λ₁), λ₁ ≥ λ₂ the eigenvalues of the covariance of the closed
//                        polygon's area (exact second moments by Green's theorem): 0 for a square
//                        or disc, → 1 for a corridor.
//   major_extent_m       √(12 λ₁): the length of the rectangle with the same second moment along
//                        the principal axis (4 for a 4 m square, 10 for a 10 m corridor).
//   minor_extent_m       √(12 λ₂), the same across it.
//   convexity            area / convex-hull area of the closed polygon (1 if convex).
//   rectangle_aspect     long / short side of the minimum-area rectangle around the closed
//                        profile's end points (not the origin vertices of a partial view;
//                        annotate.h's MinAreaRectangleAspect, the rule the shape labels use for
//                        room outlines).
//   centroid_offset_m    distance from the origin to the closed polygon's centroid: near a wall
//                        versus in the middle of the room.
//   clutter_ratio        area of the raw polygon / area of the closed polygon (≤ 1; low where
//                        furniture legs and clutter break up the view).
//   roughness_m          mean |Δ distance| between neighbouring observed bins (raw profile).
//   jumps_per_turn       neighbouring observed bins whose distances differ by more than
//                        kJumpThresholdM (occlusion edges, doorways), per observed full turn.
//
// Pure functions, thread-safe.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "avs/v1/telemetry.pb.h"
#include "offboard/mapping/geometry.h"
#include "offboard/mapping/laser_scan.h"

namespace avs::offboard::place_properties {

inline constexpr int kBearingBins = 720;  // 0.5° each
inline constexpr int kMaxBridgedGapBins = 6;  // 3°
inline constexpr int kClosingWindowBins = 7;  // 3.5°
inline constexpr double kJumpThresholdM = 0.5;
// Fewer observed bins than this: there is no polygon to speak of (InvalidArgument).
inline constexpr int kMinObservedBins = 8;

// One scan taken at the place: X_place_base is the robot's pose in the place frame when the
// scan was taken (the laser sits at X_place_base * scan.X_base_laser).
struct PlaceScan {
  mapping::Pose2 X_place_base;
  mapping::LaserScanSample scan;
};

struct ScanFeaturesInput {
  std::vector<PlaceScan> scans;
};

inline constexpr int kNumScanFeatures = 17;

struct ScanFeatures {
  double coverage_fraction = 0.0;
  double open_fraction = 0.0;
  double range_mean_m = 0.0;
  double range_std_m = 0.0;
  double range_max_hit_m = 0.0;
  double area_m2 = 0.0;
  double perimeter_m = 0.0;
  double compactness = 0.0;
  double eccentricity = 0.0;
  double major_extent_m = 0.0;
  double minor_extent_m = 0.0;
  double convexity = 0.0;
  double rectangle_aspect = 1.0;
  double centroid_offset_m = 0.0;
  double clutter_ratio = 1.0;
  double roughness_m = 0.0;
  double jumps_per_turn = 0.0;

  // The fields in the order of ScanFeatureNames().
  std::array<double, kNumScanFeatures> AsVector() const;
};

// "coverage_fraction", "open_fraction", ... in AsVector() order (the model files list them so
// that a model trained on other features does not load).
std::vector<std::string> ScanFeatureNames();

// The features of the scans at one place. InvalidArgument if there is no scan, a scan fails
// mapping::ValidateScan (the message names the scan: "scans[1]: laser scan: ranges[3] is
// NaN"), a pose is not finite, or fewer than kMinObservedBins bins are observed.
absl::StatusOr<ScanFeatures> ComputeScanFeatures(const ScanFeaturesInput& input);

// The scan polygon (closed profile) that the outline features are computed on, in the place
// frame, counter-clockwise; exposed for tests and pictures. Same errors.
absl::StatusOr<std::vector<mapping::Vec2>> ScanPolygon(const ScanFeaturesInput& input);

// An avs.v1.LaserScan as a mapping::LaserScanSample (sensor pose, angles, ranges, stamp in
// seconds), validated. InvalidArgument as ValidateScan.
absl::StatusOr<mapping::LaserScanSample> ScanFromProto(const avs::v1::LaserScan& msg);

}  // namespace avs::offboard::place_properties
