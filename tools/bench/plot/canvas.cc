#include "tools/bench/plot/canvas.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace avs::bench::plot {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kShiftBits = 4;  // sub-pixel precision of OpenCV's drawing calls
constexpr double kShiftScale = 1 << kShiftBits;
// Cap height / font size of a typical sans-serif font; the raster font is scaled to it.
constexpr double kCapHeightPerSize = 0.72;

struct RasterFont {
  double scale = 1.0;
  int thickness = 1;
};

RasterFont FontFor(double size_px) {
  static const int cap_height_at_1 = [] {
    int baseline = 0;
    return std::max(1, cv::getTextSize("H", kFont, 1.0, 1, &baseline).height);
  }();
  RasterFont f;
  f.scale = kCapHeightPerSize * size_px / cap_height_at_1;
  f.thickness = size_px >= 17 ? 2 : 1;
  return f;
}

// The raster font knows printable ASCII only.
std::string AsciiOnly(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += text[i];
    } else if (c >= 0xc0) {
      out += '?';  // the lead byte of a UTF-8 sequence; its continuation bytes are skipped
    } else if (c < 0x20) {
      out += ' ';
    }
  }
  return out;
}

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        if (c < 0x20) {
          out += ' ';  // control characters are not allowed in XML 1.0
        } else {
          out += ch;
        }
    }
  }
  return out;
}

std::string ClassName(const std::string& role) {
  std::string out;
  for (const char c : role) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_') out += c;
  }
  return out;
}

std::string Num(double v) { return absl::StrFormat("%.2f", v); }

std::string PointsAttr(const std::vector<Point>& points) {
  std::string out;
  for (size_t i = 0; i < points.size(); ++i) absl::StrAppend(&out, i > 0 ? " " : "", Num(points[i].x), ",", Num(points[i].y));
  return out;
}

std::string FillAttrs(const std::optional<Color>& fill) {
  if (!fill) return " fill=\"none\"";
  std::string out = absl::StrCat(" fill=\"", fill->Hex(), "\"");
  if (fill->opacity < 1.0) absl::StrAppend(&out, " fill-opacity=\"", Num(fill->opacity), "\"");
  return out;
}

std::string StrokeAttrs(const std::optional<Stroke>& stroke) {
  if (!stroke) return " stroke=\"none\"";
  std::string out = absl::StrCat(" stroke=\"", stroke->color.Hex(), "\" stroke-width=\"", Num(stroke->width_px),
                                 "\" stroke-linecap=\"round\" stroke-linejoin=\"round\"");
  if (stroke->color.opacity < 1.0) absl::StrAppend(&out, " stroke-opacity=\"", Num(stroke->color.opacity), "\"");
  if (stroke->dash_px > 0) absl::StrAppend(&out, " stroke-dasharray=\"", Num(stroke->dash_px), "\"");
  return out;
}

bool Finite(Point p) { return std::isfinite(p.x) && std::isfinite(p.y); }

absl::Status CheckColor(const Color& c, const std::string& what) {
  if (!(c.opacity >= 0.0 && c.opacity <= 1.0)) {
    return absl::InvalidArgumentError(absl::StrCat(what, " opacity ", c.opacity, " is not in [0, 1]"));
  }
  return absl::OkStatus();
}

cv::Scalar Bgr(const Color& c) { return cv::Scalar(c.b, c.g, c.r); }

// Points in OpenCV's fixed-point pixels, relative to `origin`.
cv::Point Fixed(Point p, cv::Point origin) {
  return {static_cast<int>(std::lround((p.x - origin.x) * kShiftScale)),
          static_cast<int>(std::lround((p.y - origin.y) * kShiftScale))};
}

std::vector<cv::Point> FixedAll(const std::vector<Point>& points, cv::Point origin) {
  std::vector<cv::Point> out;
  out.reserve(points.size());
  for (const Point& p : points) out.push_back(Fixed(p, origin));
  return out;
}

int Thickness(double width_px) { return std::max(1, static_cast<int>(std::lround(width_px))); }

