#include "offboard/views/view_geometry.h"

#include <cmath>

#include "gtest/gtest.h"

namespace avs::offboard::views {
namespace {

constexpr double kDeg = kPi / 180.0;

TEST(ViewGeometryTest, DefaultCameraIs45DegreesBy4To3WithTheDetectorsRange) {
  const CameraModel camera;
  EXPECT_NEAR(camera.horizontal_fov_rad, 45.0 * kDeg, 1e-12);
  EXPECT_NEAR(camera.VerticalFovRad(), 34.5 * kDeg, 0.1 * kDeg);
  EXPECT_DOUBLE_EQ(camera.min_range_m, 0.3);
  EXPECT_DOUBLE_EQ(camera.max_range_m, 2.0);
  EXPECT_TRUE(ValidateCameraModel(camera).ok());
}

TEST(ViewGeometryTest, FrustumContainsWhatTheCameraSeesAndNothingElse) {
  const CameraModel camera;
  const View view{1.0, 2.0, 1.4, kPi / 2, -0.3};  // looking north, tilted down
  const ViewFrustum f(view, camera);
  const auto along = [&](double yaw_off, double tilt_off, double range) {
    const double yaw = view.yaw_rad + yaw_off, tilt = view.tilt_rad + tilt_off;
    return f.Contains(view.x_m + range * std::cos(tilt) * std::cos(yaw),
                      view.y_m + range * std::cos(tilt) * std::sin(yaw), view.z_m + range * std::sin(tilt));
  };
  EXPECT_TRUE(along(0.0, 0.0, 1.0));
  EXPECT_TRUE(along(21.0 * kDeg, 0.0, 1.5));   // inside the 22.5° half-angle
  EXPECT_FALSE(along(24.0 * kDeg, 0.0, 1.5));  // outside it
  EXPECT_TRUE(along(0.0, -16.0 * kDeg, 1.5));  // inside the ~17.3° vertical half-angle
  EXPECT_FALSE(along(0.0, 19.0 * kDeg, 1.5));
  EXPECT_FALSE(along(0.0, 0.0, 0.2));  // closer than the minimum range
  EXPECT_FALSE(along(0.0, 0.0, 2.1));  // beyond the detection range
  EXPECT_FALSE(along(kPi, 0.0, 1.0));  // behind
}

TEST(ViewGeometryTest, RoomBoundsHandleConcavePolygons) {
  RoomBounds l_shape;  // an L: the square [0,4]^2 without [2,4] x [2,4]
  l_shape.polygon = {{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}};
  EXPECT_TRUE(ValidateRoomBounds(l_shape).ok());
  EXPECT_TRUE(l_shape.ContainsXY(1.0, 3.0));
  EXPECT_TRUE(l_shape.ContainsXY(3.0, 1.0));
  EXPECT_FALSE(l_shape.ContainsXY(3.0, 3.0));
  EXPECT_FALSE(l_shape.ContainsXY(-0.5, 1.0));
  double x0, y0, x1, y1;
  l_shape.BoundingBox(&x0, &y0, &x1, &y1);
  EXPECT_EQ(x0, 0.0);
  EXPECT_EQ(y1, 4.0);
}

TEST(ViewGeometryTest, BadValuesAreNamed) {
  View v;
  v.yaw_rad = std::nan("");
  const absl::Status s = ValidateView(v, "view 7");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("view 7: yaw_rad"), std::string::npos) << s;
  v = {};
  v.tilt_rad = kPi / 2;
  EXPECT_EQ(ValidateView(v, "v").code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidatePose(Pose2{0.0, INFINITY, 0.0}, "start").code(), absl::StatusCode::kInvalidArgument);
  CameraModel c;
  c.horizontal_fov_rad = 0.0;
  EXPECT_EQ(ValidateCameraModel(c).code(), absl::StatusCode::kInvalidArgument);
  RoomBounds degenerate;
  degenerate.polygon = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_EQ(ValidateRoomBounds(degenerate).code(), absl::StatusCode::kInvalidArgument);
  RoomBounds flat = RectangleBounds(0, 0, 1, 1, 1.0, 1.0);
  EXPECT_EQ(ValidateRoomBounds(flat).code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace avs::offboard::views
