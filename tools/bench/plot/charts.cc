#include "tools/bench/plot/charts.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace avs::bench::plot {
namespace {

constexpr Color kAxis{40, 40, 40, 1.0};
constexpr Color kGrid{225, 225, 225, 1.0};
constexpr Color kMuted{110, 110, 110, 1.0};
constexpr double kSeriesOpacity[] = {1.0, 0.55, 0.3};

// Decimals that print `step` exactly (up to 6).
int DecimalsOf(double step) {
  for (int d = 0; d < 6; ++d) {
    const double scaled = step * std::pow(10.0, d);
    if (std::abs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) return d;
  }
  return 6;
}

Color BarColor(const BarChart& chart, int category, int series) {
  if (chart.category_colors.empty()) return chart.series_colors[static_cast<size_t>(series)];
  const Color c = chart.category_colors[static_cast<size_t>(category)];
  return c.WithOpacity(c.opacity * kSeriesOpacity[static_cast<size_t>(series) % std::size(kSeriesOpacity)]);
}

absl::Status Validate(const BarChart& chart, int width_px, int height_px) {
  const int C = static_cast<int>(chart.categories.size()), S = static_cast<int>(chart.series.size());
  if (C == 0 || S == 0 || chart.panels.empty()) {
    return absl::InvalidArgumentError("a bar chart needs at least one category, one series and one panel");
  }
  if (chart.category_colors.empty() && chart.series_colors.size() != static_cast<size_t>(S)) {
    return absl::InvalidArgumentError(absl::StrCat("a bar chart needs one colour per series (", S, "), got ",
                                                   chart.series_colors.size()));
  }
  if (!chart.category_colors.empty() && chart.category_colors.size() != static_cast<size_t>(C)) {
    return absl::InvalidArgumentError(absl::StrCat("category_colors has ", chart.category_colors.size(),
                                                   " colours for ", C, " categories"));
  }
  if (C * S > kMaxBarsPerPanel) {
    return absl::InvalidArgumentError(absl::StrCat(C, " categories x ", S, " series is more than the ",
                                                   kMaxBarsPerPanel, " bars a panel takes"));
  }
  const int panels = static_cast<int>(chart.panels.size());
  if (width_px < 160 * panels || height_px < 120) {
    return absl::InvalidArgumentError(absl::StrCat("a ", width_px, " x ", height_px, " px canvas is too small for ",
                                                   panels, " panel(s) (at least 160 x 120 px each)"));
  }
  for (size_t p = 0; p < chart.panels.size(); ++p) {
    const BarPanel& panel = chart.panels[p];
    const std::string where = absl::StrCat("panel ", p, " ('", panel.title, "')");
    if (panel.values.size() != static_cast<size_t>(C)) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": ", panel.values.size(), " categories of values, the chart has ", C));
    }
    if (panel.decimals < 0 || panel.decimals > 6) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": decimals ", panel.decimals, " is not in [0, 6]"));
    }
    for (int c = 0; c < C; ++c) {
      const std::vector<Estimate>& row = panel.values[static_cast<size_t>(c)];
      if (row.size() != static_cast<size_t>(S)) {
        return absl::InvalidArgumentError(absl::StrCat(where, ", category '", chart.categories[static_cast<size_t>(c)],
                                                       "': ", row.size(), " series of values, the chart has ", S));
      }
      for (int s = 0; s < S; ++s) {
        const Estimate& e = row[static_cast<size_t>(s)];
        const std::string bar = absl::StrCat(where, ", category '", chart.categories[static_cast<size_t>(c)],
                                             "', series '", chart.series[static_cast<size_t>(s)], "'");
        if (e.n < 0) return absl::InvalidArgumentError(absl::StrCat(bar, ": n = ", e.n));
        if (e.n == 0) continue;
        if (!std::isfinite(e.mean) || !std::isfinite(e.ci_low) || !std::isfinite(e.ci_high)) {
          return absl::InvalidArgumentError(absl::StrCat(bar, ": the mean and its interval must be finite"));
        }
        if (e.mean < 0) return absl::InvalidArgumentError(absl::StrCat(bar, ": negative mean ", e.mean));
        if (!(e.ci_low <= e.mean + 1e-9 * std::abs(e.mean) && e.mean <= e.ci_high + 1e-9 * std::abs(e.mean))) {
          return absl::InvalidArgumentError(absl::StrCat(bar, ": the interval [", e.ci_low, ", ", e.ci_high,
                                                         "] does not contain the mean ", e.mean));
        }
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<double> AxisTicks(double max_value, int max_ticks) {
  max_ticks = std::max(1, max_ticks);
  if (!(max_value > 0) || !std::isfinite(max_value)) return {0.0, 1.0};
  const double raw = max_value / max_ticks;
  const double base = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * base;
  for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (std::ceil(max_value / (m * base) - 1e-9) <= max_ticks) {
      step = m * base;
      break;
    }
  }
  const int n = std::max(1, static_cast<int>(std::ceil(max_value / step - 1e-9)));
  std::vector<double> ticks;
  for (int i = 0; i <= n; ++i) ticks.push_back(i * step);
  return ticks;
}

absl::StatusOr<BarChartDrawing> DrawBarChart(const BarChart& chart, int width_px, int height_px) {
  if (absl::Status s = Validate(chart, width_px, height_px); !s.ok()) return s;
  absl::StatusOr<Canvas> canvas = Canvas::Create(width_px, height_px);
  if (!canvas.ok()) return canvas.status();
  BarChartDrawing out{*std::move(canvas), {}};
  Canvas& cv = out.canvas;
  const int C = static_cast<int>(chart.categories.size()), S = static_cast<int>(chart.series.size());

  double top = 16;
  if (!chart.title.empty()) {
    cv.Text({width_px / 2.0, top + 16}, chart.title, {18, kAxis, TextAnchor::kMiddle}, "title");
    top += 26;
  }
  if (!chart.subtitle.empty()) {
    cv.Text({width_px / 2.0, top + 12}, chart.subtitle, {12, kMuted, TextAnchor::kMiddle}, "subtitle");
    top += 20;
  }
  // Legend: the series, when they are told apart by colour or there are several.
  if (chart.category_colors.empty() || S > 1) {
    double x = width_px - 12;
    for (int s = S - 1; s >= 0; --s) {
      const std::string& name = chart.series[static_cast<size_t>(s)];
      const double w = TextWidthPx(name, 12);
      x -= w;
      cv.Text({x, top + 14}, name, {12, kAxis, TextAnchor::kStart}, "legend");
      x -= 18;
      const Color swatch = chart.category_colors.empty()
                               ? chart.series_colors[static_cast<size_t>(s)]
                               : Color{90, 90, 90, kSeriesOpacity[static_cast<size_t>(s) % std::size(kSeriesOpacity)]};
      cv.Rect({x, top + 3}, 13, 13, swatch, Stroke{kAxis, 0.8}, "legend-swatch");
      x -= 16;
    }
    top += 22;
  }

  const double panel_w = static_cast<double>(width_px) / static_cast<double>(chart.panels.size());
  for (size_t p = 0; p < chart.panels.size(); ++p) {
    const BarPanel& panel = chart.panels[p];
    const double px0 = p * panel_w;
    cv.Text({px0 + panel_w / 2, top + 16}, panel.title, {14, kAxis, TextAnchor::kMiddle}, "panel-title");
    const double x0 = px0 + 60, x1 = px0 + panel_w - 14;
    const double y0 = top + 30, y1 = height_px - 50.0;  // plot area, y0 top
    if (!(y1 - y0 > 20) || !(x1 - x0 > 20)) {
      return absl::InvalidArgumentError(absl::StrCat("a ", width_px, " x ", height_px, " px canvas leaves no room for the plot"));
    }
    double max_value = 0;
    for (const auto& row : panel.values) {
      for (const Estimate& e : row) {
        if (e.n > 0) max_value = std::max({max_value, e.mean, e.ci_high});
      }
    }
    const std::vector<double> ticks = AxisTicks(max_value * 1.05);
    const double y_max = ticks.back();
    auto Y = [&](double v) { return y1 - (std::clamp(v, 0.0, y_max) / y_max) * (y1 - y0); };
    const int decimals = DecimalsOf(ticks.size() > 1 ? ticks[1] : 1.0);
    for (const double t : ticks) {
      cv.Line({x0, Y(t)}, {x1, Y(t)}, Stroke{kGrid, 1.0}, "grid");
      cv.Text({x0 - 6, Y(t) + 4}, absl::StrFormat("%.*f", decimals, t), {11, kAxis, TextAnchor::kEnd}, "tick-label");
    }
    cv.Line({x0, y1}, {x1, y1}, Stroke{kAxis, 1.2}, "axis");
    cv.Line({x0, y0}, {x0, y1}, Stroke{kAxis, 1.2}, "axis");

    const double group_w = (x1 - x0) / C;
    const double bar_w = group_w * 0.72 / S;
    for (int c = 0; c < C; ++c) {
      const double gx = x0 + c * group_w;
      std::vector<std::string> ns;
      for (int s = 0; s < S; ++s) {
        const Estimate& e = panel.values[static_cast<size_t>(c)][static_cast<size_t>(s)];
        ns.push_back(absl::StrCat(e.n));
        const double bx = gx + group_w * 0.14 + s * bar_w;
        const double cx = bx + bar_w / 2;
        if (e.n == 0) {
          cv.Text({cx, y1 - 6}, "no data", {10, kMuted, TextAnchor::kMiddle}, "no-data");
          continue;
        }
        const double top_y = Y(e.mean);
        cv.Rect({bx, top_y}, bar_w, y1 - top_y, BarColor(chart, c, s), Stroke{kAxis, 0.8}, "bar");
        out.bars.push_back({static_cast<int>(p), c, s, bx, top_y, bar_w, y1 - top_y});
        double label_y = top_y;
        if (e.n >= 2 && e.ci_high > e.ci_low) {
          const double lo = Y(e.ci_low), hi = Y(e.ci_high), cap = bar_w * 0.2;
          cv.Line({cx, lo}, {cx, hi}, Stroke{kAxis, 1.4}, "error-bar");
          cv.Line({cx - cap, hi}, {cx + cap, hi}, Stroke{kAxis, 1.4}, "error-bar");
          cv.Line({cx - cap, lo}, {cx + cap, lo}, Stroke{kAxis, 1.4}, "error-bar");
          label_y = std::min(label_y, hi);
        }
        cv.Text({cx, label_y - 5}, absl::StrFormat("%.*f", panel.decimals, e.mean), {11, kAxis, TextAnchor::kMiddle},
                "value");
      }
      const double label_x = gx + group_w / 2;
      cv.Text({label_x, y1 + 18}, chart.categories[static_cast<size_t>(c)], {12, kAxis, TextAnchor::kMiddle},
              "category");
      cv.Text({label_x, y1 + 33}, absl::StrCat("n = ", absl::StrJoin(ns, " / ")), {10, kMuted, TextAnchor::kMiddle},
              "count");
    }
  }
  if (!cv.status().ok()) return cv.status();
  return out;
}

}  // namespace avs::bench::plot