// The pieces of a polyline that are drawn with dashes of `dash_px` (gaps as long),
// the pattern running on across corners.
std::vector<std::pair<Point, Point>> Dashes(const std::vector<Point>& points, bool closed, double dash_px) {
  std::vector<std::pair<Point, Point>> out;
  std::vector<Point> path = points;
  if (closed && !points.empty()) path.push_back(points.front());
  double phase = 0.0;  // distance into the current dash (or gap) period of 2 · dash
  for (size_t i = 1; i < path.size(); ++i) {
    const Point a = path[i - 1], b = path[i];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double t = 0.0;
    while (t < len) {
      const bool on = phase < dash_px;
      const double step = std::min(len - t, (on ? dash_px : 2 * dash_px) - phase);
      if (on && step > 0) {
        const double t0 = t / len, t1 = (t + step) / len;
        out.push_back({{a.x + t0 * (b.x - a.x), a.y + t0 * (b.y - a.y)}, {a.x + t1 * (b.x - a.x), a.y + t1 * (b.y - a.y)}});
      }
      t += step;
      phase += step;
      if (phase >= 2 * dash_px - 1e-9) phase = 0.0;
    }
  }
  return out;
}

// Paints with `opacity` over `image`: `draw(target, origin)` draws in pixel
// coordinates relative to `origin` onto `target`, which is the image itself when
// opaque, else a copy of the region `box` that is then blended in.
template <typename Draw>
void Paint(cv::Mat* image, cv::Rect box, double opacity, Draw&& draw) {
  if (opacity <= 0.0) return;
  if (opacity >= 1.0) {
    draw(*image, cv::Point(0, 0));
    return;
  }
  box &= cv::Rect(0, 0, image->cols, image->rows);
  if (box.empty()) return;
  cv::Mat roi = (*image)(box);
  cv::Mat layer = roi.clone();
  draw(layer, box.tl());
  cv::addWeighted(layer, opacity, roi, 1.0 - opacity, 0.0, roi);
}

cv::Rect Bounds(const std::vector<Point>& points, double pad) {
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const Point& p : points) {
    x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  }
  // Clamped well inside int range (points may lie far off the canvas).
  auto clampi = [](double v) { return static_cast<int>(std::clamp(v, -1e6, 1e6)); };
  const int ix0 = clampi(std::floor(x0 - pad)), iy0 = clampi(std::floor(y0 - pad));
  const int ix1 = clampi(std::ceil(x1 + pad)), iy1 = clampi(std::ceil(y1 + pad));
  return {ix0, iy0, std::max(0, ix1 - ix0 + 1), std::max(0, iy1 - iy0 + 1)};
}

const char* KindName(int kind) {
  static const char* const kNames[] = {"line", "polyline", "polygon", "rect", "circle", "text"};
  return kNames[kind];
}

}  // namespace

std::string Color::Hex() const { return absl::StrFormat("#%02x%02x%02x", r, g, b); }

double TextWidthPx(const std::string& text, double size_px) {
  if (!(size_px > 0) || !std::isfinite(size_px)) return 0.0;
  const RasterFont f = FontFor(size_px);
  int baseline = 0;
  return cv::getTextSize(AsciiOnly(text), kFont, f.scale, f.thickness, &baseline).width;
}

absl::StatusOr<Canvas> Canvas::Create(int width_px, int height_px, Color background) {
  if (width_px < 1 || height_px < 1 || width_px > kMaxSidePx || height_px > kMaxSidePx) {
    return absl::InvalidArgumentError(absl::StrCat("canvas size ", width_px, " x ", height_px,
                                                   " px is not within 1 .. ", kMaxSidePx, " px a side"));
  }
  if (absl::Status s = CheckColor(background, "background"); !s.ok()) return s;
  return Canvas(width_px, height_px, background);
}

