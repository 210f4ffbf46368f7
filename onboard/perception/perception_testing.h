// Test and benchmark helpers for onboard perception (never linked into the
// robot): the simulator's model images as a ModelLibrary built in memory,
// cluttered synthetic backgrounds, and a planar object face placed into an
// image (and a registered depth image) at a known pose, with the ground truth.
//
// The synthetic views are exact: the face is drawn by cv::warpPerspective with
// the homography its pose induces, and the depth image holds the face plane's
// true depth, so a detector can be held to the pose it was given.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "onboard/perception/camera_geometry.h"
#include "onboard/perception/object_models.h"
#include "opencv2/core.hpp"
#include "opencv2/imgproc.hpp"
#include "tools/sim/render/label_texture.h"
#include "tools/sim/render/model_images.h"
#include "tools/sim/world/vocabulary.h"

namespace avs::onboard::perception::testing {

// The simulator's camera (DESIGN.md §6): 640×480, 45° horizontal FOV.
inline CameraIntrinsics RgbIntrinsics() {
  return CameraIntrinsics::FromHorizontalFov(640, 480, 45.0 * 3.14159265358979323846 / 180.0);
}

// The models of `labels` (all labels if empty) exactly as avs-modelgen writes
// them (tools/sim/render/model_images.h), built in memory.
inline ModelLibrary SimModels(const std::vector<std::string>& labels = {}) {
  namespace render = avs::sim::render;
  ModelLibrary library;
  for (const sim::ObjectLabelInfo& info : sim::AllObjectLabels()) {
    const std::string name(info.name);
    if (!labels.empty() && std::find(labels.begin(), labels.end(), name) == labels.end()) continue;
    ObjectModel object;
    object.label = name;
    object.size_m = info.size_m;
    object.target = info.is_target;
    for (render::ObjectFace face : render::kModelFaces) {
      const auto [w_m, h_m] = render::FaceSizeM(info.label, face);
      ModelView view{std::string(render::Name(face)), w_m, h_m, {}};
      for (int long_side : render::kModelLongSidesPx) {
        view.images.push_back({render::ModelImageFileName(info.label, face, long_side),
                               *render::ModelImage(info.label, face, long_side)});
      }
      object.views.push_back(std::move(view));
    }
    library.objects.push_back(std::move(object));
  }
  return library;
}

// The full-resolution (512 px) texture of a label's face: what the simulated
// camera samples from, sharper than any model image.
inline cv::Mat FaceTexture(const std::string& label, const std::string& face) {
  namespace render = avs::sim::render;
  for (render::ObjectFace f : render::kAllObjectFaces) {
    if (render::Name(f) == face) return render::LabelFaceTexture(*sim::ParseObjectLabel(label), f);
  }
  return {};
}

// A cluttered BGR background: a gradient, random rectangles, ellipses, lines
// and text-like marks, deterministic for a seed; `density` scales how many
// (1: about 125 shapes over the image, dense enough that every part of it is
// full of high-contrast corners).
inline cv::Mat Clutter(cv::Size size, uint64_t seed, double density = 1.0) {
  cv::RNG rng(seed);
  cv::Mat image(size, CV_8UC3);
  for (int r = 0; r < size.height; ++r) {
    const auto shade = static_cast<uint8_t>(90 + 80 * r / size.height);
    image.row(r).setTo(cv::Scalar(shade, shade - 10, shade + 10));
  }
  auto colour = [&rng] { return cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256)); };
  auto point = [&] { return cv::Point(rng.uniform(0, size.width), rng.uniform(0, size.height)); };
  auto count = [density](int n) { return static_cast<int>(std::lround(n * density)); };
  for (int i = 0; i < count(40); ++i) cv::rectangle(image, point(), point(), colour(), cv::FILLED);
  for (int i = 0; i < count(30); ++i) {
    cv::ellipse(image, point(), cv::Size(rng.uniform(5, 60), rng.uniform(5, 60)), rng.uniform(0, 180), 0, 360, colour(),
                rng.uniform(0, 2) ? cv::FILLED : 2);
  }
  for (int i = 0; i < count(40); ++i) cv::line(image, point(), point(), colour(), rng.uniform(1, 4));
  for (int i = 0; i < count(15); ++i) {
    std::string text;
    for (int k = 0; k < 6; ++k) text += static_cast<char>('A' + rng.uniform(0, 26));
    cv::putText(image, text, point(), cv::FONT_HERSHEY_SIMPLEX, rng.uniform(0.4, 1.5), colour(), 2);
  }
  return image;
}

