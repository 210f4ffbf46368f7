#include "offboard/mapping/occupancy_grid.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "offboard/mapping/cell_traversal.h"

namespace avs::offboard::mapping {
namespace {

constexpr int kGrowChunkCells = 64;

// Revisions are unique across all grids of the process, so a consumer that
// caches against (grid, revision) can never confuse two grids' contents.
uint64_t NextRevision() {
  static std::atomic<uint64_t> counter{0};
  return ++counter;
}

bool InOpenUnit(double p) { return std::isfinite(p) && p > 0.0 && p < 1.0; }

}  // namespace

double Logit(double p) { return std::log(p / (1.0 - p)); }
double Probability(double l) { return 1.0 / (1.0 + std::exp(-l)); }

absl::Status ValidateGridOptions(const GridOptions& o) {
  auto bad = [](const std::string& field, const std::string& why) {
    return absl::InvalidArgumentError(absl::StrCat("grid options: ", field, ": ", why));
  };
  if (!std::isfinite(o.resolution_m) || o.resolution_m < 0.005 || o.resolution_m > 1.0) {
    return bad("resolution_m", absl::StrFormat("expected a number in [0.005, 1], got %g", o.resolution_m));
  }
  const std::pair<const char*, double> probabilities[] = {
      {"hit_probability", o.hit_probability},           {"miss_probability", o.miss_probability},
      {"min_probability", o.min_probability},           {"max_probability", o.max_probability},
      {"occupied_probability", o.occupied_probability}, {"free_probability", o.free_probability}};
  for (const auto& [name, p] : probabilities) {
    if (!InOpenUnit(p)) return bad(name, absl::StrFormat("expected a probability in (0, 1), got %g", p));
  }
  if (!(o.hit_probability > 0.5)) return bad("hit_probability", "must exceed 0.5 (a hit is evidence of occupancy)");
  if (!(o.miss_probability < 0.5))
    return bad("miss_probability", "must be below 0.5 (a miss is evidence of free space)");
  if (!(o.min_probability < o.free_probability && o.free_probability <= o.occupied_probability &&
        o.occupied_probability < o.max_probability)) {
    return bad("free_probability",
               "expected min_probability < free_probability <= occupied_probability < max_probability");
  }
  if (!std::isfinite(o.max_extent_m) || o.max_extent_m < 1.0 || o.max_extent_m / o.resolution_m > 65536.0) {
    return bad("max_extent_m",
               absl::StrFormat("expected at least 1 m and at most 65536 cells, got %g m", o.max_extent_m));
  }
  return absl::OkStatus();
}

OccupancyGrid::OccupancyGrid(const GridOptions& o, Vec2 lattice_origin_m)
    : options_(o),
      lattice_origin_(lattice_origin_m),
      inv_resolution_(1.0 / o.resolution_m),
      log_hit_(static_cast<float>(Logit(o.hit_probability))),
      log_miss_(static_cast<float>(Logit(o.miss_probability))),
      log_min_(static_cast<float>(Logit(o.min_probability))),
      log_max_(static_cast<float>(Logit(o.max_probability))),
      log_occupied_(static_cast<float>(Logit(o.occupied_probability))),
      log_free_(static_cast<float>(Logit(o.free_probability))),
      max_cells_(static_cast<int>(std::floor(o.max_extent_m / o.resolution_m + 1e-9))) {}

absl::StatusOr<OccupancyGrid> OccupancyGrid::Create(const GridOptions& options, Vec2 lattice_origin_m) {
  if (absl::Status s = ValidateGridOptions(options); !s.ok()) return s;
  if (!IsFinite(lattice_origin_m)) return absl::InvalidArgumentError("grid lattice origin must be finite");
  return OccupancyGrid(options, lattice_origin_m);
}

Vec2 OccupancyGrid::ToCellUnits(Vec2 p) const {
  return {(p.x - lattice_origin_.x) * inv_resolution_, (p.y - lattice_origin_.y) * inv_resolution_};
}

CellIndex OccupancyGrid::CellAt(Vec2 p) const {
  const Vec2 u = ToCellUnits(p);
  return {static_cast<int>(std::floor(u.x)), static_cast<int>(std::floor(u.y))};
}

Vec2 OccupancyGrid::CellCenter(CellIndex c) const {
  return {lattice_origin_.x + (c.x + 0.5) * options_.resolution_m,
          lattice_origin_.y + (c.y + 0.5) * options_.resolution_m};
}

bool OccupancyGrid::Observed(CellIndex c) const { return bounds_.Contains(c) && observed_[Index(c)] != 0; }

float OccupancyGrid::LogOdds(CellIndex c) const { return bounds_.Contains(c) ? log_odds_[Index(c)] : 0.0f; }

CellState OccupancyGrid::State(CellIndex c) const {
  if (!bounds_.Contains(c)) return CellState::kUnknown;
  const int i = Index(c);
  if (!observed_[i]) return CellState::kUnknown;
  if (log_odds_[i] > log_occupied_) return CellState::kOccupied;
  if (log_odds_[i] < log_free_) return CellState::kFree;
  return CellState::kUnknown;
}

std::vector<CellState> OccupancyGrid::StateArray() const {
  std::vector<CellState> states(log_odds_.size(), CellState::kUnknown);
  for (size_t i = 0; i < states.size(); ++i) {
    if (!observed_[i]) continue;
    if (log_odds_[i] > log_occupied_) {
      states[i] = CellState::kOccupied;
    } else if (log_odds_[i] < log_free_) {
      states[i] = CellState::kFree;
    }
  }
  return states;
}

OccupancyGrid::Counts OccupancyGrid::CountStates() const {
  Counts counts;
  for (CellState s : StateArray()) {
    switch (s) {
      case CellState::kUnknown:
        ++counts.unknown;
        break;
      case CellState::kFree:
        ++counts.free;
        break;
      case CellState::kOccupied:
        ++counts.occupied;
        break;
    }
  }
  return counts;
}

absl::Status OccupancyGrid::GrowToContain(const CellBox& box) {
  if (box.empty()) return absl::OkStatus();
  if (!bounds_.empty() && bounds_.Contains(box.min) && bounds_.Contains({box.max.x - 1, box.max.y - 1})) {
    return absl::OkStatus();
  }
  CellBox grown = box;
  if (!bounds_.empty()) {
    grown.min = {std::min(box.min.x, bounds_.min.x), std::min(box.min.y, bounds_.min.y)};
    grown.max = {std::max(box.max.x, bounds_.max.x), std::max(box.max.y, bounds_.max.y)};
  }
  // 64-bit: a box from wild coordinates must not overflow the check.
  const int64_t need_w = static_cast<int64_t>(grown.max.x) - grown.min.x;
  const int64_t need_h = static_cast<int64_t>(grown.max.y) - grown.min.y;
  if (need_w > max_cells_ || need_h > max_cells_) {
    return absl::OutOfRangeError(absl::StrFormat(
        "occupancy grid would grow to %.1f m x %.1f m (cells x %d..%d, y %d..%d), beyond max_extent_m = %g",
        need_w * options_.resolution_m, need_h * options_.resolution_m, grown.min.x, grown.max.x, grown.min.y,
        grown.max.y, options_.max_extent_m));
  }
  // Pad the sides that grew by a chunk, as far as the extent allows, so a robot
  // exploring outwards does not reallocate on every scan.
  const bool was_empty = bounds_.empty();
  int room_x = max_cells_ - (grown.max.x - grown.min.x);
  int room_y = max_cells_ - (grown.max.y - grown.min.y);
  auto pad = [](int* room) {
    const int p = std::min(kGrowChunkCells, *room);
    *room -= p;
    return p;
  };
  if (was_empty || grown.min.x < bounds_.min.x) grown.min.x -= pad(&room_x);
  if (was_empty || grown.max.x > bounds_.max.x) grown.max.x += pad(&room_x);
  if (was_empty || grown.min.y < bounds_.min.y) grown.min.y -= pad(&room_y);
  if (was_empty || grown.max.y > bounds_.max.y) grown.max.y += pad(&room_y);

  const size_t n = static_cast<size_t>(grown.width()) * static_cast<size_t>(grown.height());
  std::vector<float> log_odds(n, 0.0f);
  std::vector<uint8_t> observed(n, 0);
  std::vector<uint32_t> marks(n, 0);
  std::vector<HitMeanCell> means(n);
  if (!was_empty) {
    const int w = grown.width();
    for (int y = bounds_.min.y; y < bounds_.max.y; ++y) {
      const size_t src = static_cast<size_t>(Index({bounds_.min.x, y}));
      const size_t dst = static_cast<size_t>((y - grown.min.y) * w + (bounds_.min.x - grown.min.x));
      const size_t len = static_cast<size_t>(bounds_.width());
      std::copy_n(log_odds_.begin() + src, len, log_odds.begin() + dst);
      std::copy_n(observed_.begin() + src, len, observed.begin() + dst);
      std::copy_n(scan_mark_.begin() + src, len, marks.begin() + dst);
      std::copy_n(hit_mean_.begin() + src, len, means.begin() + dst);
    }
  }
  bounds_ = grown;
  log_odds_ = std::move(log_odds);
  observed_ = std::move(observed);
  scan_mark_ = std::move(marks);
  hit_mean_ = std::move(means);
  revision_ = NextRevision();
  return absl::OkStatus();
}

absl::Status OccupancyGrid::SetProbability(CellIndex c, double p) {
  if (!std::isfinite(p)) return absl::InvalidArgumentError("cell probability must be finite");
  if (absl::Status s = GrowToContain({c, {c.x + 1, c.y + 1}}); !s.ok()) return s;
  const double clamped = std::clamp(p, options_.min_probability, options_.max_probability);
  const int i = Index(c);
  log_odds_[i] = static_cast<float>(Logit(clamped));
  observed_[i] = 1;
  revision_ = NextRevision();
  return absl::OkStatus();
}

void OccupancyGrid::SetUnknown(CellIndex c) {
  if (!bounds_.Contains(c)) return;
  const int i = Index(c);
  log_odds_[i] = 0.0f;
  observed_[i] = 0;
  hit_mean_[i] = HitMeanCell{};
  revision_ = NextRevision();
}

Vec2 OccupancyGrid::HitMean(CellIndex c) const {
  Vec2 center = CellCenter(c);
  if (!bounds_.Contains(c)) return center;
  const HitMeanCell& m = hit_mean_[Index(c)];
  const double scale = options_.resolution_m / kHitMeanScale;
  return {center.x + m.dx * scale, center.y + m.dy * scale};
}

void OccupancyGrid::Hit(int i, Vec2 u) {
  log_odds_[i] = std::min(log_odds_[i] + log_hit_, log_max_);
  observed_[i] = 1;
  // Running mean of the point's offset from the cell centre, in [-0.5, 0.5) cells.
  HitMeanCell& m = hit_mean_[i];
  if (m.count < kHitMeanWindow) ++m.count;
  const double ox = (u.x - std::floor(u.x) - 0.5) * kHitMeanScale;
  const double oy = (u.y - std::floor(u.y) - 0.5) * kHitMeanScale;
  m.dx = static_cast<int16_t>(std::lround(m.dx + (ox - m.dx) / m.count));
  m.dy = static_cast<int16_t>(std::lround(m.dy + (oy - m.dy) / m.count));
}

void OccupancyGrid::Miss(int i) {
  log_odds_[i] = std::max(log_odds_[i] + log_miss_, log_min_);
  observed_[i] = 1;
}

absl::Status OccupancyGrid::InsertRays(Vec2 origin, const std::vector<Vec2>& hits,
                                       const std::vector<Vec2>& no_return_ends) {
  if (!IsFinite(origin)) return absl::InvalidArgumentError("scan origin must be finite");
  // The cells every ray touches; a ray's cells lie in the box of its ends.
  Vec2 lo = ToCellUnits(origin), hi = lo;
  for (const std::vector<Vec2>* points : {&hits, &no_return_ends}) {
    for (const Vec2& p : *points) {
      if (!IsFinite(p)) return absl::InvalidArgumentError("scan points must be finite");
      const Vec2 u = ToCellUnits(p);
      lo = {std::min(lo.x, u.x), std::min(lo.y, u.y)};
      hi = {std::max(hi.x, u.x), std::max(hi.y, u.y)};
    }
  }
  // Reject coordinates that cannot be cells before converting them to int.
  constexpr double kLimit = 1e9;
  if (std::fabs(lo.x) > kLimit || std::fabs(lo.y) > kLimit || std::fabs(hi.x) > kLimit || std::fabs(hi.y) > kLimit) {
    return absl::OutOfRangeError("scan reaches beyond the representable map");
  }
  const CellBox box{{static_cast<int>(std::floor(lo.x)), static_cast<int>(std::floor(lo.y))},
                    {static_cast<int>(std::floor(hi.x)) + 1, static_cast<int>(std::floor(hi.y)) + 1}};
  if (absl::Status s = GrowToContain(box); !s.ok()) return s;

  if (++scan_id_ == 0) {  // wrapped: old stamps could collide
    std::fill(scan_mark_.begin(), scan_mark_.end(), 0u);
    scan_id_ = 1;
  }
  const uint32_t id = scan_id_;
  for (const Vec2& p : hits) {
    const int i = Index(CellAt(p));
    if (scan_mark_[i] == id) continue;
    scan_mark_[i] = id;
    Hit(i, ToCellUnits(p));
  }
  const Vec2 o = ToCellUnits(origin);
  auto miss = [&](CellIndex c) {
    const int i = Index(c);
    if (scan_mark_[i] != id) {
      scan_mark_[i] = id;
      Miss(i);
    }
  };
  for (const Vec2& p : hits) {
    const CellIndex end = CellAt(p);
    TraverseCells(o, ToCellUnits(p), [&](CellIndex c) {
      if (c == end) return false;
      miss(c);
      return true;
    });
  }
  for (const Vec2& p : no_return_ends) {
    TraverseCells(o, ToCellUnits(p), [&](CellIndex c) {
      miss(c);
      return true;
    });
  }
  revision_ = NextRevision();
  return absl::OkStatus();
}

}  // namespace avs::offboard::mapping
