#include "tools/sim/render/appearance.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "opencv2/imgproc.hpp"
#include "tools/sim/render/texture.h"

namespace avs::sim::render {
namespace {

using Rgb = std::array<int, 3>;
using sim::FloorPattern;
using sim::RoomCategory;

// A category's distribution over looks. Palettes list (colour, weight); the
// first entry is the vocabulary's default appearance.
struct LookModel {
  RoomCategory category;
  std::vector<std::pair<Rgb, double>> walls;
  std::vector<std::pair<Rgb, double>> floors;
  std::vector<double> floor_patterns;  // plain, tiles, carpet, wood
  std::vector<double> finishes;        // paint, wallpaper, tiles, wainscot
  std::vector<Rgb> accents;
};

const std::vector<LookModel>& LookModels() {
  static const std::vector<LookModel>* models = new std::vector<LookModel>{
      {RoomCategory::kCorridor,
       {{{205, 205, 198}, 0.5}, {{214, 208, 190}, 0.3}, {{190, 196, 200}, 0.2}},
       {{{145, 145, 140}, 0.5}, {{120, 118, 112}, 0.3}, {{160, 150, 135}, 0.2}},
       {0.3, 0.6, 0.1, 0.0},
       {0.8, 0.0, 0.0, 0.2},
       {{70, 70, 72}, {110, 90, 70}}},
      {RoomCategory::kOffice,
       {{{236, 231, 220}, 0.4}, {{225, 232, 236}, 0.2}, {{238, 226, 206}, 0.2}, {{220, 228, 214}, 0.2}},
       {{{88, 98, 120}, 0.4}, {{110, 100, 90}, 0.2}, {{150, 110, 70}, 0.2}, {{80, 90, 80}, 0.2}},
       {0.1, 0.0, 0.6, 0.3},
       {0.7, 0.3, 0.0, 0.0},
       {{120, 100, 80}, {60, 60, 66}, {170, 170, 176}}},
      {RoomCategory::kKitchen,
       {{{242, 226, 172}, 0.5}, {{250, 240, 210}, 0.3}, {{214, 232, 214}, 0.2}},
       {{{204, 194, 172}, 0.5}, {{180, 180, 176}, 0.3}, {{150, 120, 100}, 0.2}},
       {0.2, 0.8, 0.0, 0.0},
       {0.5, 0.0, 0.5, 0.0},
       {{160, 60, 50}, {60, 110, 150}, {90, 90, 90}}},
      {RoomCategory::kMeetingRoom,
       {{{212, 222, 236}, 0.5}, {{230, 226, 236}, 0.3}, {{236, 236, 236}, 0.2}},
       {{{70, 72, 88}, 0.5}, {{96, 80, 70}, 0.3}, {{60, 60, 60}, 0.2}},
       {0.0, 0.0, 0.7, 0.3},
       {0.5, 0.3, 0.0, 0.2},
       {{50, 60, 90}, {120, 90, 60}}},
      {RoomCategory::kPrinterRoom,
       {{{222, 222, 222}, 0.6}, {{208, 214, 220}, 0.4}},
       {{{160, 160, 158}, 0.6}, {{140, 140, 150}, 0.4}},
       {0.7, 0.3, 0.0, 0.0},
       {1.0, 0.0, 0.0, 0.0},
       {{80, 80, 80}}},
      {RoomCategory::kRestroom,
       {{{246, 246, 246}, 0.6}, {{230, 240, 246}, 0.4}},
       {{{182, 182, 192}, 0.6}, {{160, 170, 170}, 0.4}},
       {0.0, 1.0, 0.0, 0.0},
       {0.1, 0.0, 0.9, 0.0},
       {{90, 110, 140}, {120, 120, 120}}},
      {RoomCategory::kStorage,
       {{{190, 180, 168}, 0.6}, {{176, 176, 170}, 0.4}},
       {{{138, 134, 128}, 0.6}, {{120, 120, 120}, 0.4}},
       {0.8, 0.2, 0.0, 0.0},
       {1.0, 0.0, 0.0, 0.0},
       {{70, 70, 70}}},
  };
  return *models;
}

const LookModel& ModelFor(RoomCategory category) {
  for (const LookModel& m : LookModels()) {
    if (m.category == category) return m;
  }
  return LookModels()[1];  // every category has a model (checked by tests)
}

int Clamp255(double v) { return static_cast<int>(std::clamp(std::lround(v), 0l, 255l)); }

Rgb DrawColour(const std::vector<std::pair<Rgb, double>>& palette, Rng& rng) {
  std::vector<double> weights;
  for (const auto& entry : palette) weights.push_back(entry.second);
  const Rgb& base = palette[static_cast<size_t>(rng.Pick(weights))].first;
  const double lightness = rng.Uniform(-10, 10);  // a common shift, then a small tint
  Rgb out;
  for (size_t c = 0; c < 3; ++c) {
    const double tint = rng.Uniform(-6, 6);
    out[c] = Clamp255(base[c] + lightness + tint);
  }
  return out;
}

cv::Scalar ToScalar(const Rgb& rgb) { return Bgr(rgb[0], rgb[1], rgb[2]); }
cv::Scalar Shifted(const Rgb& rgb, double delta) {
  return Bgr(Clamp255(rgb[0] + delta), Clamp255(rgb[1] + delta), Clamp255(rgb[2] + delta));
}
Rgb Mix(const Rgb& a, const Rgb& b, double t) {
  return {Clamp255(a[0] + t * (b[0] - a[0])), Clamp255(a[1] + t * (b[1] - a[1])), Clamp255(a[2] + t * (b[2] - a[2]))};
}

// Adds uniform per-pixel noise in [-amplitude, amplitude] (the same to all channels).
void AddGrain(cv::Mat& img, Rng& rng, int amplitude) {
  for (int y = 0; y < img.rows; ++y) {
    uint8_t* p = img.ptr<uint8_t>(y);
    for (int x = 0; x < img.cols; ++x) {
      const int d = rng.Int(-amplitude, amplitude);
      for (int c = 0; c < 3; ++c) p[3 * x + c] = static_cast<uint8_t>(std::clamp(p[3 * x + c] + d, 0, 255));
    }
  }
}

// Soft low-contrast blotches (Gaussian bumps, cut off at 2 radii) that wrap
// around the texture edges, so it tiles.
void AddBlotches(cv::Mat& img, Rng& rng, int count, double max_delta) {
  const int w = img.cols, h = img.rows;
  std::vector<float> delta(static_cast<size_t>(w) * static_cast<size_t>(h), 0.0f);
  for (int i = 0; i < count; ++i) {
    const double cx = rng.Uniform(0, w), cy = rng.Uniform(0, h);
    const double r = rng.Uniform(0.05, 0.2) * w;
    const double a = rng.Uniform(-max_delta, max_delta);
    // Within half the texture, so no pixel is reached twice through the wrap.
    const int reach = std::min(static_cast<int>(std::ceil(2 * r)), (std::min(w, h) - 1) / 2);
    for (int oy = -reach; oy <= reach; ++oy) {
      const int y = static_cast<int>(std::floor(cy)) + oy;
      const double dy = y - cy;
      float* d = &delta[static_cast<size_t>(((y % h) + h) % h) * static_cast<size_t>(w)];
      for (int ox = -reach; ox <= reach; ++ox) {
        const int x = static_cast<int>(std::floor(cx)) + ox;
        const double dx = x - cx;
        const double q = (dx * dx + dy * dy) / (r * r);
        if (q < 4.0) d[((x % w) + w) % w] += static_cast<float>(a * std::exp(-q));
      }
    }
  }
  for (int y = 0; y < h; ++y) {
    uint8_t* p = img.ptr<uint8_t>(y);
    const float* d = &delta[static_cast<size_t>(y) * static_cast<size_t>(w)];
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) p[3 * x + c] = static_cast<uint8_t>(Clamp255(p[3 * x + c] + d[x]));
    }
  }
}

