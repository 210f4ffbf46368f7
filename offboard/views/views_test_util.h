// Fixtures shared by the avs::views tests: the table room and cas_floor's office_01, mapped once
// per test program from simulated depth scans, and helpers that measure where probability lies.
#pragma once

#include <cmath>
#include <memory>
#include <vector>

#include "gtest/gtest.h"
#include "offboard/views/coverage.h"
#include "offboard/views/synthetic_room.h"
#include "offboard/views/target_distribution.h"

namespace avs::offboard::views::fixtures {

// Survey positions that see the table top from all sides (clear of the screen when present).
inline std::vector<Point2> TableRoomSurvey() { return {{0.6, 3.0}, {3.4, 3.0}, {1.0, 1.0}, {3.0, 1.0}, {2.0, 1.2}}; }

struct MappedRoom {
  SyntheticRoom room;
  std::unique_ptr<octomap::OcTree> tree;
};

inline const MappedRoom& TableRoom(bool with_occluder = false) {
  static MappedRoom* rooms[2] = {nullptr, nullptr};
  MappedRoom*& r = rooms[with_occluder ? 1 : 0];
  if (r == nullptr) {
    r = new MappedRoom{MakeTableRoom(with_occluder), nullptr};
    const std::vector<Point2> survey = TableRoomSurvey();
    r->tree = MapSyntheticRoom(r->room, survey).value();
  }
  return *r;
}

inline const MappedRoom& CasOffice() {
  static MappedRoom* r = [] {
    auto* m = new MappedRoom{MakeCasOffice(), nullptr};
    const std::vector<Point2> survey = CasOfficeSurvey();
    m->tree = MapSyntheticRoom(m->room, survey).value();
    return m;
  }();
  return *r;
}

// True if the cell is a support cell on the table top of MakeTableRoom() (its edges fall on voxel
// boundaries, so the cells just outside them count too).
inline bool OnTableTop(const TargetCell& c) {
  return c.kind == TargetKind::kSupport && std::abs(c.aim_m.z() - 0.85) < 0.01 && std::abs(c.aim_m.x() - 2.0) < 0.66 &&
         std::abs(c.aim_m.y() - 3.0) < 0.46;
}

inline double TableTopWeight(const TargetDistribution& d) {
  double w = 0.0;
  for (const TargetCell& c : d.cells()) {
    if (OnTableTop(c)) w += c.weight;
  }
  return w;
}

// Weight of the table-top cells a view covers.
inline double CoveredTableTopWeight(const TargetDistribution& d, const ViewCoverage& v) {
  double w = 0.0;
  for (uint32_t i : v.targets) {
    if (OnTableTop(d.cells()[i])) w += d.cells()[i].weight;
  }
  return w;
}

}  // namespace avs::offboard::views::fixtures
