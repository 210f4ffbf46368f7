// The object's probability over a room's 3-D space (paper §VI-D, Fig. 5c): the room-level
// probability p(O) from the chain graph is spread over the cells of the room's OcTree that could
// hold the object's centre, and kept up to date as views are processed without a detection.
//
// Weighting (the paper spreads p(O) uniformly over occupied cells; we favour places objects
// actually rest on). Every occupied cell whose centre lies in the room bounds is classified by
// the cell directly above it and the height of its top face:
//   kSupport   cell above known free, top in [support_min_height_m, support_max_height_m]:
//              a table, desk, shelf or counter top.                      weight support_weight
//   kFloor     cell above known free, top below support_min_height_m     weight floor_weight
//   kOther     every other occupied cell (vertical faces, undersides, tops higher than
//              support_max_height_m or under unknown space)              weight other_weight
// The weights are relative, per cell. With the defaults (1, 0.01, 0.002) a typical office room
// puts most of its mass on furniture tops, some on the floor and a little on walls; setting all
// three to 1 gives the paper's uniform spread. Optionally a fixed share unknown_mass_fraction of
// the mass is spread uniformly over the unknown cells (never observed) in the bounds with
// centres from unknown_min_height_m (the floor: nothing rests below it, and no camera sees
// there) up to unknown_max_height_m, for the part of the room the map has not seen; if there
// are no unknown cells that share goes to the occupied cells.
//
// Where an object is looked for: for kSupport and kFloor cells, the object rests on the surface,
// so its visibility is judged at the centre of the free cell above (`aim`); for the others at the
// cell's own centre.
//
// The distribution keeps normalised weights (sum 1 while any mass remains) and the room
// probability separately: a cell's probability is room_probability() * weight. The searched
// fraction β (eq. 1, 2) is the share of the original mass that views without a detection have
// removed: after views with removed shares Δ_k, β = 1 - Π_k (1 - Δ_k).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "octomap/OcTree.h"
#include "offboard/views/view_geometry.h"

namespace avs::offboard::views {

enum class TargetKind : uint8_t { kSupport, kFloor, kOther, kUnknown };
const char* TargetKindName(TargetKind kind);

struct TargetCell {
  octomap::OcTreeKey key;      // the probability-carrying cell (tree's finest level)
  octomap::OcTreeKey aim_key;  // cell whose visibility decides coverage (key, or the cell above)
  octomap::point3d aim_m;      // centre of aim_key, map frame
  TargetKind kind = TargetKind::kOther;
  double weight = 0.0;  // share of the room's probability, sum over cells 1
};

struct DistributionOptions {
  double support_weight = 1.0;
  double floor_weight = 0.01;
  double other_weight = 0.002;
  double support_min_height_m = 0.25;  // top faces lower than this are "floor"
  double support_max_height_m = 2.0;   // top faces higher than this are "other"
  double unknown_mass_fraction = 0.0;  // [0, 1)
  double unknown_min_height_m = 0.0;
  double unknown_max_height_m = 2.0;
};

absl::Status ValidateDistributionOptions(const DistributionOptions& options);

class TargetDistribution {
 public:
  std::span<const TargetCell> cells() const { return cells_; }
  double resolution_m() const { return resolution_m_; }
  // p(O) of the room, as given by the semantics.
  double room_probability() const { return room_probability_; }
  // Probability of the object's centre in cell i: room_probability() * cells()[i].weight.
  double CellProbability(size_t i) const { return room_probability_ * cells_[i].weight; }
  // Sum of the weights: 1, or 0 once views without detection removed all the mass.
  double TotalWeight() const;
  // β: share of the original mass removed by views without a detection, in [0, 1].
  double searched_fraction() const { return searched_fraction_; }
  // Sum of weights per kind.
  double WeightOf(TargetKind kind) const;

  // The semantics recomputed p(O) (e.g. with the new β): rescales, keeps the shape.
  absl::Status SetRoomProbability(double p);

  // Multiplies the weight of cells[indices[k]] by miss_probability[k] (the sensor model's
  // false-negative rate for that cell), renormalises, updates β. Returns Δ, the share of the
  // distribution before the update that was removed. InvalidArgument for sizes that differ,
  // indices out of range or repeated, factors outside [0, 1].
  absl::StatusOr<double> ScaleCells(std::span<const uint32_t> indices, std::span<const double> miss_probability);

 private:
  friend absl::StatusOr<TargetDistribution> SpreadObjectProbability(const octomap::OcTree&, const RoomBounds&, double,
                                                                    const DistributionOptions&);
  std::vector<TargetCell> cells_;
  double resolution_m_ = 0.1;
  double room_probability_ = 0.0;
  double searched_fraction_ = 0.0;
};

// Spreads `object_probability` (p(O) for the room, [0, 1]) over the room's cells as described
// above. InvalidArgument for an empty tree, bad bounds (or bounds of more than 2^24 cells), a
// probability outside [0, 1] or bad options; FailedPrecondition if no occupied cell lies in the
// bounds (the room is not mapped).
absl::StatusOr<TargetDistribution> SpreadObjectProbability(const octomap::OcTree& tree, const RoomBounds& bounds,
                                                           double object_probability,
                                                           const DistributionOptions& options = {});

}  // namespace avs::offboard::views
