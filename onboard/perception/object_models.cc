#include "onboard/perception/object_models.h"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "onboard/common/config.h"
#include "onboard/common/status_macros.h"
#include "opencv2/imgcodecs.hpp"

namespace avs::onboard::perception {
namespace {

using common::ConfigReader;
using common::Range;

bool IsValidLabel(std::string_view label) {
  if (label.empty()) return false;
  for (char c : label) {
    if (std::isspace(static_cast<unsigned char>(c)) || std::iscntrl(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

absl::Status ValidateImage(const ModelImage& image, const std::string& where) {
  if (image.image.empty()) return absl::InvalidArgumentError(absl::StrCat(where, ": image is empty"));
  if (image.image.depth() != CV_8U ||
      (image.image.channels() != 1 && image.image.channels() != 3 && image.image.channels() != 4)) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": image must be 8-bit with 1, 3 or 4 channels, got OpenCV type ", image.image.type()));
  }
  return absl::OkStatus();
}

// Reads one entry of a view's `images` list and the image file it names.
void ParseImage(ConfigReader& r, const std::filesystem::path& dir, ModelImage* out) {
  std::string file;
  int width_px = 0;
  int height_px = 0;
  r.Required("file", &file)
      .Optional("width_px", &width_px, Range{1, 16384})
      .Optional("height_px", &height_px, Range{1, 16384});
  if (!r.ok()) return;
  if (file.empty()) {
    r.Error("file", "expected a file name, got an empty string");
    return;
  }
  const std::filesystem::path path = dir / file;
  cv::Mat image;
  try {
    image = cv::imread(path.string(), cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    r.Error("file", absl::StrCat("cannot read image '", path.string(), "': ", e.what()));
    return;
  }
  if (image.empty()) {
    std::error_code ec;
    const bool exists = std::filesystem::exists(path, ec);
    r.Error("file", absl::StrCat("cannot read image '", path.string(), "'",
                                 exists ? " (not a supported image file)" : " (no such file)"));
    return;
  }
  if (width_px != 0 && image.cols != width_px) {
    r.Error("width_px",
            absl::StrCat("the index says ", width_px, " but '", path.string(), "' is ", image.cols, " pixels wide"));
    return;
  }
  if (height_px != 0 && image.rows != height_px) {
    r.Error("height_px",
            absl::StrCat("the index says ", height_px, " but '", path.string(), "' is ", image.rows, " pixels high"));
    return;
  }
  out->source = path.string();
  out->image = std::move(image);
}

void ParseView(ConfigReader& r, const std::filesystem::path& dir, ModelView* out) {
  std::array<double, 2> size_m{};
  r.Required("face", &out->face).Required("size_m", &size_m);
  if (!r.ok()) return;
  if (out->face.empty()) return r.Error("face", "expected a face name, got an empty string");
  if (!PositiveFinite(size_m[0]) || !PositiveFinite(size_m[1])) {
    return r.Error("size_m", "expected two positive sizes (width, height) in metres");
  }
  out->width_m = size_m[0];
  out->height_m = size_m[1];
  r.List("images", /*required=*/true, [&](ConfigReader& ri, size_t) {
    ModelImage image;
    ParseImage(ri, dir, &image);
    if (ri.ok()) out->images.push_back(std::move(image));
  });
  if (r.ok() && out->images.empty()) r.Error("images", "expected at least one image");
}

void ParseObject(ConfigReader& r, const std::filesystem::path& dir, ObjectModel* out) {
  r.Required("size_m", &out->size_m).Optional("target", &out->target);
  if (!r.ok()) return;
  for (double s : out->size_m) {
    if (!PositiveFinite(s)) return r.Error("size_m", "expected three positive sizes (x, y, z) in metres");
  }
  r.List("views", /*required=*/true, [&](ConfigReader& rv, size_t) {
    ModelView view;
    ParseView(rv, dir, &view);
    if (rv.ok()) out->views.push_back(std::move(view));
  });
  if (r.ok() && out->views.empty()) r.Error("views", "expected at least one view");
}

}  // namespace

double ObjectModel::ThicknessBehind(std::string_view face) const {
  if (face == "front" || face == "back") return size_m[1];
  if (face == "left" || face == "right") return size_m[0];
  if (face == "top" || face == "bottom") return size_m[2];
  return 0.0;
}

const ObjectModel* ModelLibrary::Find(std::string_view label) const {
  for (const ObjectModel& object : objects) {
    if (object.label == label) return &object;
  }
  return nullptr;
}

absl::Status ModelLibrary::Validate() const {
  if (objects.empty()) return absl::InvalidArgumentError("model library has no objects");
  std::set<std::string, std::less<>> labels;
  for (size_t i = 0; i < objects.size(); ++i) {
    const ObjectModel& object = objects[i];
    const std::string where = absl::StrCat("object ", i, " ('", object.label, "')");
    if (!IsValidLabel(object.label)) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": label must be non-empty without whitespace"));
    }
    if (!labels.insert(object.label).second) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": duplicate label"));
    }
    for (double s : object.size_m) {
      if (!PositiveFinite(s)) return absl::InvalidArgumentError(absl::StrCat(where, ": size must be positive"));
    }
    if (object.views.empty()) return absl::InvalidArgumentError(absl::StrCat(where, ": no views"));
    for (size_t v = 0; v < object.views.size(); ++v) {
      const ModelView& view = object.views[v];
      const std::string vwhere = absl::StrCat(where, " view ", v, " ('", view.face, "')");
      if (view.face.empty()) return absl::InvalidArgumentError(absl::StrCat(vwhere, ": empty face name"));
      if (!PositiveFinite(view.width_m) || !PositiveFinite(view.height_m)) {
        return absl::InvalidArgumentError(absl::StrCat(vwhere, ": size must be positive"));
      }
      if (view.images.empty()) return absl::InvalidArgumentError(absl::StrCat(vwhere, ": no images"));
      for (size_t k = 0; k < view.images.size(); ++k) {
        AVS_RETURN_IF_ERROR(
            ValidateImage(view.images[k], absl::StrCat(vwhere, " image ", k, " (", view.images[k].source, ")")));
      }
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<ModelLibrary> LoadModelLibrary(const std::string& index_path) {
  AVS_ASSIGN_OR_RETURN(const common::ConfigDocument doc, common::LoadConfigFile(index_path));
  const std::filesystem::path dir = std::filesystem::path(index_path).parent_path();
  ConfigReader top(doc);
  int format = 0;
  top.Required("format", &format);
  if (top.ok() && format != kModelIndexFormat) {
    top.Error("format",
              absl::StrCat("unsupported model index format ", format, " (this build reads ", kModelIndexFormat, ")"));
  }
  ModelLibrary library;
  if (top.ok() && !top.Has("labels")) top.Error("labels", "missing required key");
  if (top.ok()) {
    // `labels` maps label names (free keys) to objects, so it is walked here
    // rather than through ConfigReader::Section.
    const YAML::Node labels = std::as_const(doc.root)["labels"];
    if (!labels.IsMap() || labels.size() == 0) {
      top.Error("labels", "expected a mapping of label names to object models");
    } else {
      std::set<std::string, std::less<>> seen;
      for (const auto& kv : labels) {
        const std::string where = common::FormatMark(*doc.file, kv.first.Mark());
        if (!kv.first.IsScalar()) {
          return absl::InvalidArgumentError(absl::StrCat(where, ": labels: label names must be plain strings"));
        }
        const std::string label = kv.first.Scalar();
        if (!IsValidLabel(label)) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": labels: '", label, "' is not a valid label (non-empty, no whitespace)"));
        }
        if (!seen.insert(label).second) {
          return absl::InvalidArgumentError(absl::StrCat(where, ": labels.", label, ": duplicate label"));
        }
        ConfigReader r(doc.file, kv.second, absl::StrCat("labels.", label));
        ObjectModel object;
        object.label = label;
        if (r.ok()) ParseObject(r, dir, &object);
        AVS_RETURN_IF_ERROR(r.Finish());
        library.objects.push_back(std::move(object));
      }
    }
  }
  AVS_RETURN_IF_ERROR(top.Finish());
  AVS_RETURN_IF_ERROR(library.Validate());
  return library;
}

}  // namespace avs::onboard::perception
