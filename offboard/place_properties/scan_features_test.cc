// Scan-polygon features on hand-built scans of known geometry: scans are ray-cast
// analytically against axis-aligned rectangular rooms (optionally with thin round legs), so
// the expected area, perimeter, compactness and extents are known in closed form.
#include "offboard/place_properties/scan_features.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace avs::offboard::place_properties {
namespace {

using mapping::Pose2;
using mapping::Vec2;
using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Leg {
  Vec2 c;
  double r;
};

// A room [-w/2, w/2] × [-h/2, h/2] rotated by room_yaw about the origin of the map, legs in
// the room's frame.
struct Room {
  Room() = default;
  Room(double w_m, double h_m, double yaw_rad = 0.0) : w(w_m), h(h_m), yaw(yaw_rad) {}
  double w = 4.0;
  double h = 4.0;
  double yaw = 0.0;
  std::vector<Leg> legs;
};

// Range from `o` along unit `d` (both in the room frame) to the first wall or leg.
double Cast(const Room& room, Vec2 o, Vec2 d) {
  double t = kInf;
  for (double x : {-room.w / 2, room.w / 2}) {
    if (d.x != 0.0 && (x - o.x) / d.x > 0.0) t = std::min(t, (x - o.x) / d.x);
  }
  for (double y : {-room.h / 2, room.h / 2}) {
    if (d.y != 0.0 && (y - o.y) / d.y > 0.0) t = std::min(t, (y - o.y) / d.y);
  }
  for (const Leg& leg : room.legs) {
    const Vec2 oc = o - leg.c;
    const double b = mapping::Dot(oc, d), c = mapping::Dot(oc, oc) - leg.r * leg.r;
    const double disc = b * b - c;
    if (disc >= 0.0 && -b - std::sqrt(disc) > 0.0) t = std::min(t, -b - std::sqrt(disc));
  }
  return t;
}

// A scan of `rays` rays over `fov` centred on the laser's x axis, the laser at X_room_laser.
mapping::LaserScanSample MakeScan(const Room& room, const Pose2& X_room_laser, double fov, int rays,
                                  double range_max = 5.6) {
  mapping::LaserScanSample s;
  const bool full = fov >= 2.0 * kPi - 1e-9;
  s.angle_increment_rad = full ? fov / rays : fov / (rays - 1);
  s.angle_min_rad = -fov / 2;
  s.angle_max_rad = s.angle_min_rad + (rays - 1) * s.angle_increment_rad;
  s.range_min_m = 0.02;
  s.range_max_m = range_max;
  for (int i = 0; i < rays; ++i) {
    const double a = X_room_laser.yaw_rad + s.angle_min_rad + i * s.angle_increment_rad;
    const double r = Cast(room, X_room_laser.p, {std::cos(a), std::sin(a)});
    s.ranges_m.push_back(r > range_max ? std::numeric_limits<float>::infinity() : static_cast<float>(r));
  }
  return s;
}

// One scan with the place (and laser) at `p` in the room frame, heading `heading`; the place
// frame is the room frame turned by room.yaw (so features must not depend on room.yaw).
ScanFeaturesInput AtPlace(const Room& room, Vec2 p, double heading, double fov, int rays) {
  const Pose2 X_room_laser{p, heading};
  return {{PlaceScan{{{0.0, 0.0}, heading + room.yaw}, MakeScan(room, X_room_laser, fov, rays)}}};
}

ScanFeatures Features(const ScanFeaturesInput& in) {
  absl::StatusOr<ScanFeatures> f = ComputeScanFeatures(in);
  EXPECT_TRUE(f.ok()) << f.status();
  return f.value_or(ScanFeatures{});
}

TEST(PlaceScanFeaturesTest, SquareRoomSeenFromItsCentre) {
  const ScanFeatures f = Features(AtPlace(Room{}, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000));
  EXPECT_DOUBLE_EQ(f.coverage_fraction, 1.0);
  EXPECT_DOUBLE_EQ(f.open_fraction, 0.0);
  EXPECT_NEAR(f.area_m2, 16.0, 0.2);
  EXPECT_NEAR(f.perimeter_m, 16.0, 0.2);
  EXPECT_NEAR(f.compactness, kPi / 4.0, 0.02);
  EXPECT_LT(f.eccentricity, 0.1);
  EXPECT_NEAR(f.major_extent_m, 4.0, 0.1);
  EXPECT_NEAR(f.minor_extent_m, 4.0, 0.1);
  EXPECT_GT(f.convexity, 0.98);
  EXPECT_NEAR(f.rectangle_aspect, 1.0, 0.05);
  EXPECT_NEAR(f.range_max_hit_m, 2.0 * std::sqrt(2.0), 0.02);
  EXPECT_LT(f.centroid_offset_m, 0.05);
  // Distances run from 2 (wall centres) to 2.83 (corners).
  EXPECT_GT(f.range_mean_m, 2.0);
  EXPECT_LT(f.range_mean_m, 2.83);
  EXPECT_GT(f.clutter_ratio, 0.99);
  EXPECT_DOUBLE_EQ(f.jumps_per_turn, 0.0);
}

TEST(PlaceScanFeaturesTest, CorridorIsEccentric) {
  const ScanFeatures f = Features(AtPlace(Room{10.0, 2.0}, {0.0, 0.0}, 0.3, 2.0 * kPi, 1000));
  EXPECT_NEAR(f.area_m2, 20.0, 0.3);
  EXPECT_GT(f.eccentricity, 0.95);
  EXPECT_NEAR(f.major_extent_m, 10.0, 0.3);
  EXPECT_NEAR(f.minor_extent_m, 2.0, 0.1);
  EXPECT_NEAR(f.rectangle_aspect, 5.0, 0.3);
  EXPECT_LT(f.compactness, 0.55);  // 4π·20 / 24² = 0.44
  EXPECT_DOUBLE_EQ(f.open_fraction, 0.0);  // both ends within 5.6 m
}

TEST(PlaceScanFeaturesTest, BeamsWithoutReturnAreOpenAtMaxRange) {
  // A 30 m corridor: beams along it see nothing within 5.6 m.
  const ScanFeatures f = Features(AtPlace(Room{30.0, 2.0}, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000));
  EXPECT_GT(f.open_fraction, 0.02);
  EXPECT_LT(f.open_fraction, 0.2);
  // The polygon ends at the 5.6 m circle: at most 2 × 5.6 long.
  EXPECT_LT(f.major_extent_m, 11.3);
  EXPECT_GT(f.major_extent_m, 9.0);
  EXPECT_LT(f.range_max_hit_m, 5.6);
  // Nothing at all within range: a disc of radius 5.6.
  const ScanFeatures open = Features(AtPlace(Room{40.0, 40.0}, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000));
  EXPECT_DOUBLE_EQ(open.open_fraction, 1.0);
  EXPECT_NEAR(open.area_m2, kPi * 5.6 * 5.6, 0.1);
  EXPECT_NEAR(open.compactness, 1.0, 0.01);
  EXPECT_DOUBLE_EQ(open.range_max_hit_m, 0.0);
}

TEST(PlaceScanFeaturesTest, A240DegreeScanIsClosedThroughThePlace) {
  // The Hokuyo's 240° at 0.36° from the centre of the 4 × 4 room: the unseen 120° wedge
  // behind the laser (area 4 + 2 · 0.845 = 5.69) is cut off through the origin.
  const ScanFeaturesInput in = AtPlace(Room{}, {0.0, 0.0}, 0.0, 240.0 * kPi / 180.0, 667);
  const ScanFeatures f = Features(in);
  EXPECT_NEAR(f.coverage_fraction, 2.0 / 3.0, 0.01);
  EXPECT_NEAR(f.area_m2, 16.0 - 5.6906, 0.2);
  absl::StatusOr<std::vector<Vec2>> poly = ScanPolygon(in);
  ASSERT_TRUE(poly.ok()) << poly.status();
  int origins = 0;
  double twice_area = 0.0;
  for (size_t i = 0; i < poly->size(); ++i) {
    const Vec2 a = (*poly)[i], b = (*poly)[(i + 1) % poly->size()];
    origins += (a.x == 0.0 && a.y == 0.0) ? 1 : 0;
    twice_area += a.x * b.y - b.x * a.y;
  }
  EXPECT_EQ(origins, 1);
  EXPECT_GT(twice_area, 0.0);  // counter-clockwise
}

TEST(PlaceScanFeaturesTest, TwoOppositeScansMergeIntoTheFullTurn) {
  // The laser 0.13 m ahead of the base, as on the robot; scans at headings 0.4 and 0.4 + π.
  const Room room{};
  const Pose2 X_base_laser{{0.13, 0.0}, 0.0};
  ScanFeaturesInput in;
  for (double heading : {0.4, 0.4 + kPi}) {
    const Pose2 X_room_base{{0.3, -0.2}, heading};
    mapping::LaserScanSample s = MakeScan(room, X_room_base * X_base_laser, 240.0 * kPi / 180.0, 667);
    s.X_base_laser = X_base_laser;
    // The place at (0.3, -0.2) of the room, axes along the room's.
    in.scans.push_back({{{0.0, 0.0}, heading}, s});
  }
  const ScanFeatures f = Features(in);
  EXPECT_DOUBLE_EQ(f.coverage_fraction, 1.0);
  EXPECT_NEAR(f.area_m2, 16.0, 0.25);
  EXPECT_NEAR(f.compactness, kPi / 4.0, 0.03);
  EXPECT_NEAR(f.centroid_offset_m, std::hypot(0.3, 0.2), 0.05);
}

TEST(PlaceScanFeaturesTest, FeaturesDoNotDependOnTheFramesHeading) {
  const ScanFeatures a = Features(AtPlace(Room{6.0, 3.5, 0.0}, {1.0, 0.5}, 0.2, 2.0 * kPi, 1000));
  const ScanFeatures b = Features(AtPlace(Room{6.0, 3.5, 0.7}, {1.0, 0.5}, 2.5, 2.0 * kPi, 1000));
  const auto va = a.AsVector(), vb = b.AsVector();
  const std::vector<std::string> names = ScanFeatureNames();
  for (size_t i = 0; i < va.size(); ++i) {
    EXPECT_NEAR(va[i], vb[i], 0.03 * std::max(1.0, std::fabs(va[i]))) << names[i];
  }
}

TEST(PlaceScanFeaturesTest, ClosingIgnoresThinLegsButClutterShows) {
  Room room{5.0, 4.0};
  const ScanFeatures empty = Features(AtPlace(room, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000));
  for (Vec2 c : {Vec2{1.0, 1.0}, Vec2{1.6, 1.0}, Vec2{1.0, -1.2}, Vec2{-1.5, 0.8}, Vec2{-1.2, -1.0}}) {
    room.legs.push_back({c, 0.025});
  }
  const ScanFeatures legs = Features(AtPlace(room, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000));
  EXPECT_NEAR(legs.area_m2, empty.area_m2, 0.03 * empty.area_m2);
  EXPECT_NEAR(legs.compactness, empty.compactness, 0.05);
  EXPECT_LT(legs.clutter_ratio, empty.clutter_ratio - 0.02);
  EXPECT_GT(legs.roughness_m, empty.roughness_m);
  EXPECT_GE(legs.jumps_per_turn, 8.0);  // each leg: a jump in and a jump out
}

TEST(PlaceScanFeaturesTest, TooCloseBeamsAreDropped) {
  ScanFeaturesInput in = AtPlace(Room{}, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000);
  // A quarter of the beams too close to measure: that sector goes unobserved.
  for (size_t i = 0; i < 250; ++i) in.scans[0].scan.ranges_m[i] = -std::numeric_limits<float>::infinity();
  const ScanFeatures f = Features(in);
  EXPECT_NEAR(f.coverage_fraction, 0.75, 0.01);
  EXPECT_LT(f.area_m2, 14.0);
}

TEST(PlaceScanFeaturesTest, BadInputIsAnError) {
  EXPECT_THAT(ComputeScanFeatures({}).status().message(), HasSubstr("no laser scans"));

  ScanFeaturesInput nan = AtPlace(Room{}, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000);
  nan.scans[0].scan.ranges_m[3] = std::numeric_limits<float>::quiet_NaN();
  const absl::Status st = ComputeScanFeatures(nan).status();
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr("scans[0]"));
  EXPECT_THAT(st.message(), HasSubstr("ranges[3] is NaN"));

