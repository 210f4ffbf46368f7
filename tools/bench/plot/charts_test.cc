// Bar charts: round axis ticks; one bar per estimate with data, heights in
// proportion to the means, error bars where there is an interval, the bar's
// colour in the PNG where the bar is and the background above it; bad charts
// are refused naming what is wrong.
#include "tools/bench/plot/charts.h"

#include <filesystem>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "tests/support/process.h"
#include "tools/bench/plot/plot_test_util.h"

namespace avs::bench::plot {
namespace {

using ::testing::DoubleNear;
using ::testing::HasSubstr;
using ::testing::Pointwise;
using testing::ColorDistance;
using testing::Count;
using testing::ParseSvg;

constexpr Color kInformed{31, 119, 180, 1.0};
constexpr Color kUninformed{255, 127, 14, 1.0};
constexpr Color kOracle{148, 103, 189, 1.0};

BarChart MethodsChart() {
  BarChart chart;
  chart.title = "three_rooms";
  chart.subtitle = "means over successful trials, 95 % t-intervals";
  chart.categories = {"informed", "uninformed", "oracle"};
  chart.series = {"unknown map"};
  chart.category_colors = {kInformed, kUninformed, kOracle};
  BarPanel length{"trajectory length (m)", {}, 1};
  length.values = {{{5, 40.0, 30.0, 50.0}}, {{5, 80.0, 60.0, 100.0}}, {{5, 10.0, 9.0, 11.0}}};
  BarPanel time{"search time (min)", {}, 1};
  time.values = {{{5, 6.0, 5.0, 7.0}}, {{0, 0, 0, 0}}, {{1, 1.5, 1.5, 1.5}}};
  chart.panels = {length, time};
  return chart;
}

TEST(BenchPlotAxisTicksTest, RoundStepsCoveringTheMaximum) {
  auto near = [](std::vector<double> expected) { return Pointwise(DoubleNear(1e-9), expected); };
  EXPECT_THAT(AxisTicks(7.3), near({0, 2, 4, 6, 8}));
  EXPECT_THAT(AxisTicks(1.0), near({0, 0.2, 0.4, 0.6, 0.8, 1.0}));
  EXPECT_THAT(AxisTicks(112, 6), near({0, 20, 40, 60, 80, 100, 120}));
  EXPECT_THAT(AxisTicks(112, 5), near({0, 25, 50, 75, 100, 125}));
  EXPECT_THAT(AxisTicks(0), near({0, 1}));
  EXPECT_THAT(AxisTicks(NAN), near({0, 1}));
  for (double v : {0.013, 0.9, 3.0, 36.4, 999.0, 12345.0}) {
    const std::vector<double> t = AxisTicks(v);
    EXPECT_GE(t.back(), v);
    EXPECT_LE(t.size(), 7u);
    EXPECT_GE(t.size(), 2u);
  }
}

TEST(BenchPlotBarChartTest, BarsWhereTheDataIsInBothOutputs) {
  absl::StatusOr<BarChartDrawing> d = DrawBarChart(MethodsChart(), 900, 400);
  ASSERT_TRUE(d.ok()) << d.status();
  // 3 + 2 bars: the uninformed time has no data.
  ASSERT_EQ(d->bars.size(), 5u);
  // Heights in proportion to the means within a panel (same axis).
  const DrawnBar& informed = d->bars[0];
  const DrawnBar& uninformed = d->bars[1];
  const DrawnBar& oracle = d->bars[2];
  EXPECT_EQ(informed.panel, 0);
  EXPECT_EQ(uninformed.category, 1);
  EXPECT_NEAR(uninformed.height / informed.height, 2.0, 0.01);
  EXPECT_NEAR(oracle.height / informed.height, 0.25, 0.01);
  EXPECT_EQ(d->bars[3].panel, 1);
  EXPECT_EQ(d->bars[4].category, 2);
  // Bars share a baseline and stand in category order.
  EXPECT_NEAR(informed.y + informed.height, uninformed.y + uninformed.height, 1e-9);
  EXPECT_LT(informed.x, uninformed.x);
  EXPECT_LT(uninformed.x, oracle.x);

  absl::StatusOr<std::string> svg = d->canvas.ToSvg();
  ASSERT_TRUE(svg.ok());
  absl::StatusOr<std::vector<testing::SvgElement>> els = ParseSvg(*svg);
  ASSERT_TRUE(els.ok()) << els.status();
  EXPECT_EQ(Count(*els, "rect", "bar"), 5);
  EXPECT_EQ(Count(*els, "line", "error-bar"), 4 * 3);  // four bars with n >= 2 and an interval
  EXPECT_EQ(Count(*els, "text", "no-data"), 1);
  EXPECT_EQ(Count(*els, "text", "category"), 6);
  EXPECT_EQ(Count(*els, "text", "panel-title"), 2);

  const std::string dir = avs::testing::MakeTempDir();
  ASSERT_TRUE(d->canvas.WriteSvgAndPng(dir + "/bars").ok());
  const cv::Mat png = cv::imread(dir + "/bars.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 900);
  EXPECT_EQ(png.rows, 400);
  const Color colors[] = {kInformed, kUninformed, kOracle, kInformed, kOracle};
  for (size_t i = 0; i < d->bars.size(); ++i) {
    const DrawnBar& b = d->bars[i];
    // Inside the bar, off its centre line (where the error bar is): the bar's colour.
    const int x = static_cast<int>(b.x + 0.25 * b.width), y = static_cast<int>(b.y + 0.75 * b.height);
    EXPECT_LE(ColorDistance(png.at<cv::Vec3b>(y, x), colors[i]), 2) << "bar " << i;
    // Above the bar and its label: background.
    if (b.y > 150) {
      EXPECT_LE(ColorDistance(png.at<cv::Vec3b>(static_cast<int>(b.y) - 40, x), kWhite), 40) << i;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(BenchPlotBarChartTest, SeriesByColourGetALegend) {
  BarChart chart;
  chart.categories = {"informed", "frontier"};
  chart.series = {"unknown map", "known map"};
  chart.series_colors = {kInformed, kUninformed};
  chart.panels = {{"time (min)", {{{3, 2, 1, 3}, {3, 1, 0.5, 1.5}}, {{3, 4, 3, 5}, {3, 3, 2, 4}}}, 1}};
  absl::StatusOr<BarChartDrawing> d = DrawBarChart(chart, 500, 300);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->bars.size(), 4u);
  const std::vector<testing::SvgElement> els = *ParseSvg(*d->canvas.ToSvg());
  EXPECT_EQ(Count(els, "rect", "legend-swatch"), 2);
  EXPECT_EQ(Count(els, "text", "legend"), 2);
  const cv::Mat img = *d->canvas.ToImage();
  const DrawnBar& known = d->bars[1];
  EXPECT_EQ(known.series, 1);
  EXPECT_LE(ColorDistance(img.at<cv::Vec3b>(static_cast<int>(known.y + 0.8 * known.height),
                                            static_cast<int>(known.x + 0.2 * known.width)),
                          kUninformed),
            2);
}

TEST(BenchPlotBarChartTest, BadChartsAreRefusedNamingTheProblem) {
  auto error = [](const BarChart& c, int w = 900, int h = 400) {
    absl::StatusOr<BarChartDrawing> d = DrawBarChart(c, w, h);
    return d.ok() ? std::string("ok") : std::string(d.status().message());
  };
  BarChart empty = MethodsChart();
  empty.categories.clear();
  EXPECT_THAT(error(empty), HasSubstr("at least one category"));
  BarChart no_panels = MethodsChart();
  no_panels.panels.clear();
  EXPECT_THAT(error(no_panels), HasSubstr("panel"));
  BarChart colours = MethodsChart();
  colours.category_colors.pop_back();
  EXPECT_THAT(error(colours), HasSubstr("category_colors has 2 colours for 3 categories"));
  BarChart rows = MethodsChart();
  rows.panels[1].values.pop_back();
  EXPECT_THAT(error(rows), HasSubstr("panel 1 ('search time (min)'): 2 categories"));
  BarChart outside = MethodsChart();
  outside.panels[0].values[2][0] = {4, 10.0, 11.0, 12.0};
  EXPECT_THAT(error(outside), HasSubstr("category 'oracle', series 'unknown map': the interval [11, 12]"));
  BarChart nan = MethodsChart();
  nan.panels[0].values[0][0].mean = NAN;
  EXPECT_THAT(error(nan), HasSubstr("finite"));
  BarChart negative = MethodsChart();
  negative.panels[0].values[0][0] = {2, -1.0, -2.0, 0.0};
  EXPECT_THAT(error(negative), HasSubstr("negative mean"));
  EXPECT_THAT(error(MethodsChart(), 200, 400), HasSubstr("too small"));
}

}  // namespace
}  // namespace avs::bench::plot