// Tiles in `cols` columns across the texture and courses `row_pitch` rows high,
// laid from row `rows_to` (the floor, for walls) up to `rows_from`, with grout
// lines and a per-tile tint. Periodic across the texture's left/right edges.
void DrawTiles(cv::Mat& img, Rng& rng, int cols, double row_pitch, int rows_from, int rows_to, const Rgb& base,
               const Rgb& grout, double tint) {
  const double col_pitch = static_cast<double>(img.cols) / cols;
  for (int course = 0;; ++course) {
    const int y1 = rows_to - static_cast<int>(std::lround(course * row_pitch));
    if (y1 <= rows_from) break;
    const int y0 = std::max(rows_from, rows_to - static_cast<int>(std::lround((course + 1) * row_pitch)));
    for (int tx = 0; tx < cols; ++tx) {
      const int x0 = static_cast<int>(std::lround(tx * col_pitch));
      const int x1 = static_cast<int>(std::lround((tx + 1) * col_pitch));
      const double d = rng.Uniform(-tint, tint);
      const cv::Rect tile(x0, y0, x1 - x0, y1 - y0);
      cv::rectangle(img, tile, Shifted(base, d), cv::FILLED);
      cv::rectangle(img, tile, ToScalar(grout), 1, cv::LINE_8);
    }
  }
}