  ScanFeaturesInput pose = AtPlace(Room{}, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000);
  pose.scans.push_back(pose.scans[0]);
  pose.scans[1].X_place_base.yaw_rad = kInf;
  EXPECT_THAT(ComputeScanFeatures(pose).status().message(), HasSubstr("scans[1]: X_place_base is not finite"));

  ScanFeaturesInput close = AtPlace(Room{}, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000);
  for (float& r : close.scans[0].scan.ranges_m) r = 0.001F;
  EXPECT_THAT(ComputeScanFeatures(close).status().message(), HasSubstr("bearing bins have a usable beam"));

  ScanFeaturesInput mismatch = AtPlace(Room{}, {0.0, 0.0}, 0.0, 2.0 * kPi, 1000);
  mismatch.scans[0].scan.ranges_m.resize(500);
  EXPECT_EQ(ComputeScanFeatures(mismatch).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ScanPolygon(mismatch).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PlaceScanFeaturesTest, ScanFromProto) {
  const mapping::LaserScanSample s = MakeScan(Room{}, {{0.0, 0.0}, 0.0}, 240.0 * kPi / 180.0, 667);
  avs::v1::LaserScan msg;
  msg.mutable_header()->mutable_stamp()->set_seconds(12);
  msg.mutable_header()->mutable_stamp()->set_nanos(500000000);
  msg.mutable_sensor_pose()->set_x(0.13);
  msg.set_angle_min(static_cast<float>(s.angle_min_rad));
  msg.set_angle_max(static_cast<float>(s.angle_max_rad));
  msg.set_angle_increment(static_cast<float>(s.angle_increment_rad));
  msg.set_range_min(0.02F);
  msg.set_range_max(5.6F);
  for (float r : s.ranges_m) msg.add_ranges(r);
  absl::StatusOr<mapping::LaserScanSample> back = ScanFromProto(msg);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_DOUBLE_EQ(back->stamp_s, 12.5);
  EXPECT_NEAR(back->X_base_laser.p.x, 0.13, 1e-12);
  EXPECT_EQ(back->ranges_m.size(), 667u);
  EXPECT_NEAR(Features({{PlaceScan{{}, *back}}}).area_m2, Features({{PlaceScan{{{0.13, 0.0}, 0.0}, s}}}).area_m2, 0.05);
  msg.set_ranges(5, std::numeric_limits<float>::quiet_NaN());
  EXPECT_THAT(ScanFromProto(msg).status().message(), HasSubstr("ranges[5] is NaN"));
}

}  // namespace
}  // namespace avs::offboard::place_properties