// A face frame's rotation in camera_optical: head-on (face x right, y down,
// z away from the camera) turned by `yaw_rad` about the image's vertical axis
// (y), then `pitch_rad` about x, then `roll_rad` about the optical axis.
inline cv::Matx33d FaceRotation(double yaw_rad, double pitch_rad = 0.0, double roll_rad = 0.0) {
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  const double cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  const cv::Matx33d Ry(cy, 0, sy, 0, 1, 0, -sy, 0, cy);
  const cv::Matx33d Rx(1, 0, 0, 0, cp, -sp, 0, sp, cp);
  const cv::Matx33d Rz(cr, -sr, 0, sr, cr, 0, 0, 0, 1);
  return Rz * Rx * Ry;
}

struct PlacedFace {
  std::array<cv::Point2d, 4> quad_px;  // image of the face's corners (tl, tr, br, bl)
  cv::Point2d center_px;
  cv::Vec3d p_optical_face_m;  // face centre
  cv::Matx33d R_optical_face;
};

// Draws `texture` (covering a width_m × height_m face) into `scene` with the
// face centre at p_optical_face_m and orientation R_optical_face, and writes
// the face plane's depth into `depth` (CV_32FC1, same size) where the face is.
inline PlacedFace PlaceFace(const cv::Mat& texture, double width_m, double height_m, const cv::Matx33d& R,
                            const cv::Vec3d& t, const CameraIntrinsics& K, cv::Mat* scene, cv::Mat* depth) {
  PlacedFace out;
  out.p_optical_face_m = t;
  out.R_optical_face = R;
  const double hw = 0.5 * width_m, hh = 0.5 * height_m;
  const std::array<cv::Vec3d, 4> corners{cv::Vec3d(-hw, -hh, 0), cv::Vec3d(hw, -hh, 0), cv::Vec3d(hw, hh, 0),
                                         cv::Vec3d(-hw, hh, 0)};
  std::vector<cv::Point2f> dst;
  for (size_t i = 0; i < 4; ++i) {
    const cv::Vec3d p = R * corners[i] + t;
    out.quad_px[i] = *Project(K, p);
    dst.emplace_back(out.quad_px[i]);
  }
  out.center_px = *Project(K, t);
  // Prefilter like a mip-mapping renderer: shrink the texture (area
  // averaging) to about the face's largest image size before warping.
  double longest_px = 1.0;
  for (size_t i = 0; i < 4; ++i) {
    const cv::Point2d e = out.quad_px[(i + 1) % 4] - out.quad_px[i];
    longest_px = std::max(longest_px, std::hypot(e.x, e.y));
  }
  cv::Mat source = texture;
  const double shrink = longest_px / std::max(texture.cols, texture.rows);
  if (shrink < 1.0) {
    cv::resize(texture, source, cv::Size(), shrink, shrink, cv::INTER_AREA);
  }
  const float w = static_cast<float>(source.cols), h = static_cast<float>(source.rows);
  const std::vector<cv::Point2f> src{{-0.5F, -0.5F}, {w - 0.5F, -0.5F}, {w - 0.5F, h - 0.5F}, {-0.5F, h - 0.5F}};
  const cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::Mat warped;
  cv::Mat mask;
  cv::warpPerspective(source, warped, H, scene->size(), cv::INTER_LINEAR);
  cv::warpPerspective(cv::Mat(source.size(), CV_8UC1, cv::Scalar(255)), mask, H, scene->size(), cv::INTER_NEAREST);
  warped.copyTo(*scene, mask);
  if (depth != nullptr) {
    // Depth of the plane n·p = n·t along each pixel's ray.
    const cv::Vec3d n = R * cv::Vec3d(0, 0, 1);
    const double offset = n.dot(t);
    for (int r = 0; r < depth->rows; ++r) {
      for (int c = 0; c < depth->cols; ++c) {
        if (!mask.at<uint8_t>(r, c)) continue;
        const cv::Vec3d ray((c - K.cx) / K.fx, (r - K.cy) / K.fy, 1.0);
        depth->at<float>(r, c) = static_cast<float>(offset / n.dot(ray));
      }
    }
  }
  return out;
}

}  // namespace avs::onboard::perception::testing
