// The object detector's appearance models (DESIGN.md §5 "Perception": each
// label's model images in firmware_config): for every label, its physical box
// and one or more views — a planar face of the object seen head-on and upright,
// with the face's physical width and height — each with one or more images
// (e.g. the same face at several resolutions).
//
// On disk the models are an index, models.yaml, next to the images (the format
// avs-modelgen writes, tools/sim/render/model_images.h):
//
//   format: 1
//   labels:
//     cereal_box:
//       size_m: [0.19, 0.07, 0.29]   # box: width x, depth y, height z (metres)
//       target: true                 # optional, default false: a search target
//       views:
//         - face: front              # front | back | left | right | top | bottom | any name
//           size_m: [0.19, 0.29]     # physical width and height the image covers
//           images:
//             - {file: cereal_box_front_256.png, width_px: 168, height_px: 256}
//
// `file` is relative to the index's directory; width_px / height_px are
// optional and, when given, must match the image. Loading validates
// everything once and reports the first problem as
// "models.yaml:LINE:COL: labels.cereal_box.views[0].images[1].file: cannot read image '…'";
// unknown and duplicate keys are errors.
//
// Invariants of a validated ModelLibrary: at least one object; labels unique,
// non-empty, without whitespace; every object has a positive finite box and at
// least one view; every view a non-empty face name, positive finite size and
// at least one image; every image non-empty 8-bit with 1, 3 or 4 channels.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core.hpp"

namespace avs::onboard::perception {

inline constexpr int kModelIndexFormat = 1;

struct ModelImage {
  // Where the image came from ("path/to/file.png", or a name given by the
  // caller), for messages.
  std::string source;
  cv::Mat image;  // CV_8UC1 (grey), CV_8UC3 (BGR) or CV_8UC4 (BGRA)
};

struct ModelView {
  std::string face;
  double width_m = 0.0;   // physical extent of the image's width ...
  double height_m = 0.0;  // ... and height
  std::vector<ModelImage> images;
};

struct ObjectModel {
  std::string label;
  std::array<double, 3> size_m{};  // box: width x, depth y, height z
  bool target = false;
  std::vector<ModelView> views;

  // The object's extent perpendicular to a face (front/back: depth y,
  // left/right: width x, top/bottom: height z), i.e. how far the object's
  // centre lies behind the face's centre; 0 for other face names.
  double ThicknessBehind(std::string_view face) const;
};

struct ModelLibrary {
  std::vector<ObjectModel> objects;

  // The object of `label`, or nullptr.
  const ObjectModel* Find(std::string_view label) const;
  // Checks the invariants above; InvalidArgument naming the object, view and
  // image at fault.
  absl::Status Validate() const;
};

// Loads models.yaml and every image it names. InvalidArgument (file:line:col:
// key path: what) for a malformed index, a missing or unreadable image or a
// size mismatch; NotFound if the index itself cannot be opened.
absl::StatusOr<ModelLibrary> LoadModelLibrary(const std::string& index_path);

}  // namespace avs::onboard::perception