// Vertical boards (wood) between rows [rows_from, rows_to).
void DrawBoards(cv::Mat& img, Rng& rng, int boards, int rows_from, int rows_to, const Rgb& wood) {
  const int w = img.cols;
  const double pitch = static_cast<double>(w) / boards;
  for (int b = 0; b < boards; ++b) {
    const int x0 = static_cast<int>(std::lround(b * pitch)), x1 = static_cast<int>(std::lround((b + 1) * pitch));
    const double d = rng.Uniform(-14, 14);
    cv::rectangle(img, cv::Rect(x0, rows_from, x1 - x0, rows_to - rows_from), Shifted(wood, d), cv::FILLED);
    const int grains = rng.Int(2, 4);
    for (int g = 0; g < grains; ++g) {
      const int x = rng.Int(x0 + 1, std::max(x0 + 1, x1 - 2));
      cv::line(img, {x, rows_from}, {x, rows_to - 1}, Shifted(wood, d - 18), 1, cv::LINE_8);
    }
    cv::line(img, {x0, rows_from}, {x0, rows_to - 1}, Shifted(wood, -45), 1, cv::LINE_8);
  }
}

// Wood planks running along u: `planks` per texture, each a row of boards with
// joints at random positions, per-board tint and grain.
void DrawPlanks(cv::Mat& img, Rng& rng, int planks, const Rgb& wood) {
  const int w = img.cols;
  const double pitch = static_cast<double>(img.rows) / planks;
  for (int p = 0; p < planks; ++p) {
    const int y0 = static_cast<int>(std::lround(p * pitch)), y1 = static_cast<int>(std::lround((p + 1) * pitch));
    const int joint = rng.Int(0, w - 1);
    for (int half = 0; half < 2; ++half) {
      const double d = rng.Uniform(-18, 18);
      const int xa = half == 0 ? 0 : joint, xb = half == 0 ? joint : w;
      if (xb > xa) cv::rectangle(img, cv::Rect(xa, y0, xb - xa, y1 - y0), Shifted(wood, d), cv::FILLED);
    }
    const int grains = rng.Int(3, 6);
    for (int g = 0; g < grains; ++g) {
      const int y = rng.Int(y0 + 1, std::max(y0 + 1, y1 - 2));
      const double amp = rng.Uniform(0.5, 2.5), phase = rng.Uniform(0, 2 * std::numbers::pi);
      for (int x = 0; x < w; ++x) {
        const int yy = std::clamp(y + static_cast<int>(std::lround(amp * std::sin(phase + 2 * std::numbers::pi * x / w * 3))), y0, y1 - 1);
        uint8_t* px = img.ptr<uint8_t>(yy) + 3 * x;
        for (int c = 0; c < 3; ++c) px[c] = static_cast<uint8_t>(std::max(0, px[c] - 22));
      }
    }
    cv::line(img, {0, y0}, {w - 1, y0}, Shifted(wood, -55), 1, cv::LINE_8);
    cv::line(img, {joint, y0}, {joint, y1 - 1}, Shifted(wood, -55), 1, cv::LINE_8);
  }
}

