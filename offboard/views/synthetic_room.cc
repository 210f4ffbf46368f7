#include "offboard/views/synthetic_room.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avs::offboard::views {
namespace {

constexpr double kFloorTop = 0.02;
constexpr double kWallInset = 0.01;
constexpr double kWallThickness = 0.1;

Box MakeBox(const std::string& label, double x0, double y0, double z0, double x1, double y1, double z1) {
  return Box{{x0, y0, z0}, {x1, y1, z1}, label};
}

// Entry distance of the ray o + t d (t > 0) into the box, or +inf.
double RayBoxEntry(const std::array<double, 3>& o, const std::array<double, 3>& d, const Box& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

double DistanceToSegment(double px, double py, const Point2& a, const Point2& b) {
  const double vx = b.x_m - a.x_m, vy = b.y_m - a.y_m;
  const double len_sq = vx * vx + vy * vy;
  double s = len_sq > 0.0 ? ((px - a.x_m) * vx + (py - a.y_m) * vy) / len_sq : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  return std::hypot(px - (a.x_m + s * vx), py - (a.y_m + s * vy));
}

}  // namespace

bool SyntheticRoom::Reachable(double x_m, double y_m, double robot_radius_m) const {
  if (!bounds.ContainsXY(x_m, y_m)) return false;
  const size_t n = bounds.polygon.size();
  for (size_t i = 0; i < n; ++i) {
    if (DistanceToSegment(x_m, y_m, bounds.polygon[i], bounds.polygon[(i + 1) % n]) < robot_radius_m) return false;
  }
  for (const Box& f : furniture) {
    if (x_m > f.min[0] - robot_radius_m && x_m < f.max[0] + robot_radius_m && y_m > f.min[1] - robot_radius_m &&
        y_m < f.max[1] + robot_radius_m) {
      return false;
    }
  }
  return true;
}

ReachableFn SyntheticRoom::Reachability(double robot_radius_m) const {
  return [this, robot_radius_m](double x, double y) { return Reachable(x, y, robot_radius_m); };
}

SyntheticRoom MakeRectangularRoom(double x0, double y0, double x1, double y1, double wall_height_m,
                                  std::span<const std::array<double, 2>> south_door_gaps) {
  SyntheticRoom room;
  room.bounds = RectangleBounds(x0, y0, x1, y1, -0.1, wall_height_m);
  const double t = kWallThickness, in = kWallInset, h = wall_height_m;
  room.boxes.push_back(MakeBox("floor", x0 - t, y0 - t, -0.2, x1 + t, y1 + t, kFloorTop));
  room.boxes.push_back(MakeBox("wall_north", x0 - t, y1 - in, 0.0, x1 + t, y1 + t, h));
  room.boxes.push_back(MakeBox("wall_west", x0 - t, y0 - t, 0.0, x0 + in, y1 + t, h));
  room.boxes.push_back(MakeBox("wall_east", x1 - in, y0 - t, 0.0, x1 + t, y1 + t, h));
  std::vector<std::array<double, 2>> gaps(south_door_gaps.begin(), south_door_gaps.end());
  std::sort(gaps.begin(), gaps.end());
  double from = x0 - t;
  for (const auto& g : gaps) {
    if (g[0] > from) room.boxes.push_back(MakeBox("wall_south", from, y0 - t, 0.0, g[0], y0 + in, h));
    from = std::max(from, g[1]);
  }
  if (from < x1 + t) room.boxes.push_back(MakeBox("wall_south", from, y0 - t, 0.0, x1 + t, y0 + in, h));
  return room;
}

void AddTable(SyntheticRoom* room, const std::string& label, double cx, double cy, double w, double d, double h) {
  const double x0 = cx - 0.5 * w, x1 = cx + 0.5 * w, y0 = cy - 0.5 * d, y1 = cy + 0.5 * d;
  room->boxes.push_back(MakeBox(label + "_top", x0, y0, h - 0.04, x1, y1, h));
  constexpr double leg = 0.05;
  for (double lx : {x0, x1 - leg}) {
    for (double ly : {y0, y1 - leg}) room->boxes.push_back(MakeBox(label + "_leg", lx, ly, 0.0, lx + leg, ly + leg, h));
  }
  room->furniture.push_back(MakeBox(label, x0, y0, 0.0, x1, y1, h));
}

void AddBlock(SyntheticRoom* room, const std::string& label, double cx, double cy, double w, double d, double h) {
  const Box b = MakeBox(label, cx - 0.5 * w, cy - 0.5 * d, 0.0, cx + 0.5 * w, cy + 0.5 * d, h);
  room->boxes.push_back(b);
  room->furniture.push_back(b);
}

SyntheticRoom MakeTableRoom(bool with_occluder) {
  SyntheticRoom room = MakeRectangularRoom(0.0, 0.0, 4.0, 4.0);
  AddTable(&room, "table", 2.0, 3.0, 1.2, 0.8, 0.75);
  if (with_occluder) AddBlock(&room, "screen", 2.0, 2.2, 1.4, 0.2, 1.6);
  return room;
}

SyntheticRoom MakeCasOffice() {
  const std::array<double, 2> door{0.35, 1.25};  // door_office_01: centre x 0.8, 0.9 m wide
  SyntheticRoom room = MakeRectangularRoom(0.0, 7.0, 4.5, 12.0, 2.6, std::span(&door, 1));
  AddTable(&room, "o01_desk_a", 1.15, 11.59, 1.6, 0.8, 0.72);
  AddBlock(&room, "o01_chair_a", 1.15, 10.85, 0.5, 0.5, 0.45);
  AddTable(&room, "o01_desk_b", 3.35, 11.59, 1.6, 0.8, 0.72);
  AddBlock(&room, "o01_chair_b", 3.35, 10.85, 0.5, 0.5, 0.45);
  AddBlock(&room, "o01_bookcase", 4.3, 8.6, 0.38, 0.8, 1.9);  // yaw -pi/2: 0.38 m along x
  AddBlock(&room, "o01_shelf", 0.21, 9.3, 0.4, 0.8, 1.2);     // yaw +pi/2
  return room;
}

std::vector<Point2> CasOfficeSurvey() {
  return {{1.0, 8.0}, {2.5, 8.3}, {3.6, 9.8}, {2.25, 10.1}, {0.9, 9.9}, {3.3, 7.6}};
}

DepthScan SimulateDepthScan(std::span<const Box> boxes, const octomap::point3d& origin, double yaw_rad, double tilt_rad,
                            const DepthCameraSim& camera) {
  DepthScan scan;
  scan.sensor_origin_m = origin;
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad), ct = std::cos(tilt_rad), st = std::sin(tilt_rad);
  const std::array<double, 3> f{ct * cy, ct * sy, st}, l{-sy, cy, 0.0}, u{-st * cy, -st * sy, ct};
  const std::array<double, 3> o{origin.x(), origin.y(), origin.z()};
  const double th = std::tan(0.5 * camera.horizontal_fov_rad), tv = std::tan(0.5 * camera.vertical_fov_rad);
  for (int r = 0; r < camera.rows; ++r) {
    const double b = tv * (1.0 - 2.0 * (r + 0.5) / camera.rows);
    for (int c = 0; c < camera.columns; ++c) {
      const double a = th * (1.0 - 2.0 * (c + 0.5) / camera.columns);
      std::array<double, 3> d;
      for (int k = 0; k < 3; ++k) d[k] = f[k] + a * l[k] + b * u[k];
      const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (double& x : d) x /= norm;
      double t = std::numeric_limits<double>::infinity();
      for (const Box& box : boxes) t = std::min(t, RayBoxEntry(o, d, box));
      if (t < camera.min_range_m || t > camera.max_range_m) continue;
      scan.points_m.push_back(static_cast<float>(o[0] + t * d[0]), static_cast<float>(o[1] + t * d[1]),
                              static_cast<float>(o[2] + t * d[2]));
    }
  }
  return scan;
}

std::vector<DepthScan> SurveyRoom(const SyntheticRoom& room, std::span<const Point2> positions, double height_m,
                                  int num_yaws, std::span<const double> tilts_rad, const DepthCameraSim& camera) {
  std::vector<DepthScan> scans;
  for (const Point2& p : positions) {
    const octomap::point3d origin(static_cast<float>(p.x_m), static_cast<float>(p.y_m), static_cast<float>(height_m));
    for (int k = 0; k < num_yaws; ++k) {
      for (double tilt : tilts_rad) {
        scans.push_back(SimulateDepthScan(room.boxes, origin, 2.0 * kPi * k / num_yaws, tilt, camera));
      }
    }
  }
  return scans;
}

absl::StatusOr<std::unique_ptr<octomap::OcTree>> MapSyntheticRoom(const SyntheticRoom& room,
                                                                  std::span<const Point2> positions,
                                                                  const OcTreeOptions& options,
                                                                  const DepthCameraSim& camera) {
  constexpr double kTilts[] = {-0.8, -0.35, 0.1};
  const std::vector<DepthScan> scans = SurveyRoom(room, positions, 1.4, 8, kTilts, camera);
  return BuildRoomOcTree(scans, options);
}

}  // namespace avs::offboard::views
