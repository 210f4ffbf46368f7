// Depth camera: exact depth of known surfaces, range limits, points that lie on
// the world's surfaces in the map frame, doors, noise statistics and
// determinism, bad input.
#include "tools/sim/render/depth_camera.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "gtest/gtest.h"
#include "tools/sim/world/world_file.h"

namespace avs::sim::render {
namespace {

const sim::World& ThreeRooms() {
  static const sim::World* w = [] {
    absl::StatusOr<sim::World> loaded = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
    if (!loaded.ok()) std::abort();
    return new sim::World(*std::move(loaded));
  }();
  return *w;
}

// A level camera at height 1.0 m above (x, y), heading yaw.
Rigid3 LevelCamera(double x, double y, double yaw) {
  return *FixedCameraPose({{x, y}, yaw}, FixedMount{{0, 0, 1.0}, 0.0, 0.0});
}

class SimRenderDepthCameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<Renderer> r = Renderer::Create(ThreeRooms());
    ASSERT_TRUE(r.ok()) << r.status();
    renderer_.emplace(*std::move(r));
  }
  DepthCamera Camera(double noise = 0.0, uint64_t seed = 1) {
    DepthCameraOptions options;
    options.noise_stddev_per_m2 = noise;
    absl::StatusOr<DepthCamera> c = DepthCamera::Create(options, seed);
    EXPECT_TRUE(c.ok()) << c.status();
    return *std::move(c);
  }
  std::optional<Renderer> renderer_;
};

TEST_F(SimRenderDepthCameraTest, DepthOfAWallAtAKnownDistance) {
  // The corridor's west wall is x = 0; the camera 1.7 m east of it, facing west.
  DepthCamera camera = Camera();
  cv::Mat depth;
  ASSERT_TRUE(camera.CaptureImage(*renderer_, ThreeRooms(), LevelCamera(1.7, 5.0, std::numbers::pi), &depth).ok());
  ASSERT_EQ(depth.type(), CV_32FC1);
  ASSERT_EQ(depth.size(), cv::Size(640, 480));
  EXPECT_NEAR(depth.at<float>(240, 320), 1.7, 0.01);
  // Facing the wall squarely, depth (z, not range) is the same across the wall.
  EXPECT_NEAR(depth.at<float>(30, 40), 1.7, 0.01);
  EXPECT_NEAR(depth.at<float>(450, 600), 1.7, 0.01);

  // Turned by 0.3 rad, the optical axis meets the wall 1.7 / cos(0.3) away.
  ASSERT_TRUE(camera.CaptureImage(*renderer_, ThreeRooms(), LevelCamera(1.7, 5.0, std::numbers::pi + 0.3), &depth).ok());
  EXPECT_NEAR(depth.at<float>(240, 320), 1.7 / std::cos(0.3), 0.01);

  // The noise-free renderer's own depth image agrees.
  cv::Mat raw;
  ASSERT_TRUE(renderer_->RenderDepth(ThreeRooms(), PinholeCamera(DefaultDepthIntrinsics(), LevelCamera(1.7, 5.0, std::numbers::pi)), &raw).ok());
  EXPECT_NEAR(raw.at<float>(240, 320), 1.7, 1e-4);
}