int RowAtHeight(double z_m, double wall_height_m) {
  return std::clamp(static_cast<int>(std::lround((1.0 - z_m / wall_height_m) * kSurfaceTexturePx)), 0,
                    kSurfaceTexturePx);
}

}  // namespace

std::string_view Name(WallFinish finish) {
  switch (finish) {
    case WallFinish::kPaint: return "paint";
    case WallFinish::kWallpaper: return "wallpaper";
    case WallFinish::kTiles: return "tiles";
    case WallFinish::kWainscot: return "wainscot";
  }
  return "?";
}

RoomLook DrawRoomLook(std::string_view world_name, const sim::RoomSpec& room) {
  const LookModel& model = ModelFor(room.category);
  Rng rng(SeedFromName(absl::StrCat(std::string(world_name), "/", room.id)));
  RoomLook look;
  look.wall_rgb = DrawColour(model.walls, rng);
  look.floor_rgb = DrawColour(model.floors, rng);
  look.floor_pattern = static_cast<FloorPattern>(rng.Pick(model.floor_patterns));
  look.wall_finish = static_cast<WallFinish>(rng.Pick(model.finishes));
  look.accent_rgb = model.accents[static_cast<size_t>(rng.Int(0, static_cast<int>(model.accents.size()) - 1))];
  look.texture_seed = rng.Next();
  if (room.wall_rgb) look.wall_rgb = *room.wall_rgb;
  if (room.floor_rgb) look.floor_rgb = *room.floor_rgb;
  if (room.floor_pattern) look.floor_pattern = *room.floor_pattern;
  return look;
}

RoomLook DrawRoomLook(const sim::World& world, int room) {
  return DrawRoomLook(world.name(), world.spec().rooms[static_cast<size_t>(room)]);
}