absl::Status Canvas::Check(const Item& item) const {
  const std::string what = absl::StrCat("primitive ", items_.size() + rejected_, " (", KindName(static_cast<int>(item.kind)), ")");
  for (size_t i = 0; i < item.points.size(); ++i) {
    if (!Finite(item.points[i])) return absl::InvalidArgumentError(absl::StrCat(what, ": point ", i, " is not finite"));
  }
  const size_t min_points = item.kind == Kind::kPolygon ? 3 : item.kind == Kind::kPolyline ? 2 : 1;
  if (item.points.size() < min_points) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": needs at least ", min_points, " points, got ",
                                                   item.points.size()));
  }
  if (item.stroke) {
    if (!(item.stroke->width_px >= 0) || !std::isfinite(item.stroke->width_px)) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": stroke width ", item.stroke->width_px, " px"));
    }
    if (!(item.stroke->dash_px >= 0) || !std::isfinite(item.stroke->dash_px)) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": dash length ", item.stroke->dash_px, " px"));
    }
    if (absl::Status s = CheckColor(item.stroke->color, what + ": stroke"); !s.ok()) return s;
  }
  if (item.fill) {
    if (absl::Status s = CheckColor(*item.fill, what + ": fill"); !s.ok()) return s;
  }
  if (item.kind == Kind::kRect && (item.points[1].x < item.points[0].x || item.points[1].y < item.points[0].y)) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": negative width or height"));
  }
  if (item.kind == Kind::kCircle && (!(item.radius_px >= 0) || !std::isfinite(item.radius_px))) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": radius ", item.radius_px, " px"));
  }
  if (item.kind == Kind::kText) {
    if (item.text.empty()) return absl::InvalidArgumentError(absl::StrCat(what, ": empty text"));
    if (!(item.text_style.size_px > 0) || !std::isfinite(item.text_style.size_px) || item.text_style.size_px > 1000) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": font size ", item.text_style.size_px, " px"));
    }
    if (absl::Status s = CheckColor(item.text_style.color, what + ": text"); !s.ok()) return s;
  }
  return absl::OkStatus();
}

void Canvas::Add(Item item) {
  absl::Status s = Check(item);
  if (!s.ok()) {
    ++rejected_;
    if (status_.ok()) status_ = std::move(s);
    return;
  }
  items_.push_back(std::move(item));
}

Canvas::Item Canvas::Shape(Kind kind, std::vector<Point> points, std::optional<Color> fill,
                           std::optional<Stroke> stroke, const std::string& role) {
  Item item;
  item.kind = kind;
  item.points = std::move(points);
  item.fill = fill;
  item.stroke = stroke;
  item.role = role;
  return item;
}

void Canvas::Line(Point a, Point b, const Stroke& stroke, const std::string& role) {
  Add(Shape(Kind::kLine, {a, b}, std::nullopt, stroke, role));
}

void Canvas::Polyline(std::vector<Point> points, const Stroke& stroke, const std::string& role) {
  Add(Shape(Kind::kPolyline, std::move(points), std::nullopt, stroke, role));
}

void Canvas::Polygon(std::vector<Point> points, std::optional<Color> fill, std::optional<Stroke> outline,
                     const std::string& role) {
  Add(Shape(Kind::kPolygon, std::move(points), fill, outline, role));
}

void Canvas::Rect(Point top_left, double width_px, double height_px, std::optional<Color> fill,
                  std::optional<Stroke> outline, const std::string& role) {
  Add(Shape(Kind::kRect, {top_left, {top_left.x + width_px, top_left.y + height_px}}, fill, outline, role));
}

void Canvas::Circle(Point center, double radius_px, std::optional<Color> fill, std::optional<Stroke> outline,
                    const std::string& role) {
  Item item = Shape(Kind::kCircle, {center}, fill, outline, role);
  item.radius_px = radius_px;
  Add(std::move(item));
}

void Canvas::Text(Point anchor_point, const std::string& text, const TextStyle& style, const std::string& role) {
  Item item = Shape(Kind::kText, {anchor_point}, std::nullopt, std::nullopt, role);
  item.text = text;
  item.text_style = style;
  Add(std::move(item));
}

// ---- SVG ---------------------------------------------------------------------------------

