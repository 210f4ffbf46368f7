#include "tools/sim/render/label_texture.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "opencv2/imgproc.hpp"

namespace avs::sim::render {
namespace {

// A label's livery: shared by all its faces, so a product looks like one thing.
struct Palette {
  cv::Scalar background;
  cv::Scalar band;
  std::array<cv::Scalar, 4> accents;
  cv::Scalar dark{30, 25, 25};
  cv::Scalar light{240, 245, 245};
  int brand_font = cv::FONT_HERSHEY_DUPLEX;
};

double Luma(const cv::Scalar& bgr) { return 0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2]; }

Palette MakePalette(Rng& rng) {
  Palette p;
  // Each draw in its own statement: argument evaluation order is unspecified.
  auto hsv = [&rng](double h_lo, double h_hi, double s_lo, double s_hi, double v_lo, double v_hi) {
    const double h = rng.Uniform(h_lo, h_hi);
    const double s = rng.Uniform(s_lo, s_hi);
    const double v = rng.Uniform(v_lo, v_hi);
    return HsvToBgr(h, s, v);
  };
  const double h0 = rng.Uniform(0, 360);
  p.background = hsv(h0, h0, 0.35, 0.85, 0.65, 0.95);
  p.band = hsv(h0 + 140, h0 + 220, 0.6, 1.0, 0.25, 0.55);
  p.accents[0] = hsv(h0 + 60, h0 + 120, 0.6, 1.0, 0.5, 0.95);
  p.accents[1] = hsv(h0 + 200, h0 + 300, 0.5, 1.0, 0.2, 0.6);
  p.accents[2] = hsv(0, 360, 0.2, 1.0, 0.3, 1.0);
  p.accents[3] = hsv(0, 360, 0.2, 1.0, 0.3, 1.0);
  constexpr int kFonts[] = {cv::FONT_HERSHEY_DUPLEX, cv::FONT_HERSHEY_TRIPLEX, cv::FONT_HERSHEY_COMPLEX,
                            cv::FONT_HERSHEY_SIMPLEX};
  p.brand_font = kFonts[rng.Int(0, 3)];
  return p;
}

// The colour of marks drawn over `under`: dark on light and light on dark.
const cv::Scalar& Contrast(const Palette& p, const cv::Scalar& under) { return Luma(under) > 128 ? p.dark : p.light; }

const cv::Scalar& AnyColour(const Palette& p, Rng& rng) {
  const int k = rng.Int(0, 5);
  if (k < 4) return p.accents[static_cast<size_t>(k)];
  return k == 4 ? p.dark : p.light;
}

cv::Point RandomPoint(Rng& rng, int w, int h) {
  const int x = rng.Int(0, w - 1);
  const int y = rng.Int(0, h - 1);
  return {x, y};
}

// A bw × bh box at a random place inside a w × h image (clipped to it).
cv::Rect RandomBox(Rng& rng, int w, int h, int bw, int bh) {
  const int x = rng.Int(0, std::max(0, w - bw));
  const int y = rng.Int(0, std::max(0, h - bh));
  return {x, y, std::min(bw, w), std::min(bh, h)};
}

std::string RandomWord(Rng& rng, int min_len, int max_len) {
  static constexpr char kChars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::string s;
  const int n = rng.Int(min_len, max_len);
  for (int i = 0; i < n; ++i) s += kChars[rng.Int(0, 35)];
  return s;
}

// Text scaled to fit a box of max_w × max_h pixels, baseline-left at `org`.
void FitText(cv::Mat& img, const std::string& text, cv::Point org, int font, double max_w, double max_h,
             const cv::Scalar& colour, int thickness) {
  int baseline = 0;
  const cv::Size unit = cv::getTextSize(text, font, 1.0, thickness, &baseline);
  if (unit.width <= 0 || unit.height <= 0) return;
  const double scale = std::min(max_w / unit.width, max_h / unit.height);
  if (scale < 0.15) return;  // too small to draw anything legible
  cv::putText(img, text, org, font, scale, colour, thickness, cv::LINE_AA);
}

void DrawBlobs(cv::Mat& img, const Palette& p, Rng& rng, double unit) {
  const int w = img.cols, h = img.rows;
  const double long_side = std::max(w, h), short_side = std::min(w, h);
  const int n = rng.Int(2, 4);
  for (int i = 0; i < n; ++i) {
    const double r = std::min(rng.Uniform(0.08, 0.22) * long_side, 0.6 * short_side);
    const cv::Size axes(std::max(2, static_cast<int>(r)), std::max(2, static_cast<int>(r * rng.Uniform(0.5, 1.0))));
    const cv::Point c = RandomPoint(rng, w, h);
    const double angle = rng.Uniform(0, 180);
    const cv::Scalar& fill = p.accents[static_cast<size_t>(rng.Int(0, 3))];
    cv::ellipse(img, c, axes, angle, 0, 360, fill, cv::FILLED, cv::LINE_AA);
    const int outline = std::max(1, static_cast<int>(rng.Uniform(2, 6) * unit));
    cv::ellipse(img, c, axes, angle, 0, 360, Contrast(p, fill), outline, cv::LINE_AA);
    if (rng.Chance(0.5)) {  // a ring or dot inside
      const cv::Size inner(std::max(1, axes.width / 2), std::max(1, axes.height / 2));
      const cv::Scalar& colour = AnyColour(p, rng);
      const int thickness = rng.Chance(0.5) ? cv::FILLED : outline;
      cv::ellipse(img, c, inner, angle, 0, 360, colour, thickness, cv::LINE_AA);
    }
  }
}

void DrawStripes(cv::Mat& img, const Palette& p, Rng& rng, double unit) {
  const int w = img.cols, h = img.rows;
  const int bw = std::max(4, static_cast<int>(rng.Uniform(0.2, 0.45) * w));
  const int bh = std::max(4, static_cast<int>(rng.Uniform(0.1, 0.3) * h));
  const cv::Rect box = RandomBox(rng, w, h, bw, bh);
  cv::Mat roi = img(box);
  const cv::Scalar& a = p.accents[static_cast<size_t>(rng.Int(0, 3))];
  const cv::Scalar& b = Contrast(p, a);
  roi.setTo(a);
  const int period = std::max(3, static_cast<int>(rng.Uniform(8, 20) * unit));
  const int angle = rng.Int(0, 3);  // 0°, 45°, 90°, 135°
  const int span = roi.cols + roi.rows;
  for (int t = -span; t < span; t += period) {
    cv::Point p0, p1;
    switch (angle) {
      case 0: p0 = {0, t}, p1 = {roi.cols, t}; break;
      case 1: p0 = {t, 0}, p1 = {t + roi.rows, roi.rows}; break;
      case 2: p0 = {t, 0}, p1 = {t, roi.rows}; break;
      default: p0 = {t, roi.rows}, p1 = {t + roi.rows, 0}; break;
    }
    cv::line(roi, p0, p1, b, std::max(1, period / 2), cv::LINE_8);
  }
  cv::rectangle(img, box, p.dark, std::max(1, static_cast<int>(2 * unit)), cv::LINE_8);
}

void DrawBand(cv::Mat& img, const Palette& p, Rng& rng, std::string_view brand) {
  const int w = img.cols, h = img.rows;
  const int bh = std::max(3, static_cast<int>(rng.Uniform(0.14, 0.24) * h));
  const int y = rng.Int(0, std::max(0, h - bh));
  cv::rectangle(img, cv::Rect(0, y, w, bh), p.band, cv::FILLED);
  const std::string text = absl::AsciiStrToUpper(std::string(brand));
  const int thickness = std::max(1, bh / 14);
  FitText(img, text, {static_cast<int>(0.05 * w), y + static_cast<int>(0.8 * bh)}, p.brand_font, 0.9 * w, 0.65 * bh,
          Contrast(p, p.band), thickness);
}

void DrawBarcode(cv::Mat& img, const Palette& p, Rng& rng, double unit) {
  const int w = img.cols, h = img.rows;
  const int bw = std::max(6, static_cast<int>(rng.Uniform(0.15, 0.3) * w));
  const int bh = std::max(4, static_cast<int>(rng.Uniform(0.06, 0.15) * h));
  const cv::Rect box = RandomBox(rng, w, h, bw, bh);
  cv::rectangle(img, box, p.light, cv::FILLED);
  const int bar_unit = std::max(1, static_cast<int>(std::lround(1.5 * unit)));
  for (int x = box.x + bar_unit; x < box.x + box.width - bar_unit;) {
    const int bar = bar_unit * rng.Int(1, 3);
    if (rng.Chance(0.55)) cv::rectangle(img, cv::Rect(x, box.y + 1, bar, std::max(1, box.height - 2)), p.dark, cv::FILLED);
    x += bar;
  }
}

void DrawGlyphs(cv::Mat& img, const Palette& p, Rng& rng, double unit) {
  const int w = img.cols, h = img.rows;
  const double long_side = std::max(w, h), short_side = std::min(w, h);
  const int n = rng.Int(10, 20);
  for (int i = 0; i < n; ++i) {
    const double r = std::max(3.0 * unit, std::min(rng.Uniform(0.02, 0.06) * long_side, 0.45 * short_side));
    const cv::Point c = RandomPoint(rng, w, h);
    const int k = rng.Int(3, 7);
    const bool star = rng.Chance(0.3);
    std::vector<cv::Point> pts;
    const double phase = rng.Uniform(0, 2 * std::numbers::pi);
    for (int j = 0; j < (star ? 2 * k : k); ++j) {
      const double a = phase + 2 * std::numbers::pi * j / (star ? 2 * k : k) + (star ? 0.0 : rng.Uniform(-0.3, 0.3));
      const double rr = star ? (j % 2 == 0 ? r : 0.45 * r) : r * rng.Uniform(0.45, 1.0);
      pts.emplace_back(c.x + static_cast<int>(std::lround(rr * std::cos(a))),
                       c.y + static_cast<int>(std::lround(rr * std::sin(a))));
    }
    const cv::Scalar& colour = AnyColour(p, rng);
    if (rng.Chance(0.7)) {
      cv::fillPoly(img, std::vector<std::vector<cv::Point>>{pts}, colour, cv::LINE_AA);
    } else {
      cv::polylines(img, std::vector<std::vector<cv::Point>>{pts}, true, colour,
                    std::max(1, static_cast<int>(2 * unit)), cv::LINE_AA);
    }
  }
}

void DrawTextLines(cv::Mat& img, const Palette& p, Rng& rng, double unit) {
  const int w = img.cols, h = img.rows;
  const double long_side = std::max(w, h), short_side = std::min(w, h);
  const int n = rng.Int(3, 7);
  constexpr int kFonts[] = {cv::FONT_HERSHEY_SIMPLEX, cv::FONT_HERSHEY_PLAIN, cv::FONT_HERSHEY_COMPLEX_SMALL,
                            cv::FONT_HERSHEY_DUPLEX};
  for (int i = 0; i < n; ++i) {
    std::string line = RandomWord(rng, 2, 6);
    const int words = rng.Int(0, 2);
    for (int k = 0; k < words; ++k) line += " " + RandomWord(rng, 2, 6);
    const double text_h = std::min(rng.Uniform(0.03, 0.06) * long_side, 0.5 * short_side);
    const int x = rng.Int(0, std::max(0, w / 2));
    const int y = rng.Int(static_cast<int>(text_h), std::max(static_cast<int>(text_h), h - 1));
    const cv::Scalar& colour = rng.Chance(0.75) ? Contrast(p, p.background) : p.accents[1];
    const int font = kFonts[rng.Int(0, 3)];
    const int thickness = std::max(1, static_cast<int>(std::lround(rng.Uniform(1, 2.5) * unit)));
    FitText(img, line, {x, y}, font, w - x, text_h, colour, thickness);
  }
}

}  // namespace

