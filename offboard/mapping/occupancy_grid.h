// The server's 2-D occupancy grid (DESIGN.md §3 step 2): square cells (5 cm by
// default) holding the log-odds of being occupied, updated from laser scans with
// an inverse sensor model and ray casting (Thrun, Burgard & Fox, "Probabilistic
// Robotics", 2005, §9.2, Table 9.1 and Table 9.2: l ← l + l_hit or l + l_miss, the
// prior log-odds being 0).
//
// Lattice: cell (x, y) covers [o + x·r, o + (x+1)·r) × … in the map frame, where o is
// the lattice origin (default (0, 0)) and r the resolution. Only a rectangle of
// cells is stored (`bounds()`); it grows, in 64-cell chunks, when an update
// touches cells outside it, up to `max_extent_m` on either side — beyond that,
// updates fail with OutOfRange and change nothing. Cells outside the stored
// rectangle read as unknown.
//
// Cell state: a cell never observed is unknown. An observed cell is occupied if
// its probability exceeds `occupied_probability`, free if it is below
// `free_probability`, and unknown in between. Log-odds are clamped to
// [logit(min_probability), logit(max_probability)] so the map stays revisable
// (OctoMap's clamping policy; Hornung et al., Autonomous Robots 2013, §III-C).
//
// Scan insertion updates each cell at most once per scan, hits before misses
// (Cartographer's rule, Hess et al. ICRA 2016 §IV): a cell a ray ends in is
// occupied evidence even if other rays of the same scan pass through it.
//
// Each cell also keeps the running mean of the returns that hit it (capped at
// kHitMeanWindow hits, so it follows a moved obstacle), like the per-cell mean
// of the Normal Distributions Transform (Biber & Straßer, IROS 2003): the scan
// matcher measures distances to it rather than to the cell centre, so a wall is
// located to a fraction of a cell. Memory: 15 bytes per stored cell.
//
// Thread-compatible: const methods may run concurrently; mutation needs
// exclusive access. Pure: no clock, no I/O.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/mapping/geometry.h"

namespace avs::offboard::mapping {

struct GridOptions {
  double resolution_m = 0.05;
  // Inverse sensor model: probability that a cell a ray ends in is occupied,
  // and that a cell a ray passes through is occupied.
  double hit_probability = 0.7;
  double miss_probability = 0.4;
  // Clamping bounds of a cell's probability.
  double min_probability = 0.12;
  double max_probability = 0.97;
  // Classification thresholds (see the header comment).
  double occupied_probability = 0.6;
  double free_probability = 0.45;
  // Largest width and height of the stored grid.
  double max_extent_m = 200.0;
};

// OK, or InvalidArgument naming the first bad field.
absl::Status ValidateGridOptions(const GridOptions& options);

enum class CellState : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

// A half-open rectangle of cells [min.x, max.x) × [min.y, max.y).
struct CellBox {
  CellIndex min;
  CellIndex max;
  int width() const { return max.x - min.x; }
  int height() const { return max.y - min.y; }
  bool empty() const { return max.x <= min.x || max.y <= min.y; }
  bool Contains(CellIndex c) const { return c.x >= min.x && c.x < max.x && c.y >= min.y && c.y < max.y; }
};

double Logit(double probability);
double Probability(double log_odds);

class OccupancyGrid {
 public:
  // An empty grid (nothing stored, everything unknown).
  static absl::StatusOr<OccupancyGrid> Create(const GridOptions& options, Vec2 lattice_origin_m = {});

  const GridOptions& options() const { return options_; }
  double resolution_m() const { return options_.resolution_m; }
  Vec2 lattice_origin_m() const { return lattice_origin_; }
  // The stored cells; empty before the first update.
  const CellBox& bounds() const { return bounds_; }
  // Changes with every change of the grid (0 before the first), to a value no
  // other change of any grid in the process has had; consumers cache derived
  // maps against it. Copies share it until either changes.
  uint64_t revision() const { return revision_; }