absl::StatusOr<std::string> Canvas::ToSvg() const {
  if (!status_.ok()) return status_;
  std::string out = absl::StrCat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"", width_,
      "\" height=\"", height_, "\" viewBox=\"0 0 ", width_, " ", height_, "\">\n");
  absl::StrAppend(&out, "<rect class=\"background\" x=\"0\" y=\"0\" width=\"", width_, "\" height=\"", height_, "\"",
                  FillAttrs(background_), " stroke=\"none\"/>\n");
  for (const Item& item : items_) {
    const std::string cls = ClassName(item.role);
    const std::string class_attr = cls.empty() ? "" : absl::StrCat(" class=\"", cls, "\"");
    switch (item.kind) {
      case Kind::kLine:
        absl::StrAppend(&out, "<line", class_attr, " x1=\"", Num(item.points[0].x), "\" y1=\"", Num(item.points[0].y),
                        "\" x2=\"", Num(item.points[1].x), "\" y2=\"", Num(item.points[1].y), "\"",
                        StrokeAttrs(item.stroke), "/>\n");
        break;
      case Kind::kPolyline:
        absl::StrAppend(&out, "<polyline", class_attr, " points=\"", PointsAttr(item.points), "\" fill=\"none\"",
                        StrokeAttrs(item.stroke), "/>\n");
        break;
      case Kind::kPolygon:
        absl::StrAppend(&out, "<polygon", class_attr, " points=\"", PointsAttr(item.points), "\"", FillAttrs(item.fill),
                        StrokeAttrs(item.stroke), "/>\n");
        break;
      case Kind::kRect:
        absl::StrAppend(&out, "<rect", class_attr, " x=\"", Num(item.points[0].x), "\" y=\"", Num(item.points[0].y),
                        "\" width=\"", Num(item.points[1].x - item.points[0].x), "\" height=\"",
                        Num(item.points[1].y - item.points[0].y), "\"", FillAttrs(item.fill), StrokeAttrs(item.stroke),
                        "/>\n");
        break;
      case Kind::kCircle:
        absl::StrAppend(&out, "<circle", class_attr, " cx=\"", Num(item.points[0].x), "\" cy=\"", Num(item.points[0].y),
                        "\" r=\"", Num(item.radius_px), "\"", FillAttrs(item.fill), StrokeAttrs(item.stroke), "/>\n");
        break;
      case Kind::kText: {
        const TextStyle& s = item.text_style;
        const char* anchor = s.anchor == TextAnchor::kStart ? "start" : s.anchor == TextAnchor::kMiddle ? "middle" : "end";
        absl::StrAppend(&out, "<text", class_attr, " x=\"", Num(item.points[0].x), "\" y=\"", Num(item.points[0].y),
                        "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"", Num(s.size_px),
                        "\" text-anchor=\"", anchor, "\"", FillAttrs(s.color), ">", XmlEscape(item.text), "</text>\n");
        break;
      }
    }
  }
  out += "</svg>\n";
  return out;
}

// ---- raster ------------------------------------------------------------------------------