std::string_view Name(ObjectFace face) {
  switch (face) {
    case ObjectFace::kFront: return "front";
    case ObjectFace::kBack: return "back";
    case ObjectFace::kLeft: return "left";
    case ObjectFace::kRight: return "right";
    case ObjectFace::kTop: return "top";
    case ObjectFace::kBottom: return "bottom";
  }
  return "?";
}

std::array<double, 2> FaceSizeM(sim::ObjectLabel label, ObjectFace face) {
  const std::array<double, 3>& s = sim::Info(label).size_m;
  switch (face) {
    case ObjectFace::kFront:
    case ObjectFace::kBack: return {s[0], s[2]};
    case ObjectFace::kLeft:
    case ObjectFace::kRight: return {s[1], s[2]};
    case ObjectFace::kTop:
    case ObjectFace::kBottom: return {s[0], s[1]};
  }
  return {s[0], s[2]};
}

std::array<int, 2> FaceTextureSizePx(sim::ObjectLabel label, ObjectFace face) {
  const auto [w_m, h_m] = FaceSizeM(label, face);
  const int long_px = face == ObjectFace::kBottom ? kBottomTextureLongSidePx : kLabelTextureLongSidePx;
  const double short_px = long_px * std::min(w_m, h_m) / std::max(w_m, h_m);
  // A multiple of 4 so that the first two mip levels (the model images) halve exactly.
  const int short_q = std::max(8, 4 * static_cast<int>(std::lround(short_px / 4.0)));
  return w_m >= h_m ? std::array<int, 2>{long_px, short_q} : std::array<int, 2>{short_q, long_px};
}

