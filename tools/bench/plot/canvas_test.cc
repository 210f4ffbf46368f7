// The canvas: the SVG it writes parses back with one element per primitive in
// the order drawn; the PNG OpenCV reads back has the canvas' size, the
// background where nothing was drawn and the primitives' colours where they
// were; translucency blends; dashes leave gaps; bad primitives are refused with
// a message naming them, and every output then fails.
#include "tools/bench/plot/canvas.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "tests/support/process.h"
#include "tools/bench/plot/plot_test_util.h"

namespace avs::bench::plot {
namespace {

using ::testing::HasSubstr;
using testing::ColorDistance;
using testing::Count;
using testing::ParseSvg;

constexpr Color kRed{220, 30, 30, 1.0};
constexpr Color kBlue{20, 60, 200, 1.0};
constexpr Color kBackground{250, 248, 240, 1.0};

Canvas Sample() {
  Canvas c = *Canvas::Create(320, 200, kBackground);
  c.Rect({20, 30}, 80, 60, kRed, Stroke{kBlack, 1.0}, "bar");
  c.Rect({200, 30}, 40, 100, kBlue, std::nullopt, "bar");
  c.Line({10, 180}, {310, 180}, Stroke{kBlack, 2.0}, "axis");
  c.Polyline({{10, 150}, {60, 120}, {110, 160}}, Stroke{kBlue, 3.0}, "path");
  c.Polygon({{150, 150}, {180, 150}, {165, 120}}, kBlue, std::nullopt, "marker");
  c.Circle({280, 160}, 12, kRed, Stroke{kBlack, 1.5});
  c.Text({160, 20}, "trajectory <m> & time", {14, kBlack, TextAnchor::kMiddle}, "title");
  return c;
}

TEST(BenchPlotCanvasTest, SvgHasOneElementPerPrimitiveInOrder) {
  const Canvas c = Sample();
  ASSERT_TRUE(c.status().ok()) << c.status();
  EXPECT_EQ(c.size(), 7u);
  absl::StatusOr<std::string> svg = c.ToSvg();
  ASSERT_TRUE(svg.ok()) << svg.status();
  absl::StatusOr<std::vector<testing::SvgElement>> els = ParseSvg(*svg);
  ASSERT_TRUE(els.ok()) << els.status() << "\n" << *svg;
  ASSERT_EQ(els->size(), 1u + 1u + 7u);  // root, background, primitives
  EXPECT_EQ((*els)[0].name, "svg");
  EXPECT_EQ((*els)[0].attributes.at("width"), "320");
  EXPECT_EQ((*els)[0].attributes.at("height"), "200");
  EXPECT_EQ(Count(*els, "rect", "background"), 1);
  EXPECT_EQ(Count(*els, "rect", "bar"), 2);
  EXPECT_EQ(Count(*els, "line"), 1);
  EXPECT_EQ(Count(*els, "polyline"), 1);
  EXPECT_EQ(Count(*els, "polygon"), 1);
  EXPECT_EQ(Count(*els, "circle"), 1);
  EXPECT_EQ(Count(*els, "text", "title"), 1);
  // Geometry and style survive.
  const testing::SvgElement& bar = (*els)[2];
  EXPECT_EQ(bar.attributes.at("x"), "20.00");
  EXPECT_EQ(bar.attributes.at("width"), "80.00");
  EXPECT_EQ(bar.attributes.at("fill"), "#dc1e1e");
  EXPECT_EQ((*els)[5].attributes.at("points"), "10.00,150.00 60.00,120.00 110.00,160.00");
  EXPECT_EQ((*els)[5].attributes.at("fill"), "none");
  // Text is escaped, and anchored.
  EXPECT_EQ((*els)[8].text, "trajectory &lt;m&gt; &amp; time");
  EXPECT_EQ((*els)[8].attributes.at("text-anchor"), "middle");
}

TEST(BenchPlotCanvasTest, PngHasTheSizeTheBackgroundAndThePrimitives) {
  const std::string dir = avs::testing::MakeTempDir();
  const Canvas c = Sample();
  ASSERT_TRUE(c.WriteSvgAndPng(dir + "/sample").ok());
  EXPECT_TRUE(std::filesystem::file_size(dir + "/sample.svg") > 0);
  const cv::Mat png = cv::imread(dir + "/sample.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 320);
  EXPECT_EQ(png.rows, 200);
  EXPECT_LE(ColorDistance(png.at<cv::Vec3b>(5, 300), kBackground), 1);   // nothing drawn there
  EXPECT_LE(ColorDistance(png.at<cv::Vec3b>(60, 60), kRed), 1);          // inside the red bar
  EXPECT_LE(ColorDistance(png.at<cv::Vec3b>(100, 220), kBlue), 1);       // inside the blue bar
  EXPECT_LE(ColorDistance(png.at<cv::Vec3b>(30, 60), kBlack), 60);       // the red bar's outline
  EXPECT_LE(ColorDistance(png.at<cv::Vec3b>(160, 280), kRed), 1);        // the circle
  EXPECT_LE(ColorDistance(png.at<cv::Vec3b>(140, 165), kBlue), 1);       // the triangle
  EXPECT_LE(ColorDistance(png.at<cv::Vec3b>(180, 150), kBlack), 60);     // the axis line
  // The title is drawn: dark pixels in its row around the centre, none far left.
  int dark = 0;
  for (int y = 8; y <= 22; ++y) {
    for (int x = 60; x <= 260; ++x) dark += ColorDistance(png.at<cv::Vec3b>(y, x), kBlack) < 120;
  }
  EXPECT_GT(dark, 30);
  std::filesystem::remove_all(dir);
}

TEST(BenchPlotCanvasTest, TranslucentFillBlendsAndDashesLeaveGaps) {
  Canvas c = *Canvas::Create(200, 100, kWhite);
  c.Rect({10, 10}, 50, 50, Color{255, 0, 0, 0.5}, std::nullopt);
  c.Line({10, 80}, {190, 80}, Stroke{kBlack, 2.0, 10.0});
  const cv::Mat img = *c.ToImage();
  const cv::Vec3b half = img.at<cv::Vec3b>(35, 35);
  EXPECT_NEAR(half[2], 255, 2);   // red channel
  EXPECT_NEAR(half[1], 128, 3);   // green: halfway to white
  EXPECT_NEAR(half[0], 128, 3);
  int ink = 0, gaps = 0;
  bool was_ink = false;
  for (int x = 12; x <= 188; ++x) {
    const bool now = img.at<cv::Vec3b>(80, x)[0] < 128;
    ink += now;
    if (was_ink && !now) ++gaps;
    was_ink = now;
  }
  EXPECT_GT(ink, 60);
  EXPECT_LT(ink, 120);  // about half the length
  EXPECT_GE(gaps, 7);   // 180 px in 10 px dashes and gaps: 9 dashes
}

TEST(BenchPlotCanvasTest, TextWidthGrowsWithTextAndSize) {
  EXPECT_GT(TextWidthPx("informed", 12), TextWidthPx("oracle", 12));
  EXPECT_NEAR(TextWidthPx("informed", 24), 2 * TextWidthPx("informed", 12), 0.2 * TextWidthPx("informed", 12));
  EXPECT_EQ(TextWidthPx("x", 0), 0.0);
  // End-anchored text ends at its anchor.
  Canvas c = *Canvas::Create(300, 40, kWhite);
  c.Text({250, 30}, "uninformed", {16, kBlack, TextAnchor::kEnd});
  const cv::Mat img = *c.ToImage();
  int last_ink = -1, first_ink = 1000;
  for (int x = 0; x < 300; ++x) {
    for (int y = 0; y < 40; ++y) {
      if (img.at<cv::Vec3b>(y, x)[0] < 128) last_ink = std::max(last_ink, x), first_ink = std::min(first_ink, x);
    }
  }
  EXPECT_NEAR(last_ink, 250, 4);
  EXPECT_NEAR(250 - first_ink, TextWidthPx("uninformed", 16), 5);
}

TEST(BenchPlotCanvasTest, BadInputsAreRefusedWithAClearError) {
  EXPECT_FALSE(Canvas::Create(0, 100).ok());
  EXPECT_FALSE(Canvas::Create(100, Canvas::kMaxSidePx + 1).ok());
  EXPECT_THAT(std::string(Canvas::Create(100, 100, Color{0, 0, 0, 2.0}).status().message()), HasSubstr("opacity"));

  Canvas c = *Canvas::Create(100, 100);
  c.Line({0, 0}, {10, 10}, Stroke{kBlack, 1.0});
  c.Polyline({{0, 0}, {NAN, 3}}, Stroke{kBlack, 1.0});  // primitive 1
  c.Polygon({{0, 0}, {1, 1}}, kRed, std::nullopt);       // primitive 2: too few points
  c.Circle({5, 5}, -1, kRed, std::nullopt);
  c.Text({5, 5}, "", {12, kBlack});
  c.Rect({5, 5}, 10, 10, Color{1, 2, 3, -0.1}, std::nullopt);
  EXPECT_EQ(c.size(), 1u);  // only the line
  ASSERT_FALSE(c.status().ok());
  EXPECT_THAT(std::string(c.status().message()), HasSubstr("primitive 1 (polyline): point 1 is not finite"));
  EXPECT_FALSE(c.ToSvg().ok());
  EXPECT_FALSE(c.ToImage().ok());
  const std::string dir = avs::testing::MakeTempDir();
  EXPECT_FALSE(c.WritePng(dir + "/bad.png").ok());
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.png"));

  const Canvas good = Sample();
  const absl::Status no_dir = good.WriteSvg(dir + "/no/such/dir/x.svg");
  EXPECT_THAT(std::string(no_dir.message()), HasSubstr("cannot write"));
  EXPECT_FALSE(good.WritePng(dir + "/no/such/dir/x.png").ok());
  EXPECT_FALSE(good.WritePng(dir + "/x.unknown_extension").ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace avs::bench::plot
