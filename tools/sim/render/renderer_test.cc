// The renderer, checked against the camera model without any detector: an
// object is drawn exactly where its box projects, with its label's texture on
// its front face; nothing else in the image changes when it is removed; a
// closed door hides what is behind it; pan and tilt move the image as the
// camera geometry says; room appearance shows on the floor; bad input is an
// error. One end-to-end check shows the model images find the rendered object
// (ORB + RANSAC homography), the way the detector will use them.
#include "tools/sim/render/renderer.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/calib3d.hpp"
#include "opencv2/features2d.hpp"
#include "opencv2/imgproc.hpp"
#include "tools/sim/render/label_texture.h"
#include "tools/sim/render/model_images.h"
#include "tools/sim/render/rgb_camera.h"
#include "tools/sim/world/world_file.h"

namespace avs::sim::render {
namespace {

using ::testing::HasSubstr;

sim::World LoadOrDie(const std::string& path) {
  absl::StatusOr<sim::World> w = sim::LoadWorld(path);
  EXPECT_TRUE(w.ok()) << w.status();
  if (!w.ok()) std::abort();
  return *std::move(w);
}

const sim::World& ThreeRooms() {
  static const sim::World* w = new sim::World(LoadOrDie("tools/sim/worlds/three_rooms.yaml"));
  return *w;
}

// The same world without one object.
sim::World Without(const sim::World& world, const std::string& object_id) {
  sim::WorldSpec spec = world.spec();
  std::erase_if(spec.objects, [&](const sim::ObjectSpec& o) { return o.id == object_id; });
  absl::StatusOr<sim::World> w = sim::BuildWorld(std::move(spec));
  EXPECT_TRUE(w.ok()) << w.status();
  return *std::move(w);
}

struct View {
  Pose2 X_map_base;
  double pan = 0.0;
  double tilt = 0.0;
};

// The robot `distance_m` in front of the object's front face, the camera
// (pan 0) aimed at the face centre.
View FacingFront(const sim::Object& o, double distance_m) {
  const Vec2 front = Rotate({0, -1}, o.X_map_object.yaw_rad);
  const Vec2 face = o.X_map_object.p + 0.5 * o.size_m[1] * front;
  const double zc = o.z_m + 0.5 * o.size_m[2];
  const PanTiltUnit unit;
  View v;
  v.X_map_base = {face + distance_m * front, std::atan2(-front.y, -front.x)};
  v.tilt = std::atan2(unit.p_base_center_m.z - zc, distance_m);
  return v;
}

// The corners of a box face in the order top-left, top-right, bottom-right,
// bottom-left as the face texture shows them (label_texture.h): the front face.
std::array<Vec3, 4> FrontCorners(const sim::Object& o) {
  const Vec2 ex = Rotate({1, 0}, o.X_map_object.yaw_rad), ey = Rotate({0, 1}, o.X_map_object.yaw_rad);
  const Vec2 c = o.X_map_object.p;
  const double hx = 0.5 * o.size_m[0], hy = 0.5 * o.size_m[1], z0 = o.z_m, z1 = o.z_m + o.size_m[2];
  auto at = [](Vec2 p, double z) { return Vec3{p.x, p.y, z}; };
  return {at(c - hx * ex - hy * ey, z1), at(c + hx * ex - hy * ey, z1), at(c + hx * ex - hy * ey, z0),
          at(c - hx * ex - hy * ey, z0)};
}

std::vector<Vec3> BoxCorners(const sim::Object& o) {
  std::vector<Vec3> out;
  for (double sx : {-0.5, 0.5}) {
    for (double sy : {-0.5, 0.5}) {
      const Vec2 p = o.X_map_object * Vec2{sx * o.size_m[0], sy * o.size_m[1]};
      out.push_back({p.x, p.y, o.z_m});
      out.push_back({p.x, p.y, o.z_m + o.size_m[2]});
    }
  }
  return out;
}

// A filled mask of the convex hull of projected points, optionally grown
// (dilate > 0) or shrunk (< 0) by |dilate| pixels.
cv::Mat HullMask(const PinholeCamera& camera, const std::vector<Vec3>& points, int dilate) {
  const CameraIntrinsics& K = camera.intrinsics();
  std::vector<cv::Point> px, hull;
  for (const Vec3& p : points) {
    const std::optional<Pixel> q = camera.Project(p);
    EXPECT_TRUE(q.has_value());
    // 1/16 px fixed point for fillConvexPoly's shift argument.
    px.emplace_back(static_cast<int>(std::lround(q->u * 16)), static_cast<int>(std::lround(q->v * 16)));
  }
  cv::convexHull(px, hull);
  cv::Mat mask(K.height_px, K.width_px, CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(mask, hull, cv::Scalar(255), cv::LINE_8, 4);
  if (dilate != 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {2 * std::abs(dilate) + 1, 2 * std::abs(dilate) + 1});
    if (dilate > 0) cv::dilate(mask, mask, k);
    else cv::erode(mask, mask, k);
  }
  return mask;
}

double Ncc(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  cv::Mat fa, fb;
  a.convertTo(fa, CV_64F);
  b.convertTo(fb, CV_64F);
  const double ma = cv::mean(fa, mask)[0], mb = cv::mean(fb, mask)[0];
  double sab = 0, saa = 0, sbb = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      if (!mask.at<uint8_t>(y, x)) continue;
      const double da = fa.at<double>(y, x) - ma, db = fb.at<double>(y, x) - mb;
      sab += da * db, saa += da * da, sbb += db * db;
    }
  }
  return sab / std::sqrt(saa * sbb);
}