cv::Mat LabelFaceTexture(sim::ObjectLabel label, ObjectFace face) {
  const std::string_view name = sim::Name(label);
  Rng palette_rng(SeedFromName(std::string(name)));
  const Palette palette = MakePalette(palette_rng);
  Rng rng(SeedFromName(absl::StrCat(std::string(name), "/", std::string(Name(face)))));
  const auto [w, h] = FaceTextureSizePx(label, face);
  const double unit = std::max(w, h) / static_cast<double>(kLabelTextureLongSidePx);
  cv::Mat img(h, w, CV_8UC3, palette.background);
  DrawBlobs(img, palette, rng, unit);
  DrawStripes(img, palette, rng, unit);
  DrawBand(img, palette, rng, name);
  DrawBarcode(img, palette, rng, unit);
  DrawGlyphs(img, palette, rng, unit);
  DrawTextLines(img, palette, rng, unit);
  const int border = std::max(1, static_cast<int>(0.025 * std::min(w, h)));
  cv::rectangle(img, cv::Rect(0, 0, w, h), palette.band, 2 * border, cv::LINE_8);
  return img;
}

std::shared_ptr<const Texture> LabelFaceTextureShared(sim::ObjectLabel label, ObjectFace face) {
  static std::mutex mu;
  static std::map<std::pair<int, int>, std::shared_ptr<const Texture>>* cache =
      new std::map<std::pair<int, int>, std::shared_ptr<const Texture>>();
  const std::pair<int, int> key{static_cast<int>(label), static_cast<int>(face)};
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache->find(key);
  if (it != cache->end()) return it->second;
  auto texture = std::make_shared<const Texture>(LabelFaceTexture(label, face));
  cache->emplace(key, texture);
  return texture;
}

}  // namespace avs::sim::render