void Canvas::Rasterise(const Item& item, cv::Mat* image) const {
  const double pad = (item.stroke ? item.stroke->width_px : 0.0) + 3.0;
  switch (item.kind) {
    case Kind::kLine:
    case Kind::kPolyline:
    case Kind::kPolygon:
    case Kind::kRect: {
      std::vector<Point> pts = item.points;
      if (item.kind == Kind::kRect) {
        const Point a = item.points[0], b = item.points[1];
        pts = {a, {b.x, a.y}, b, {a.x, b.y}};
      }
      const bool closed = item.kind == Kind::kPolygon || item.kind == Kind::kRect;
      const cv::Rect box = Bounds(pts, pad);
      if (closed && item.fill) {
        Paint(image, box, item.fill->opacity, [&](cv::Mat& target, cv::Point origin) {
          const std::vector<std::vector<cv::Point>> polys = {FixedAll(pts, origin)};
          cv::fillPoly(target, polys, Bgr(*item.fill), cv::LINE_AA, kShiftBits);
        });
      }
      if (item.stroke && item.stroke->width_px > 0) {
        const Stroke& s = *item.stroke;
        Paint(image, box, s.color.opacity, [&](cv::Mat& target, cv::Point origin) {
          if (s.dash_px > 0) {
            for (const auto& [a, b] : Dashes(pts, closed, s.dash_px)) {
              cv::line(target, Fixed(a, origin), Fixed(b, origin), Bgr(s.color), Thickness(s.width_px), cv::LINE_AA,
                       kShiftBits);
            }
          } else {
            const std::vector<std::vector<cv::Point>> polys = {FixedAll(pts, origin)};
            cv::polylines(target, polys, closed, Bgr(s.color), Thickness(s.width_px), cv::LINE_AA, kShiftBits);
          }
        });
      }
      break;
    }
    case Kind::kCircle: {
      const Point c = item.points[0];
      const double r = item.radius_px;
      const cv::Rect box = Bounds({{c.x - r, c.y - r}, {c.x + r, c.y + r}}, pad);
      const int r_fixed = static_cast<int>(std::lround(std::min(r, 1e5) * kShiftScale));
      if (item.fill) {
        Paint(image, box, item.fill->opacity, [&](cv::Mat& target, cv::Point origin) {
          cv::circle(target, Fixed(c, origin), r_fixed, Bgr(*item.fill), cv::FILLED, cv::LINE_AA, kShiftBits);
        });
      }
      if (item.stroke && item.stroke->width_px > 0) {
        const Stroke& s = *item.stroke;
        Paint(image, box, s.color.opacity, [&](cv::Mat& target, cv::Point origin) {
          cv::circle(target, Fixed(c, origin), r_fixed, Bgr(s.color), Thickness(s.width_px), cv::LINE_AA, kShiftBits);
        });
      }
      break;
    }
    case Kind::kText: {
      const TextStyle& s = item.text_style;
      const std::string text = AsciiOnly(item.text);
      const RasterFont f = FontFor(s.size_px);
      int baseline = 0;
      const cv::Size size = cv::getTextSize(text, kFont, f.scale, f.thickness, &baseline);
      double x = item.points[0].x;
      if (s.anchor == TextAnchor::kMiddle) x -= 0.5 * size.width;
      if (s.anchor == TextAnchor::kEnd) x -= size.width;
      const double y = item.points[0].y;
      const cv::Rect box = Bounds({{x, y - size.height}, {x + size.width, y + baseline}}, 3.0);
      Paint(image, box, s.color.opacity, [&](cv::Mat& target, cv::Point origin) {
        const cv::Point org(static_cast<int>(std::lround(std::clamp(x, -1e6, 1e6))) - origin.x,
                            static_cast<int>(std::lround(std::clamp(y, -1e6, 1e6))) - origin.y);
        cv::putText(target, text, org, kFont, f.scale, Bgr(s.color), f.thickness, cv::LINE_AA);
      });
      break;
    }
  }
}

absl::StatusOr<cv::Mat> Canvas::ToImage() const {
  if (!status_.ok()) return status_;
  // The background over white (a PNG here has no alpha channel).
  const double a = background_.opacity;
  const cv::Scalar bg(255 - a * (255 - background_.b), 255 - a * (255 - background_.g), 255 - a * (255 - background_.r));
  cv::Mat image(height_, width_, CV_8UC3, bg);
  for (const Item& item : items_) Rasterise(item, &image);
  return image;
}

absl::Status Canvas::WriteSvg(const std::string& path) const {
  absl::StatusOr<std::string> svg = ToSvg();
  if (!svg.ok()) return svg.status();
  std::ofstream f(path, std::ios::trunc | std::ios::binary);
  if (!f) return absl::PermissionDeniedError(absl::StrCat("cannot write ", path));
  f << *svg;
  f.close();
  if (!f) return absl::DataLossError(absl::StrCat("writing ", path, " failed"));
  return absl::OkStatus();
}

absl::Status Canvas::WritePng(const std::string& path) const {
  absl::StatusOr<cv::Mat> image = ToImage();
  if (!image.ok()) return image.status();
  try {
    if (!cv::imwrite(path, *image)) return absl::PermissionDeniedError(absl::StrCat("cannot write ", path));
  } catch (const std::exception& e) {  // cv::Exception, e.g. an unknown extension
    return absl::InvalidArgumentError(absl::StrCat("cannot write ", path, ": ", e.what()));
  }
  return absl::OkStatus();
}

absl::Status Canvas::WriteSvgAndPng(const std::string& stem) const {
  if (absl::Status s = WriteSvg(stem + ".svg"); !s.ok()) return s;
  return WritePng(stem + ".png");
}

}  // namespace avs::bench::plot