cv::Mat Gray(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

class SimRenderRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<Renderer> r = Renderer::Create(ThreeRooms());
    ASSERT_TRUE(r.ok()) << r.status();
    renderer_.emplace(*std::move(r));
    camera_ = *RgbCamera::Create();
  }
  std::optional<Renderer> renderer_;
  RgbCamera camera_ = *RgbCamera::Create();
};

TEST_F(SimRenderRendererTest, ObjectAppearsExactlyWhereItProjectsWithItsTexture) {
  const sim::World& world = ThreeRooms();
  const int index = world.FindObject("k_microwave");
  ASSERT_GE(index, 0);
  const sim::Object& o = world.objects()[static_cast<size_t>(index)];
  const View view = FacingFront(o, 1.2);
  const absl::StatusOr<PinholeCamera> camera = camera_.At(view.X_map_base, view.pan, view.tilt);
  ASSERT_TRUE(camera.ok()) << camera.status();

  cv::Mat with, ids;
  ASSERT_TRUE(renderer_->RenderColor(world, *camera, &with, &ids).ok());
  ASSERT_EQ(with.type(), CV_8UC3);
  ASSERT_EQ(with.size(), cv::Size(640, 480));

  // 1. The pixels showing the object are exactly its projected silhouette (the
  //    convex hull of its projected corners), up to a pixel at the outline.
  const int32_t object_id = EncodeSurfaceId(SurfaceKind::kObject, index);
  const cv::Mat shows_object = ids == object_id;
  const cv::Mat inner = HullMask(*camera, BoxCorners(o), -1), outer = HullMask(*camera, BoxCorners(o), 1);
  const int inner_n = cv::countNonZero(inner);
  ASSERT_GT(inner_n, 20000);  // a 0.48 m face at 1.2 m: ~300 × 180 px
  cv::Mat inner_missed, outside_hit;
  cv::bitwise_and(inner, ~shows_object, inner_missed);
  cv::bitwise_and(~outer, shows_object, outside_hit);
  EXPECT_EQ(cv::countNonZero(inner_missed), 0);
  EXPECT_EQ(cv::countNonZero(outside_hit), 0);

  // 2. Inside the projected front face, the image is the label's front texture
  //    (warped by the face's homography), scaled by the face's shading.
  const std::array<Vec3, 4> corners = FrontCorners(o);
  std::vector<cv::Point2f> image_quad;
  for (const Vec3& c : corners) {
    const Pixel p = *camera->Project(c);
    image_quad.emplace_back(static_cast<float>(p.u), static_cast<float>(p.v));
  }
  const cv::Mat texture = *ModelImage(o.label, ObjectFace::kFront, 256);
  const float tw = static_cast<float>(texture.cols), th = static_cast<float>(texture.rows);
  // Texture pixel centres: the face spans [-0.5, w - 0.5] in OpenCV pixel coordinates.
  const std::vector<cv::Point2f> texture_quad = {{-0.5f, -0.5f}, {tw - 0.5f, -0.5f}, {tw - 0.5f, th - 0.5f}, {-0.5f, th - 0.5f}};
  const cv::Mat H = cv::getPerspectiveTransform(texture_quad, image_quad);
  cv::Mat expected;
  cv::warpPerspective(texture, expected, H, with.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  std::vector<cv::Point> quad_px;
  for (const cv::Point2f& p : image_quad) quad_px.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  cv::Mat face_mask(with.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(face_mask, quad_px, cv::Scalar(255));
  cv::erode(face_mask, face_mask, cv::getStructuringElement(cv::MORPH_RECT, {7, 7}));
  ASSERT_GT(cv::countNonZero(face_mask), 20000);
  const double ncc = Ncc(Gray(with), Gray(expected), face_mask);
  EXPECT_GT(ncc, 0.85) << "rendered front face does not match the label texture";
  // The brightness ratio is the front face's shade times the distance falloff.
  const ShadingOptions shading;
  const Vec2 front = Rotate({0, -1}, o.X_map_object.yaw_rad);
  const double gain = FaceShade(shading, {front.x, front.y, 0}) * DistanceFalloff(shading, 1.2);
  const double ratio = cv::mean(Gray(with), face_mask)[0] / cv::mean(Gray(expected), face_mask)[0];
  EXPECT_NEAR(ratio, gain, 0.05);
  // Per channel too: the colours, not just the pattern.
  for (int c = 0; c < 3; ++c) {
    cv::Mat a, b;
    cv::extractChannel(with, a, c);
    cv::extractChannel(expected, b, c);
    EXPECT_GT(Ncc(a, b, face_mask), 0.8) << "channel " << c;
  }
  // Another label's texture in the same place does not match.
  cv::Mat wrong;
  cv::warpPerspective(*ModelImage(sim::ObjectLabel::kCoffeeMachine, ObjectFace::kFront, 256), wrong,
                      cv::getPerspectiveTransform(texture_quad, image_quad), with.size());
  EXPECT_LT(std::fabs(Ncc(Gray(with), Gray(wrong), face_mask)), 0.3);

  // 3. Without the object, every pixel outside its silhouette is unchanged and
  //    the face region shows something else.
  const sim::World bare = Without(world, "k_microwave");
  absl::StatusOr<Renderer> bare_renderer = Renderer::Create(bare);
  ASSERT_TRUE(bare_renderer.ok());
  cv::Mat without;
  ASSERT_TRUE(bare_renderer->RenderColor(bare, *camera, &without).ok());
  cv::Mat diff, changed;
  cv::absdiff(with, without, diff);
  cv::cvtColor(diff, changed, cv::COLOR_BGR2GRAY);
  cv::Mat changed_outside;
  cv::bitwise_and(changed > 0, ~outer, changed_outside);
  EXPECT_EQ(cv::countNonZero(changed_outside), 0);
  EXPECT_GT(cv::mean(changed, face_mask)[0], 25.0);
}

TEST_F(SimRenderRendererTest, ClosedDoorHidesWhatIsBehindIt) {
  // A plant in the kitchen straight behind d_kitchen (7.5, 4.0), seen from the corridor.
  sim::ObjectSpec plant;
  plant.id = "behind_door";
  plant.label = sim::ObjectLabel::kPlant;
  plant.position = std::array<double, 3>{7.5, 2.0, 0.0};
  absl::StatusOr<sim::World> world = sim::WithObjects(ThreeRooms(), {plant});
  ASSERT_TRUE(world.ok()) << world.status();
  absl::StatusOr<Renderer> renderer = Renderer::Create(*world);
  ASSERT_TRUE(renderer.ok());
  const int plant_index = world->FindObject("behind_door");
  const int door = world->FindDoor("d_kitchen");
  const View view{{{7.5, 5.6}, -std::numbers::pi / 2}, 0.0, 0.35};
  const PinholeCamera camera = *camera_.At(view.X_map_base, view.pan, view.tilt);

  cv::Mat open_img, open_ids, closed_img, closed_ids;
  ASSERT_TRUE(renderer->RenderColor(*world, camera, &open_img, &open_ids).ok());
  const int plant_pixels = cv::countNonZero(open_ids == EncodeSurfaceId(SurfaceKind::kObject, plant_index));
  EXPECT_GT(plant_pixels, 2000) << "the plant should be visible through the open door";

  ASSERT_TRUE(world->SetDoorOpen("d_kitchen", false).ok());
  ASSERT_TRUE(renderer->RenderColor(*world, camera, &closed_img, &closed_ids).ok());
  EXPECT_EQ(cv::countNonZero(closed_ids == EncodeSurfaceId(SurfaceKind::kObject, plant_index)), 0);
  // Nothing of the kitchen is visible any more...
  for (int i = 0; i < static_cast<int>(world->rooms().size()); ++i) {
    if (world->rooms()[static_cast<size_t>(i)].id != "kitchen") continue;
    EXPECT_EQ(cv::countNonZero(closed_ids == EncodeSurfaceId(SurfaceKind::kFloor, i)), 0);
    EXPECT_GT(cv::countNonZero(open_ids == EncodeSurfaceId(SurfaceKind::kFloor, i)), 1000);
  }
  // ... and the door leaf fills the opening's projection.
  const sim::Door& d = world->doors()[static_cast<size_t>(door)];
  const std::vector<Vec3> leaf = {{d.jamb_a.x, d.jamb_a.y, 0.0}, {d.jamb_b.x, d.jamb_b.y, 0.0},
                                  {d.jamb_b.x, d.jamb_b.y, world->door_height_m()},
                                  {d.jamb_a.x, d.jamb_a.y, world->door_height_m()}};
  cv::Mat leaf_mask = HullMask(camera, leaf, -1), visible_leaf;
  cv::bitwise_and(leaf_mask, cv::Mat(480, 640, CV_8U, cv::Scalar(255)), visible_leaf);
  const int leaf_n = cv::countNonZero(visible_leaf);
  ASSERT_GT(leaf_n, 10000);
  cv::Mat door_px;
  cv::bitwise_and(closed_ids == EncodeSurfaceId(SurfaceKind::kDoor, door), visible_leaf, door_px);
  EXPECT_EQ(cv::countNonZero(door_px), leaf_n);
  cv::Mat diff;
  cv::absdiff(Gray(open_img), Gray(closed_img), diff);
  EXPECT_GT(cv::mean(diff, visible_leaf)[0], 15.0);
}

TEST_F(SimRenderRendererTest, PanAndTiltShiftTheImageAsTheGeometrySays) {
  const sim::World& world = ThreeRooms();
  const Pose2 pose{{2.0, 5.0}, 0.0};  // corridor, looking east along it
  const double delta = 3.0 * kDegToRad;
  const CameraIntrinsics& K = camera_.intrinsics();
  cv::Mat base, panned, tilted;
  ASSERT_TRUE(camera_.Capture(*renderer_, world, pose, 0.0, 0.1, &base).ok());
  ASSERT_TRUE(camera_.Capture(*renderer_, world, pose, delta, 0.1, &panned).ok());
  ASSERT_TRUE(camera_.Capture(*renderer_, world, pose, 0.0, 0.1 + delta, &tilted).ok());
  const cv::Rect centre(320 - 128, 240 - 128, 256, 256);
  auto shift = [&](const cv::Mat& a, const cv::Mat& b) {
    cv::Mat fa, fb;
    Gray(a)(centre).convertTo(fa, CV_32F);
    Gray(b)(centre).convertTo(fb, CV_32F);
    cv::Mat window;
    cv::createHanningWindow(window, fa.size(), CV_32F);
    return cv::phaseCorrelate(fa, fb, window);
  };
  // Turning left by δ moves the scene right by ≈ fx·tan δ (≈ 40 px) at the centre.
  const cv::Point2d p = shift(base, panned);
  EXPECT_NEAR(p.x, K.fx * std::tan(delta), 1.5);
  EXPECT_NEAR(p.y, 0.0, 1.5);
  // Tilting down moves it up by ≈ fy·tan δ (the base view is already tilted by
  // 0.1 rad, which changes the factor by < 1 %).
  const cv::Point2d t = shift(base, tilted);
  EXPECT_NEAR(t.x, 0.0, 1.5);
  EXPECT_NEAR(t.y, -K.fy * std::tan(delta), 1.5);
}

TEST_F(SimRenderRendererTest, RoomAppearanceShowsOnTheFloor) {
  const sim::World& world = ThreeRooms();
  // Looking down at the floor in the middle of office2 (wood, [150, 110, 70]
  // by the world file) and of office1 (drawn from the office distribution).
  for (const char* room_id : {"office2", "office1"}) {
    const int room = world.FindRoom(room_id);
    const sim::Room& r = world.rooms()[static_cast<size_t>(room)];
    const Vec2 centre = 0.5 * (r.bounds.min + r.bounds.max);
    cv::Mat img, ids;
    ASSERT_TRUE(camera_.Capture(*renderer_, world, {centre, 0.3}, 0.0, 80.0 * kDegToRad, &img, &ids).ok());
    const cv::Mat floor_mask = ids == EncodeSurfaceId(SurfaceKind::kFloor, room);
    ASSERT_GT(cv::countNonZero(floor_mask), 100000) << room_id;
    const RoomLook& look = renderer_->scene().room_looks[static_cast<size_t>(room)];
    const ShadingOptions shading;
    const double gain = FaceShade(shading, {0, 0, 1}) * DistanceFalloff(shading, 1.4);
    const cv::Scalar m = cv::mean(img, floor_mask);
    EXPECT_NEAR(m[2], gain * look.floor_rgb[0], 20) << room_id;  // BGR
    EXPECT_NEAR(m[1], gain * look.floor_rgb[1], 20) << room_id;
    EXPECT_NEAR(m[0], gain * look.floor_rgb[2], 20) << room_id;
  }
  EXPECT_EQ(renderer_->scene().room_looks[static_cast<size_t>(world.FindRoom("office2"))].floor_pattern,
            sim::FloorPattern::kWood);
}

TEST_F(SimRenderRendererTest, RenderingIsDeterministic) {
  const sim::World& world = ThreeRooms();
  cv::Mat a, b;
  ASSERT_TRUE(camera_.Capture(*renderer_, world, {{3.0, 5.0}, 0.4}, 0.5, 0.2, &a).ok());
  absl::StatusOr<Renderer> other = Renderer::Create(world);
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(camera_.Capture(*other, world, {{3.0, 5.0}, 0.4}, 0.5, 0.2, &b).ok());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  // And something was drawn everywhere: inside the floor the camera never sees the background.
  cv::Mat ids;
  ASSERT_TRUE(camera_.Capture(*renderer_, world, {{3.0, 5.0}, 0.4}, 0.5, 0.2, &a, &ids).ok());
  EXPECT_EQ(cv::countNonZero(ids == kNoSurface), 0);
}

TEST_F(SimRenderRendererTest, ModelImagesFindTheRenderedObject) {
  const sim::World& world = ThreeRooms();
  const int index = world.FindObject("k_microwave");
  const sim::Object& o = world.objects()[static_cast<size_t>(index)];
  // 1.5 m in front and 0.4 m to the side (a 15° oblique view), the face off the image centre.
  const Vec2 front = Rotate({0, -1}, o.X_map_object.yaw_rad), side = Rotate({1, 0}, o.X_map_object.yaw_rad);
  const Vec2 face = o.X_map_object.p + 0.5 * o.size_m[1] * front;
  const Vec2 at = face + 1.5 * front + 0.4 * side;
  const Vec2 look = face - at;
  const double tilt = std::atan2(1.4 - (o.z_m + 0.5 * o.size_m[2]), sim::Norm(look));
  const PinholeCamera camera = *camera_.At({at, std::atan2(look.y, look.x)}, 0.08, tilt);
  cv::Mat img;
  ASSERT_TRUE(renderer_->RenderColor(world, camera, &img).ok());

  cv::Ptr<cv::ORB> orb = cv::ORB::create(3000);
  std::vector<cv::KeyPoint> kp_img;
  cv::Mat desc_img;
  orb->detectAndCompute(Gray(img), cv::noArray(), kp_img, desc_img);
  auto inliers = [&](sim::ObjectLabel label, cv::Mat* H_out) {
    const cv::Mat model = *ModelImage(label, ObjectFace::kFront, 256);
    std::vector<cv::KeyPoint> kp;
    cv::Mat desc;
    orb->detectAndCompute(Gray(model), cv::noArray(), kp, desc);
    std::vector<std::vector<cv::DMatch>> knn;
    cv::BFMatcher(cv::NORM_HAMMING).knnMatch(desc, desc_img, knn, 2);
    std::vector<cv::Point2f> src, dst;
    for (const auto& m : knn) {
      if (m.size() == 2 && m[0].distance < 0.8f * m[1].distance) {
        src.push_back(kp[static_cast<size_t>(m[0].queryIdx)].pt);
        dst.push_back(kp_img[static_cast<size_t>(m[0].trainIdx)].pt);
      }
    }
    if (src.size() < 4) return 0;
    cv::Mat mask;
    const cv::Mat H = cv::findHomography(src, dst, cv::RANSAC, 4.0, mask);
    if (H_out) *H_out = H;
    return H.empty() ? 0 : cv::countNonZero(mask);
  };
  cv::Mat H;
  const int good = inliers(o.label, &H);
  EXPECT_GE(good, 25);
  ASSERT_FALSE(H.empty());
  // The homography puts the model's corners on the projected face corners.
  const cv::Mat model = *ModelImage(o.label, ObjectFace::kFront, 256);
  const float w = static_cast<float>(model.cols), h = static_cast<float>(model.rows);
  std::vector<cv::Point2f> model_corners = {{-0.5f, -0.5f}, {w - 0.5f, -0.5f}, {w - 0.5f, h - 0.5f}, {-0.5f, h - 0.5f}}, mapped;
  cv::perspectiveTransform(model_corners, mapped, H);
  const std::array<Vec3, 4> corners = FrontCorners(o);
  for (size_t k = 0; k < 4; ++k) {
    const Pixel p = *camera.Project(corners[k]);
    EXPECT_NEAR(mapped[k].x, p.u, 6.0) << "corner " << k;
    EXPECT_NEAR(mapped[k].y, p.v, 6.0) << "corner " << k;
  }
  // Other labels' models do not find it.
  for (sim::ObjectLabel other : {sim::ObjectLabel::kCerealBox, sim::ObjectLabel::kCoffeeMachine,
                                 sim::ObjectLabel::kPrinter, sim::ObjectLabel::kMonitor}) {
    EXPECT_LT(inliers(other, nullptr), 12) << sim::Name(other);
  }
}

TEST_F(SimRenderRendererTest, BadInputIsAnErrorNotACrash) {
  const sim::World& world = ThreeRooms();
  cv::Mat img;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(camera_.Capture(*renderer_, world, {{nan, 5.0}, 0.0}, 0, 0, &img).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(camera_.Capture(*renderer_, world, {{1.0, 5.0}, nan}, 0, 0, &img).code(), absl::StatusCode::kInvalidArgument);
  const absl::Status tilt = camera_.Capture(*renderer_, world, {{1.0, 5.0}, 0.0}, 0, 1.6, &img);
  EXPECT_EQ(tilt.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(tilt.message()), HasSubstr("tilt"));
  EXPECT_EQ(camera_.Capture(*renderer_, world, {{1.0, 5.0}, 0.0}, 0, 0, nullptr).code(),
            absl::StatusCode::kInvalidArgument);
  // A camera pose that is not a rotation.
  Rigid3 X = *PanTiltCameraPose({{1.0, 5.0}, 0.0}, 0, 0, PanTiltUnit{});
  X.R.m[4] = 3.0;
  EXPECT_EQ(renderer_->RenderColor(world, PinholeCamera(DefaultRgbIntrinsics(), X), &img).code(),
            absl::StatusCode::kInvalidArgument);
  CameraIntrinsics K = DefaultRgbIntrinsics();
  K.width_px = -4;
  EXPECT_EQ(renderer_->RenderColor(world, PinholeCamera(K, *PanTiltCameraPose({{1, 5}, 0}, 0, 0, PanTiltUnit{})), &img)
                .code(),
            absl::StatusCode::kInvalidArgument);
  // Another world than the renderer's.
  const sim::World bigger = LoadOrDie("tools/sim/worlds/cas_floor.yaml");
  const absl::Status other = camera_.Capture(*renderer_, bigger, {{1.0, 6.0}, 0.0}, 0, 0, &img);
  EXPECT_EQ(other.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(other.message()), HasSubstr("three_rooms"));
  // Invalid shading options.
  ShadingOptions shading;
  shading.ambient = 2.0;
  EXPECT_EQ(Renderer::Create(world, shading).status().code(), absl::StatusCode::kInvalidArgument);
  shading = {};
  shading.light_direction_map = {0, 0, 0};
  EXPECT_FALSE(Renderer::Create(world, shading).ok());
  // A camera outside the floor or inside a wall still renders (whatever it sees).
  EXPECT_TRUE(camera_.Capture(*renderer_, world, {{-5.0, -5.0}, 0.7}, 0, 0, &img).ok());
  EXPECT_TRUE(camera_.Capture(*renderer_, world, {{0.0, 5.0}, 0.0}, 0, 0, &img).ok());
}

TEST(SimRenderSurfaceIdTest, IdsRoundTripIncludingLintels) {
  for (SurfaceKind kind : {SurfaceKind::kFloor, SurfaceKind::kWall, SurfaceKind::kDoor, SurfaceKind::kObject}) {
    for (int index : {0, 1, 4095, 0x7FFFFF, -1, -15}) {
      const int32_t id = EncodeSurfaceId(kind, index);
      EXPECT_NE(id, kNoSurface);
      EXPECT_EQ(SurfaceIdKind(id), kind);
      EXPECT_EQ(SurfaceIdIndex(id), index);
    }
  }
  // Every polygon of a scene carries the id of what it belongs to; lintels are walls −1 − door.
  const absl::StatusOr<Scene> scene = BuildScene(ThreeRooms());
  ASSERT_TRUE(scene.ok());
  int lintels = 0;
  for (const ScenePolygon& p : scene->polygons) {
    ASSERT_NE(p.surface_id, kNoSurface);
    if (SurfaceIdKind(p.surface_id) == SurfaceKind::kWall && SurfaceIdIndex(p.surface_id) < 0) {
      ++lintels;
      EXPECT_LT(-1 - SurfaceIdIndex(p.surface_id), static_cast<int>(ThreeRooms().doors().size()));
    }
    EXPECT_EQ(p.door >= 0, SurfaceIdKind(p.surface_id) == SurfaceKind::kDoor);
  }
  EXPECT_EQ(lintels, 2 * static_cast<int>(ThreeRooms().doors().size()));  // both sides of each
}

TEST_F(SimRenderRendererTest, AnyValidCameraPoseRendersWithoutCrashing) {
  // Cameras anywhere in and around the floor — inside walls and furniture, on
  // wall planes, far outside — in any orientation, at several image sizes.
  const sim::World& world = ThreeRooms();
  Rng rng(2024);
  cv::Mat img, ids, depth;
  for (int k = 0; k < 300; ++k) {
    Vec3 q{rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)};
    const double angle = rng.Uniform(-std::numbers::pi, std::numbers::pi);
    q = Normalized(q);
    // Rodrigues: rotation by `angle` about q.
    const Mat3 K{{0, -q.z, q.y, q.z, 0, -q.x, -q.y, q.x, 0}};
    const Mat3 K2 = K * K;
    Mat3 R;
    for (size_t i = 0; i < 9; ++i) R.m[i] += std::sin(angle) * K.m[i] + (1 - std::cos(angle)) * K2.m[i];
    Vec3 t{rng.Uniform(-3, 19), rng.Uniform(-3, 13), rng.Uniform(-1, 4)};
    if (k % 10 == 0) t = {4.0, rng.Uniform(0, 10), 1.2};      // on the plane of a wall
    if (k % 10 == 1) t = {12.0, 5.0, rng.Uniform(0, 2.5)};   // in the east doorway
    CameraIntrinsics intr = k % 3 == 0 ? DefaultRgbIntrinsics() : CameraIntrinsics::FromFov(1 + k % 97, 1 + k % 61, 1.0, 0.8);
    const PinholeCamera camera(intr, {R, t});
    ASSERT_TRUE(renderer_->RenderColor(world, camera, &img, &ids).ok()) << k;
    ASSERT_TRUE(renderer_->RenderDepth(world, camera, &depth).ok()) << k;
    EXPECT_EQ(img.size(), cv::Size(intr.width_px, intr.height_px));
    for (int y = 0; y < depth.rows; ++y) {
      for (int x = 0; x < depth.cols; ++x) {
        const float z = depth.at<float>(y, x);
        ASSERT_TRUE(z > 0) << "depth must be positive or +inf, got " << z << " at pose " << k;
        // A pixel shows a surface exactly when it has a finite depth.
        ASSERT_EQ(std::isfinite(z), ids.at<int32_t>(y, x) != kNoSurface) << k;
      }
    }
  }
}

}  // namespace
}  // namespace avs::sim::render
