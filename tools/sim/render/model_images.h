// The object detector's appearance models (DESIGN.md §5 perception: "model
// images in firmware_config"), made by the same function that textures the
// simulator's objects (label_texture.h), so what the detector learns is what
// the simulated camera shows.
//
// For every label of the vocabulary and each of its five visible faces (front,
// back, left, right, top — the bottom is never seen), model images at two
// scales: the face texture's mip levels 1 and 2, i.e. long side 256 and 128
// pixels, aspect ratio of the face. File names: "<label>_<face>_<px>.png".
// models.yaml indexes them:
//
//   format: 1
//   labels:
//     cereal_box:
//       size_m: [0.19, 0.07, 0.29]      # the label's box: width x, depth y, height z
//       target: true
//       views:
//         - face: front
//           size_m: [0.19, 0.29]        # physical width and height the image covers
//           images:
//             - {file: cereal_box_front_256.png, width_px: 168, height_px: 256}
//             - {file: cereal_box_front_128.png, width_px: 84, height_px: 128}
//
// Paths in the index are relative to the index's directory. Everything is
// deterministic: regenerating gives pixel-identical images and an identical
// index (model_images_test checks the committed set).
#pragma once

#include <array>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core.hpp"
#include "tools/sim/render/label_texture.h"
#include "tools/sim/world/vocabulary.h"

namespace avs::sim::render {

inline constexpr std::array<ObjectFace, 5> kModelFaces = {ObjectFace::kFront, ObjectFace::kBack, ObjectFace::kLeft,
                                                          ObjectFace::kRight, ObjectFace::kTop};
inline constexpr std::array<int, 2> kModelLongSidesPx = {256, 128};
inline constexpr char kModelIndexFileName[] = "models.yaml";

// The model image of a label's face with the given long side: the face
// texture's mip level for kLabelTextureLongSidePx / long_side_px (a power of
// two). InvalidArgument for other sizes or the bottom face.
absl::StatusOr<cv::Mat> ModelImage(sim::ObjectLabel label, ObjectFace face, int long_side_px);
std::string ModelImageFileName(sim::ObjectLabel label, ObjectFace face, int long_side_px);

// The text of models.yaml for the whole vocabulary.
std::string ModelIndexYaml();

// Writes every model image and models.yaml into `dir` (created if missing;
// existing files of the same names are replaced). Internal on failure to
// create or write, naming the path.
absl::Status WriteModelSet(const std::string& dir);

}  // namespace avs::sim::render
