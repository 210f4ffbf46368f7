// Test helpers for the plot library: a minimal reader of the SVG the canvas
// writes (well-formedness — one root <svg>, every tag closed in order — and
// the elements with their attributes), and a colour distance for PNG pixels.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "opencv2/core.hpp"
#include "tools/bench/plot/canvas.h"

namespace avs::bench::plot::testing {

struct SvgElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  // character data directly inside (text elements)
};

// The elements of an SVG document in document order, the root included.
// InvalidArgument if it is not well-formed as far as this reader checks: an
// XML declaration, then exactly one <svg> root; every start tag closed by the
// matching end tag (or self-closed); quoted attribute values; no stray '<'.
absl::StatusOr<std::vector<SvgElement>> ParseSvg(const std::string& svg);

// Elements named `name` (and, when `cls` is not empty, with class="cls").
int Count(const std::vector<SvgElement>& elements, const std::string& name, const std::string& cls = "");

// Largest per-channel difference between a BGR pixel and a colour.
int ColorDistance(const cv::Vec3b& bgr, const Color& color);

}  // namespace avs::bench::plot::testing