cv::Mat WallTexture(const RoomLook& look, double wall_height_m) {
  Rng rng(look.texture_seed ^ 0x57a11ull);
  const int n = kSurfaceTexturePx;
  cv::Mat img(n, n, CV_8UC3, ToScalar(look.wall_rgb));
  switch (look.wall_finish) {
    case WallFinish::kPaint:
      break;
    case WallFinish::kWallpaper: {
      const int stripes = 4 * rng.Int(1, 3);  // per metre
      const double pitch = static_cast<double>(n) / stripes;
      const Rgb stripe = Mix(look.wall_rgb, look.accent_rgb, rng.Uniform(0.15, 0.3));
      for (int s = 0; s < stripes; ++s) {
        const int x0 = static_cast<int>(std::lround(s * pitch));
        const int width = static_cast<int>(0.4 * pitch);
        cv::rectangle(img, cv::Rect(x0, 0, width, n), ToScalar(stripe), cv::FILLED);
        cv::line(img, {x0 + width + 2, 0}, {x0 + width + 2, n - 1}, ToScalar(look.accent_rgb), 1, cv::LINE_8);
      }
      break;
    }
    case WallFinish::kTiles: {
      const int top = RowAtHeight(std::min(1.5, wall_height_m), wall_height_m);
      constexpr int kTilesPerMetre[] = {5, 6, 8};
      const int per_m = kTilesPerMetre[rng.Int(0, 2)];
      const Rgb tile = Mix(look.wall_rgb, {250, 250, 250}, 0.4);
      // Square tiles: a course is 1/per_m metres high, n / wall_height_m rows per metre.
      DrawTiles(img, rng, per_m, n / (wall_height_m * per_m), top, n, tile, look.accent_rgb, 5);
      cv::line(img, {0, top}, {n - 1, top}, ToScalar(look.accent_rgb), 2, cv::LINE_8);
      break;
    }
    case WallFinish::kWainscot: {
      const int top = RowAtHeight(std::min(1.0, wall_height_m), wall_height_m);
      DrawBoards(img, rng, 6, top, n, look.accent_rgb);
      cv::rectangle(img, cv::Rect(0, std::max(0, top - 3), n, 4), Shifted(look.accent_rgb, -30), cv::FILLED);
      break;
    }
  }
  AddBlotches(img, rng, 6, 6);
  AddGrain(img, rng, 3);
  // Skirting board, 8 cm.
  const int skirt = RowAtHeight(0.08, wall_height_m);
  cv::rectangle(img, cv::Rect(0, skirt, n, n - skirt), Shifted(look.accent_rgb, -20), cv::FILLED);
  cv::line(img, {0, skirt}, {n - 1, skirt}, Shifted(look.accent_rgb, -60), 1, cv::LINE_8);
  return img;
}

cv::Mat FloorTexture(const RoomLook& look) {
  Rng rng(look.texture_seed ^ 0xf100full);
  const int n = kSurfaceTexturePx;
  cv::Mat img(n, n, CV_8UC3, ToScalar(look.floor_rgb));
  switch (look.floor_pattern) {
    case FloorPattern::kPlain:
      AddBlotches(img, rng, 10, 10);
      for (int i = 0; i < 60; ++i) {  // specks
        const int x = rng.Int(0, n - 1);
        const int y = rng.Int(0, n - 1);
        const double d = rng.Uniform(-40, 40);
        cv::circle(img, {x, y}, rng.Int(1, 2), Shifted(look.floor_rgb, d), cv::FILLED, cv::LINE_8);
      }
      AddGrain(img, rng, 4);
      break;
    case FloorPattern::kTiles: {
      constexpr int kTilesPerMetre[] = {2, 3, 4};
      const int per_m = kTilesPerMetre[rng.Int(0, 2)];
      const Rgb grout = Mix(look.floor_rgb, look.accent_rgb, 0.6);
      DrawTiles(img, rng, per_m, static_cast<double>(n) / per_m, 0, n, look.floor_rgb, grout, 9);
      AddBlotches(img, rng, 6, 6);
      AddGrain(img, rng, 4);
      break;
    }
    case FloorPattern::kCarpet: {
      // 0.5 m carpet tiles laid in alternating directions, fine pile noise.
      for (int ty = 0; ty < 2; ++ty) {
        for (int tx = 0; tx < 2; ++tx) {
          const double d = ((tx + ty) % 2 == 0 ? 5.0 : -5.0) + rng.Uniform(-3, 3);
          cv::rectangle(img, cv::Rect(tx * n / 2, ty * n / 2, n / 2, n / 2), Shifted(look.floor_rgb, d), cv::FILLED);
        }
      }
      AddGrain(img, rng, 14);
      cv::line(img, {0, 0}, {n - 1, 0}, Shifted(look.floor_rgb, -25), 1, cv::LINE_8);
      cv::line(img, {0, n / 2}, {n - 1, n / 2}, Shifted(look.floor_rgb, -25), 1, cv::LINE_8);
      cv::line(img, {0, 0}, {0, n - 1}, Shifted(look.floor_rgb, -25), 1, cv::LINE_8);
      cv::line(img, {n / 2, 0}, {n / 2, n - 1}, Shifted(look.floor_rgb, -25), 1, cv::LINE_8);
      break;
    }
    case FloorPattern::kWood:
      DrawPlanks(img, rng, 8, look.floor_rgb);
      AddGrain(img, rng, 3);
      break;
  }
  return img;
}

