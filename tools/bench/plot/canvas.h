// One drawing API, two outputs: a Canvas records drawing primitives (lines,
// polylines, polygons, rectangles, circles, text) in pixel coordinates and
// writes them both as SVG (text, scalable, one element per primitive) and as a
// PNG rasterised with OpenCV (cv::line / cv::polylines, cv::fillPoly,
// cv::circle, cv::putText with anti-aliasing; cv::imwrite). Both outputs come
// from the same list, in the order drawn (later primitives paint over earlier
// ones), so the SVG and the PNG of a figure show the same thing.
//
// Coordinates: pixels, origin at the top-left corner, x to the right, y down
// (SVG's and OpenCV's convention); sub-pixel positions are kept (SVG) or drawn
// with 4 fractional bits (OpenCV's `shift`). Text is placed by its baseline
// and anchored at its start, middle or end; its width is measured with the
// raster font (TextWidthPx), which the SVG's sans-serif font matches to within
// a few per cent. The raster font is ASCII only: other characters are drawn as
// '?' in the PNG (the SVG keeps them).
//
// Errors: a primitive with a non-finite coordinate, a negative size or width,
// an opacity outside [0, 1], too few points or empty text is not recorded; the
// first such call is remembered (status()) and every output then fails with
// it, naming the primitive's index and kind. Not thread-safe (a value type:
// copy it per thread).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core.hpp"

namespace avs::bench::plot {

struct Color {
  uint8_t r = 0, g = 0, b = 0;
  double opacity = 1.0;  // 0 transparent .. 1 opaque

  Color WithOpacity(double o) const { return {r, g, b, o}; }
  // "#rrggbb" (opacity not included).
  std::string Hex() const;
  friend bool operator==(const Color&, const Color&) = default;
};

inline constexpr Color kWhite{255, 255, 255, 1.0};
inline constexpr Color kBlack{0, 0, 0, 1.0};

struct Point {
  double x = 0.0;
  double y = 0.0;
};

struct Stroke {
  Color color;
  double width_px = 1.0;
  double dash_px = 0.0;  // > 0: dashes and gaps of this length; 0: solid
};

enum class TextAnchor { kStart, kMiddle, kEnd };

struct TextStyle {
  double size_px = 12.0;  // the font size (cap height about 0.72 of it)
  Color color;
  TextAnchor anchor = TextAnchor::kStart;
};

// The width `text` takes at `size_px` (the raster font's metric, used for layout).
double TextWidthPx(const std::string& text, double size_px);

class Canvas {
 public:
  static constexpr int kMaxSidePx = 16384;

  // InvalidArgument unless 1 <= width_px, height_px <= kMaxSidePx and the
  // background's opacity is in [0, 1] (the PNG is always opaque: it shows the
  // background over white).
  static absl::StatusOr<Canvas> Create(int width_px, int height_px, Color background = kWhite);

  // `role` (optional) becomes the SVG element's class attribute (characters
  // other than letters, digits, '-' and '_' are dropped), e.g. "bar", "wall".
  void Line(Point a, Point b, const Stroke& stroke, const std::string& role = "");
  // At least 2 points; open.
  void Polyline(std::vector<Point> points, const Stroke& stroke, const std::string& role = "");
  // At least 3 points; closed; filled and/or outlined.
  void Polygon(std::vector<Point> points, std::optional<Color> fill, std::optional<Stroke> outline,
               const std::string& role = "");
  void Rect(Point top_left, double width_px, double height_px, std::optional<Color> fill,
            std::optional<Stroke> outline, const std::string& role = "");
  void Circle(Point center, double radius_px, std::optional<Color> fill, std::optional<Stroke> outline,
              const std::string& role = "");
  // `anchor_point` is on the text's baseline: its start, middle or end by style.anchor.
  void Text(Point anchor_point, const std::string& text, const TextStyle& style, const std::string& role = "");

  int width_px() const { return width_; }
  int height_px() const { return height_; }
  // Primitives recorded (the background not counted).
  size_t size() const { return items_.size(); }
  // OK, or the first rejected primitive.
  const absl::Status& status() const { return status_; }

  absl::StatusOr<std::string> ToSvg() const;
  // CV_8UC3, BGR, height_px × width_px.
  absl::StatusOr<cv::Mat> ToImage() const;
  absl::Status WriteSvg(const std::string& path) const;
  absl::Status WritePng(const std::string& path) const;
  // `stem`.svg and `stem`.png.
  absl::Status WriteSvgAndPng(const std::string& stem) const;

 private:
  enum class Kind { kLine, kPolyline, kPolygon, kRect, kCircle, kText };
  struct Item {
    Kind kind = Kind::kLine;
    std::vector<Point> points;  // rect: top-left and bottom-right; circle, text: one
    double radius_px = 0.0;
    std::optional<Color> fill;
    std::optional<Stroke> stroke;
    std::string text;
    TextStyle text_style;
    std::string role;
  };

  Canvas(int width_px, int height_px, Color background) : width_(width_px), height_(height_px), background_(background) {}
  static Item Shape(Kind kind, std::vector<Point> points, std::optional<Color> fill, std::optional<Stroke> stroke,
                    const std::string& role);
  // Records `item` if valid, else remembers the first error.
  void Add(Item item);
  absl::Status Check(const Item& item) const;
  void Rasterise(const Item& item, cv::Mat* image) const;

  int width_ = 1, height_ = 1;
  Color background_;
  std::vector<Item> items_;
  absl::Status status_;
  size_t rejected_ = 0;
};

}  // namespace avs::bench::plot
