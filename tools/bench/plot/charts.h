// Grouped bar charts with confidence-interval error bars (the paper's Fig. 9:
// mean search time and trajectory length per method, unknown and known map),
// drawn on a Canvas (canvas.h), so one chart gives an SVG and a PNG.
//
// A chart has one or more panels side by side sharing the categories (groups
// on the x axis, e.g. methods) and the series (bars within a group, e.g. map
// modes). Each bar is an Estimate: its mean and interval [ci_low, ci_high].
// The y axis of each panel starts at 0 and ends at a round number above the
// highest interval end; a bar with n = 0 is not drawn ("no data" is written in
// its slot); an interval reaching below 0 is drawn clipped at 0.
//
// Colours: with `category_colors` every bar of a category has its colour, the
// series told apart by opacity (1, 0.55, 0.3, ...); else each series has its
// colour from `series_colors`. Pure; thread-compatible.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "tools/bench/plot/canvas.h"

namespace avs::bench::plot {

struct Estimate {
  int n = 0;  // observations behind the mean; 0: no bar
  double mean = 0.0;
  double ci_low = 0.0;
  double ci_high = 0.0;
};

struct BarPanel {
  std::string title;                          // e.g. "trajectory length (m)"
  std::vector<std::vector<Estimate>> values;  // [category][series]
  int decimals = 1;                           // of the value written above each bar
};

struct BarChart {
  std::string title;
  std::string subtitle;  // a second, smaller line (e.g. what the error bars are)
  std::vector<std::string> categories;
  std::vector<std::string> series;
  std::vector<Color> series_colors;    // one per series, or empty with category_colors
  std::vector<Color> category_colors;  // empty, or one per category
  std::vector<BarPanel> panels;
};

// Where a bar was drawn (pixels), for callers that annotate or check the figure.
struct DrawnBar {
  int panel = 0, category = 0, series = 0;
  double x = 0.0, y = 0.0, width = 0.0, height = 0.0;  // top-left and size
};

struct BarChartDrawing {
  Canvas canvas;
  std::vector<DrawnBar> bars;
};

// The largest number of categories × series per panel the layout takes.
inline constexpr int kMaxBarsPerPanel = 64;

// InvalidArgument (naming the panel, category and series) for: no category,
// series or panel; colour lists of the wrong length; a panel whose values are
// not categories × series; a non-finite or negative mean or n; an interval
// that does not contain its mean; more than kMaxBarsPerPanel bars per panel;
// a canvas too small for the layout (below 160 × 120 px per panel).
absl::StatusOr<BarChartDrawing> DrawBarChart(const BarChart& chart, int width_px = 960, int height_px = 440);

// Ticks of a y axis from 0 covering [0, max_value]: a step of 1, 2, 2.5 or 5
// times a power of ten giving at most `max_ticks` intervals; the last tick is
// >= max_value. max_value <= 0 gives the axis 0..1.
std::vector<double> AxisTicks(double max_value, int max_ticks = 6);

}  // namespace avs::bench::plot
