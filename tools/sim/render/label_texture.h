// Object appearance: a deterministic procedural texture for every face of every
// object label (vocabulary.h), and from the same function the detector's
// appearance models (DESIGN.md §5 perception: model images in firmware_config).
//
// Each face texture is seeded by the label name and the face name only
// (SeedFromName("<label>/<face>")), so every instance of a label looks the same
// in every world and the committed model images stay valid. The patterns are
// built for feature detectors (ORB, SIFT): a flat background with a contrasting
// band carrying the label name, large outlined blobs, a striped block, a
// barcode, scattered glyph-like polygons and lines of text-like marks, in a
// label-specific palette, inside a border. Different labels differ in colours,
// layout and marks.
//
// Face frames (vocabulary.h: an object's front faces its local −y, x along its
// width, z up): a face texture is the face seen head-on from outside, upright —
// for the front, image right is +x and image up is +z; back: right is −x; left
// (the −x face): right is −y; right (+x): right is +y; top: seen from above
// with the front at the bottom of the image (right +x, up +y); bottom: right +x,
// up −y. The texture covers the face exactly; its pixel aspect ratio matches the
// face's (within rounding to a multiple of 4 pixels).
//
// Thread-safety: all functions are pure; LabelFaceTextureShared memoizes in a
// process-wide, mutex-protected cache.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string_view>

#include "opencv2/core.hpp"
#include "tools/sim/render/texture.h"
#include "tools/sim/world/vocabulary.h"

namespace avs::sim::render {

enum class ObjectFace : uint8_t { kFront, kBack, kLeft, kRight, kTop, kBottom };
inline constexpr std::array<ObjectFace, 6> kAllObjectFaces = {ObjectFace::kFront, ObjectFace::kBack,
                                                              ObjectFace::kLeft,  ObjectFace::kRight,
                                                              ObjectFace::kTop,   ObjectFace::kBottom};
std::string_view Name(ObjectFace face);

// The long side of a face texture (level 0), pixels. The bottom face is never
// seen by the robot's cameras in practice and gets a small texture.
inline constexpr int kLabelTextureLongSidePx = 512;
inline constexpr int kBottomTextureLongSidePx = 64;

// Width and height (metres) of the face as its texture shows it.
std::array<double, 2> FaceSizeM(sim::ObjectLabel label, ObjectFace face);
// Pixel size of the face texture (level 0).
std::array<int, 2> FaceTextureSizePx(sim::ObjectLabel label, ObjectFace face);

// The face texture, CV_8UC3 BGR, FaceTextureSizePx. Deterministic.
cv::Mat LabelFaceTexture(sim::ObjectLabel label, ObjectFace face);
// The same as a renderer texture (with mips), generated once per process.
std::shared_ptr<const Texture> LabelFaceTextureShared(sim::ObjectLabel label, ObjectFace face);

}  // namespace avs::sim::render