  // Lattice conversions, map frame.
  CellIndex CellAt(Vec2 p_map) const;
  Vec2 CellCenter(CellIndex c) const;
  // p_map in cell units relative to the lattice origin (cell (x, y) spans [x, x+1)).
  Vec2 ToCellUnits(Vec2 p_map) const;

  bool Observed(CellIndex c) const;
  // 0 (probability 0.5) for unknown cells.
  float LogOdds(CellIndex c) const;
  double CellProbability(CellIndex c) const { return Probability(LogOdds(c)); }
  CellState State(CellIndex c) const;
  // States of all stored cells, row-major from bounds().min (index
  // (y - min.y) * width + (x - min.x)).
  std::vector<CellState> StateArray() const;
  // Log-odds of all stored cells in the same order; unobserved cells hold 0.
  const std::vector<float>& log_odds() const { return log_odds_; }
  const std::vector<uint8_t>& observed() const { return observed_; }
  // Row-major index of a stored cell; requires bounds().Contains(c).
  int Index(CellIndex c) const { return (c.y - bounds_.min.y) * bounds_.width() + (c.x - bounds_.min.x); }
  // Mean position of the returns that hit the cell, map frame; the cell centre
  // if none did (or the cell is not stored).
  Vec2 HitMean(CellIndex c) const;

  // Counts of stored cells by state.
  struct Counts {
    int64_t unknown = 0;
    int64_t free = 0;
    int64_t occupied = 0;
  };
  Counts CountStates() const;

  // Makes `box` part of the stored rectangle. OutOfRange if the result would
  // exceed max_extent_m; the grid is then unchanged.
  absl::Status GrowToContain(const CellBox& box);

  // Sets one cell's probability (clamped to the bounds), marking it observed;
  // grows the grid as needed. InvalidArgument for a non-finite probability.
  absl::Status SetProbability(CellIndex c, double probability);
  // Forgets one stored cell (unknown again). No-op outside the stored cells.
  void SetUnknown(CellIndex c);

  // Integrates one scan taken from `origin_map` (the laser's position in the
  // map frame): for every point of `hits_map` the cells from the origin up to the
  // point's cell miss and the point's cell hits; for every point of
  // `no_return_ends_map` (rays without a return, already shortened to the
  // clearing limit) the cells from the origin to the point, inclusive, miss.
  // Grows the grid to contain every ray first. Errors: InvalidArgument for
  // non-finite points (nothing changes), OutOfRange as in GrowToContain.
  absl::Status InsertRays(Vec2 origin_map, const std::vector<Vec2>& hits_map,
                          const std::vector<Vec2>& no_return_ends_map);

 private:
  OccupancyGrid(const GridOptions& options, Vec2 lattice_origin_m);
  // Offset of a hit mean from its cell centre, in 1/kHitMeanScale cells, and
  // the number of hits averaged (up to kHitMeanWindow).
  struct HitMeanCell {
    int16_t dx = 0;
    int16_t dy = 0;
    uint16_t count = 0;
  };
  static constexpr double kHitMeanScale = 32000.0;
  static constexpr int kHitMeanWindow = 64;

  void Hit(int index, Vec2 point_cells);
  void Miss(int index);

  GridOptions options_;
  Vec2 lattice_origin_;
  double inv_resolution_ = 20.0;
  float log_hit_ = 0.0f, log_miss_ = 0.0f, log_min_ = 0.0f, log_max_ = 0.0f;
  float log_occupied_ = 0.0f, log_free_ = 0.0f;
  int max_cells_ = 0;  // along either axis
  CellBox bounds_;
  std::vector<float> log_odds_;
  std::vector<uint8_t> observed_;
  std::vector<HitMeanCell> hit_mean_;
  // Per-cell stamp of the last scan that updated it (the at-most-once rule).
  std::vector<uint32_t> scan_mark_;
  uint32_t scan_id_ = 0;
  uint64_t revision_ = 0;
};

}  // namespace avs::offboard::mapping