TEST_F(SimRenderDepthCameraTest, PointsOutsideTheRangeAreDropped) {
  DepthCamera camera = Camera();
  // Looking east along the 12 m corridor: much of it is beyond 4 m.
  const Rigid3 X = LevelCamera(0.5, 5.0, 0.0);
  DepthPoints points;
  ASSERT_TRUE(camera.CapturePoints(*renderer_, ThreeRooms(), X, &points).ok());
  ASSERT_GT(points.size(), 500u);
  for (size_t i = 0; i < points.size(); ++i) {
    const float z = points.xyz_optical_m[3 * i + 2];
    EXPECT_GE(z, 0.5f);
    EXPECT_LE(z, 4.0f);
  }
  // Exactly the grid pixels whose depth is in range become points.
  cv::Mat grid;
  ASSERT_TRUE(renderer_->RenderDepth(ThreeRooms(), PinholeCamera(camera.point_intrinsics(), X), &grid).ok());
  EXPECT_EQ(grid.size(), cv::Size(80, 60));
  int in_range = 0, beyond = 0;
  for (int j = 0; j < grid.rows; ++j) {
    for (int i = 0; i < grid.cols; ++i) {
      const float z = grid.at<float>(j, i);
      if (z >= 0.5f && z <= 4.0f) ++in_range;
      if (z > 4.0f) ++beyond;
    }
  }
  EXPECT_EQ(static_cast<int>(points.size()), in_range);
  EXPECT_GT(beyond, 500);  // the far part of the corridor was there and dropped
  // The full image marks those pixels +inf.
  cv::Mat depth;
  ASSERT_TRUE(camera.CaptureImage(*renderer_, ThreeRooms(), X, &depth).ok());
  EXPECT_EQ(depth.at<float>(240, 320), std::numeric_limits<float>::infinity());

  // 0.3 m from the wall everything is too close: no points, -inf depth.
  ASSERT_TRUE(camera.CapturePoints(*renderer_, ThreeRooms(), LevelCamera(0.3, 5.0, std::numbers::pi), &points).ok());
  EXPECT_EQ(points.size(), 0u);
  ASSERT_TRUE(camera.CaptureImage(*renderer_, ThreeRooms(), LevelCamera(0.3, 5.0, std::numbers::pi), &depth).ok());
  EXPECT_EQ(depth.at<float>(240, 320), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(depth.at<float>(0, 0), -std::numeric_limits<float>::infinity());
}

TEST_F(SimRenderDepthCameraTest, PointsInTheMapFrameLieOnTheWorldsSurfaces) {
  // 2.5 m from the corridor's west end, facing it, tilted down: the points hit
  // the end wall (x = 0), the side walls (y = 4, y = 6) and the floor (z = 0).
  DepthCamera camera = Camera();
  const Rigid3 X = *FixedCameraPose({{2.5, 5.0}, std::numbers::pi}, FixedMount{{0, 0, 1.0}, 0.0, 0.2});
  DepthPoints points;
  ASSERT_TRUE(camera.CapturePoints(*renderer_, ThreeRooms(), X, &points).ok());
  ASSERT_GT(points.size(), 2000u);
  int wall = 0, sides = 0, floor = 0;
  const std::vector<Vec3> in_map = PointsInMap(points);
  ASSERT_EQ(in_map.size(), points.size());
  for (size_t i = 0; i < in_map.size(); ++i) {
    const Vec3& p = in_map[i];
    const bool on_wall = std::fabs(p.x) < 2e-3, on_side = std::fabs(p.y - 4) < 2e-3 || std::fabs(p.y - 6) < 2e-3;
    const bool on_floor = std::fabs(p.z) < 2e-3;
    EXPECT_TRUE(on_wall || on_side || on_floor) << p.x << " " << p.y << " " << p.z;
    wall += on_wall, sides += on_side, floor += on_floor;
    // A rigid transform: the distance from the sensor is the same in both frames.
    EXPECT_NEAR(Norm(p - X.t), Norm(points.PointOptical(i)), 1e-5);
  }
  EXPECT_GT(wall, 500);
  EXPECT_GT(sides, 100);
  EXPECT_GT(floor, 100);
  EXPECT_EQ(points.X_map_optical.t, X.t);
}

TEST_F(SimRenderDepthCameraTest, ClosedDoorIsAWallToTheDepthCamera) {
  sim::World world = ThreeRooms();  // a copy whose doors we may close
  DepthCamera camera = Camera();
  const Rigid3 X = LevelCamera(7.5, 5.5, -std::numbers::pi / 2);  // facing d_kitchen (y = 4) from 1.5 m
  cv::Mat depth;
  ASSERT_TRUE(camera.CaptureImage(*renderer_, world, X, &depth).ok());
  EXPECT_GT(depth.at<float>(240, 320), 2.5f);  // through the doorway into the kitchen
  ASSERT_TRUE(world.SetDoorOpen("d_kitchen", false).ok());
  ASSERT_TRUE(camera.CaptureImage(*renderer_, world, X, &depth).ok());
  EXPECT_NEAR(depth.at<float>(240, 320), 1.5, 0.01);
}

TEST_F(SimRenderDepthCameraTest, NoiseGrowsWithDepthSquaredAndIsSeeded) {
  constexpr double k = 0.01;  // σ ≈ 2.9 cm at 1.7 m
  constexpr double d = 1.7;   // the west wall at 1.7 m fills the whole view
  const Rigid3 X = LevelCamera(d, 5.0, std::numbers::pi);
  DepthCamera a = Camera(k, 7), b = Camera(k, 7), c = Camera(k, 8);
  DepthPoints pa, pb, pc;
  ASSERT_TRUE(a.CapturePoints(*renderer_, ThreeRooms(), X, &pa).ok());
  ASSERT_TRUE(b.CapturePoints(*renderer_, ThreeRooms(), X, &pb).ok());
  ASSERT_TRUE(c.CapturePoints(*renderer_, ThreeRooms(), X, &pc).ok());
  EXPECT_EQ(pa.xyz_optical_m, pb.xyz_optical_m);
  EXPECT_NE(pa.xyz_optical_m, pc.xyz_optical_m);
  ASSERT_EQ(pa.size(), 4800u);  // 80 × 60, all in range
  double sum = 0, sum2 = 0;
  for (size_t i = 0; i < pa.size(); ++i) {
    const double e = pa.xyz_optical_m[3 * i + 2] - d;
    sum += e, sum2 += e * e;
  }
  const double mean = sum / pa.size(), sd = std::sqrt(sum2 / pa.size() - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.004);
  EXPECT_NEAR(sd, k * d * d, 0.003);
  // A noisy point stays on its pixel's ray.
  const Vec3 p = pa.PointOptical(100);
  DepthPoints clean;
  DepthCamera exact = Camera();
  ASSERT_TRUE(exact.CapturePoints(*renderer_, ThreeRooms(), X, &clean).ok());
  const Vec3 q = clean.PointOptical(100);
  EXPECT_NEAR(p.x / p.z, q.x / q.z, 1e-6);
  EXPECT_NEAR(p.y / p.z, q.y / q.z, 1e-6);
}

TEST_F(SimRenderDepthCameraTest, BadInputIsAnErrorNotACrash) {
  DepthCameraOptions options;
  options.range_min_m = 5.0;
  EXPECT_EQ(DepthCamera::Create(options, 1).status().code(), absl::StatusCode::kInvalidArgument);
  options = {};
  options.point_stride_px = 0;
  EXPECT_FALSE(DepthCamera::Create(options, 1).ok());
  options = {};
  options.noise_stddev_per_m2 = -1;
  EXPECT_FALSE(DepthCamera::Create(options, 1).ok());
  options = {};
  options.intrinsics.fx = 0;
  EXPECT_FALSE(DepthCamera::Create(options, 1).ok());

  DepthCamera camera = Camera();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(camera.PoseOnBase({{nan, 0}, 0}).status().code(), absl::StatusCode::kInvalidArgument);
  Rigid3 X = LevelCamera(1.0, 5.0, 0.0);
  X.t.y = nan;
  DepthPoints points;
  EXPECT_EQ(camera.CapturePoints(*renderer_, ThreeRooms(), X, &points).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(camera.CapturePoints(*renderer_, ThreeRooms(), LevelCamera(1, 5, 0), nullptr).code(),
            absl::StatusCode::kInvalidArgument);
  // The default mount: on the mast at 1 m, looking 20° down.
  const absl::StatusOr<Rigid3> mount = camera.PoseOnBase({{1.0, 5.0}, 0.0});
  ASSERT_TRUE(mount.ok());
  EXPECT_NEAR(mount->t.z, 1.0, 1e-12);
  EXPECT_NEAR(camera.period_s(), 0.1, 1e-12);
}

}  // namespace
}  // namespace avs::sim::render