cv::Mat CeilingTexture(uint64_t seed) {
  Rng rng(seed ^ 0xce111ull);
  const int n = kSurfaceTexturePx;
  const Rgb base{232, 232, 228};
  cv::Mat img(n, n, CV_8UC3, ToScalar(base));
  AddGrain(img, rng, 6);
  for (int i = 0; i < 300; ++i) {  // perforations of acoustic tiles
    const int x = rng.Int(0, n - 1);
    const int y = rng.Int(0, n - 1);
    img.at<cv::Vec3b>(y, x) = cv::Vec3b(170, 170, 172);
  }
  const int light = rng.Int(0, 3);  // one of the four tiles is a light panel
  const int lx = (light % 2) * n / 2, ly = (light / 2) * n / 2;
  cv::rectangle(img, cv::Rect(lx + 8, ly + 8, n / 2 - 16, n / 2 - 16), cv::Scalar(255, 255, 255), cv::FILLED);
  for (int k = 1; k < 4; ++k) {  // louvres
    const int y = ly + 8 + k * (n / 2 - 16) / 4;
    cv::line(img, {lx + 8, y}, {lx + n / 2 - 9, y}, cv::Scalar(200, 200, 205), 2, cv::LINE_8);
  }
  for (int g = 0; g < n; g += n / 2) {  // the T-bar grid
    cv::line(img, {g, 0}, {g, n - 1}, cv::Scalar(150, 150, 150), 2, cv::LINE_8);
    cv::line(img, {0, g}, {n - 1, g}, cv::Scalar(150, 150, 150), 2, cv::LINE_8);
  }
  return img;
}

cv::Mat ExteriorTexture() {
  Rng rng(SeedFromName("exterior"));
  cv::Mat img(kSurfaceTexturePx, kSurfaceTexturePx, CV_8UC3, Bgr(120, 120, 124));
  AddBlotches(img, rng, 8, 12);
  AddGrain(img, rng, 8);
  return img;
}

int FurnitureVariant(std::string_view world_name, std::string_view furniture_id) {
  Rng rng(SeedFromName(absl::StrCat(std::string(world_name), "/", std::string(furniture_id))));
  return rng.Int(0, kFurnitureVariants - 1);
}

cv::Mat FurnitureTexture(sim::FurnitureType type, int variant) {
  using sim::FurnitureType;
  Rng rng(SeedFromName(absl::StrCat("furniture/", std::string(sim::Name(type)), "/", variant)));
  const int n = kSurfaceTexturePx;
  const size_t v = static_cast<size_t>(std::clamp(variant, 0, kFurnitureVariants - 1));
  switch (type) {
    case FurnitureType::kDesk:
    case FurnitureType::kTable:
    case FurnitureType::kShelf:
    case FurnitureType::kBookcase: {
      static constexpr Rgb kWoods[kFurnitureVariants] = {{196, 160, 110}, {150, 105, 65}, {222, 218, 208}};
      cv::Mat img(n, n, CV_8UC3, ToScalar(kWoods[v]));
      DrawPlanks(img, rng, 4, kWoods[v]);
      AddGrain(img, rng, 4);
      return img;
    }
    case FurnitureType::kCounter: {
      static constexpr Rgb kLaminates[kFurnitureVariants] = {{228, 226, 220}, {90, 90, 96}, {200, 180, 150}};
      cv::Mat img(n, n, CV_8UC3, ToScalar(kLaminates[v]));
      for (int i = 0; i < 500; ++i) {
        const int x = rng.Int(0, n - 1);
        const int y = rng.Int(0, n - 1);
        const double d = rng.Uniform(-50, 50);
        cv::circle(img, {x, y}, 1, Shifted(kLaminates[v], d), cv::FILLED, cv::LINE_8);
      }
      // Cupboard door gaps every 0.5 m.
      cv::line(img, {0, 0}, {0, n - 1}, Shifted(kLaminates[v], -70), 2, cv::LINE_8);
      cv::line(img, {n / 2, 0}, {n / 2, n - 1}, Shifted(kLaminates[v], -70), 2, cv::LINE_8);
      AddGrain(img, rng, 3);
      return img;
    }
    case FurnitureType::kCabinet: {
      static constexpr Rgb kPaints[kFurnitureVariants] = {{180, 184, 190}, {60, 66, 80}, {230, 230, 226}};
      cv::Mat img(n, n, CV_8UC3, ToScalar(kPaints[v]));
      for (int y = 0; y < n; y += 4) cv::line(img, {0, y}, {n - 1, y}, Shifted(kPaints[v], rng.Uniform(-6, 6)), 1);
      for (int k = 0; k < 4; ++k) {  // drawer fronts with handles
        const int y = k * n / 4;
        cv::line(img, {0, y}, {n - 1, y}, Shifted(kPaints[v], -60), 2, cv::LINE_8);
        cv::rectangle(img, cv::Rect(n / 2 - 20, y + n / 8 - 3, 40, 6), Shifted(kPaints[v], -90), cv::FILLED);
      }
      AddGrain(img, rng, 3);
      return img;
    }
    case FurnitureType::kChair:
    case FurnitureType::kSofa: {
      static constexpr Rgb kFabrics[kFurnitureVariants] = {{50, 54, 64}, {140, 40, 40}, {60, 100, 130}};
      cv::Mat img(n, n, CV_8UC3, ToScalar(kFabrics[v]));
      for (int y = 0; y < n; y += 4) {  // weave
        for (int x = (y / 4) % 2 * 2; x < n; x += 4) {
          cv::rectangle(img, cv::Rect(x, y, 2, 2), Shifted(kFabrics[v], 18), cv::FILLED);
        }
      }
      AddGrain(img, rng, 10);
      return img;
    }
  }
  return cv::Mat(n, n, CV_8UC3, cv::Scalar(128, 128, 128));
}

cv::Mat DoorTexture(uint64_t seed) {
  Rng rng(seed ^ 0xd00full);
  static constexpr Rgb kLeaves[] = {{170, 120, 75}, {225, 222, 212}, {120, 80, 50}, {96, 120, 140}};
  const Rgb leaf = kLeaves[rng.Int(0, 3)];
  const int w = 128, h = 256;
  cv::Mat img(h, w, CV_8UC3, ToScalar(leaf));
  AddGrain(img, rng, 5);
  // Two recessed panels and a frame.
  cv::rectangle(img, cv::Rect(0, 0, w, h), Shifted(leaf, -60), 3, cv::LINE_8);
  cv::rectangle(img, cv::Rect(18, 20, w - 36, 96), Shifted(leaf, -35), 3, cv::LINE_8);
  cv::rectangle(img, cv::Rect(18, 140, w - 36, 96), Shifted(leaf, -35), 3, cv::LINE_8);
  // Handle at about 1 m (row 128 of a 2 m leaf), on the right.
  cv::rectangle(img, cv::Rect(w - 26, 120, 8, 22), cv::Scalar(60, 60, 60), cv::FILLED);
  cv::rectangle(img, cv::Rect(w - 40, 124, 22, 5), cv::Scalar(200, 200, 205), cv::FILLED);
  // A name plate.
  cv::rectangle(img, cv::Rect(w / 2 - 22, 70, 44, 14), cv::Scalar(210, 215, 215), cv::FILLED);
  cv::putText(img, "ROOM", {w / 2 - 18, 81}, cv::FONT_HERSHEY_PLAIN, 0.8, cv::Scalar(30, 30, 30), 1, cv::LINE_8);
  return img;
}

}  // namespace avs::sim::render
