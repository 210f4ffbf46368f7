#include "tools/bench/plot/plot_test_util.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "absl/strings/str_cat.h"

namespace avs::bench::plot::testing {
namespace {

bool IsNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':'; }

}  // namespace

absl::StatusOr<std::vector<SvgElement>> ParseSvg(const std::string& svg) {
  auto bad = [](const std::string& what, size_t at) {
    return absl::InvalidArgumentError(absl::StrCat("svg: ", what, " at byte ", at));
  };
  size_t i = 0;
  if (svg.rfind("<?xml", 0) != 0) return bad("no XML declaration", 0);
  i = svg.find("?>");
  if (i == std::string::npos) return bad("unterminated XML declaration", 0);
  i += 2;
  std::vector<SvgElement> elements;
  std::vector<size_t> open;  // indices into `elements` of the open elements, innermost last
  int roots = 0;
  while (i < svg.size()) {
    const size_t lt = svg.find('<', i);
    const std::string chars = svg.substr(i, lt == std::string::npos ? std::string::npos : lt - i);
    if (open.empty() && chars.find_first_not_of(" \t\r\n") != std::string::npos) return bad("text outside the root", i);
    if (!open.empty()) elements[open.back()].text += chars;
    if (lt == std::string::npos) break;
    const size_t gt = svg.find('>', lt);
    if (gt == std::string::npos) return bad("unterminated tag", lt);
    if (svg.find('<', lt + 1) < gt) return bad("'<' inside a tag", lt);
    std::string tag = svg.substr(lt + 1, gt - lt - 1);
    i = gt + 1;
    if (!tag.empty() && tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || elements[open.back()].name != name) {
        return bad(absl::StrCat("unmatched </", name, ">"), lt);
      }
      open.pop_back();
      continue;
    }
    const bool self_closing = !tag.empty() && tag.back() == '/';
    if (self_closing) tag.pop_back();
    size_t k = 0;
    while (k < tag.size() && IsNameChar(tag[k])) ++k;
    SvgElement e;
    e.name = tag.substr(0, k);
    if (e.name.empty()) return bad("a tag without a name", lt);
    while (k < tag.size()) {
      while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
      if (k >= tag.size()) break;
      const size_t name_start = k;
      while (k < tag.size() && IsNameChar(tag[k])) ++k;
      const std::string attr = tag.substr(name_start, k - name_start);
      if (attr.empty() || k >= tag.size() || tag[k] != '=' || k + 1 >= tag.size() || tag[k + 1] != '"') {
        return bad(absl::StrCat("a malformed attribute in <", e.name, ">"), lt);
      }
      const size_t end = tag.find('"', k + 2);
      if (end == std::string::npos) return bad("an unterminated attribute value", lt);
      if (e.attributes.count(attr) > 0) return bad(absl::StrCat("attribute '", attr, "' twice"), lt);
      e.attributes[attr] = tag.substr(k + 2, end - k - 2);
      k = end + 1;
    }
    if (open.empty()) {
      if (e.name != "svg") return bad(absl::StrCat("the root is <", e.name, ">, not <svg>"), lt);
      if (++roots > 1) return bad("a second root element", lt);
    }
    if (!self_closing) open.push_back(elements.size());
    elements.push_back(std::move(e));
  }
  if (!open.empty()) return bad(absl::StrCat("<", elements[open.back()].name, "> is never closed"), svg.size());
  if (roots != 1) return bad("no <svg> root", 0);
  return elements;
}

int Count(const std::vector<SvgElement>& elements, const std::string& name, const std::string& cls) {
  return static_cast<int>(std::count_if(elements.begin(), elements.end(), [&](const SvgElement& e) {
    if (e.name != name) return false;
    if (cls.empty()) return true;
    auto it = e.attributes.find("class");
    return it != e.attributes.end() && it->second == cls;
  }));
}

int ColorDistance(const cv::Vec3b& bgr, const Color& color) {
  return std::max({std::abs(bgr[0] - color.b), std::abs(bgr[1] - color.g), std::abs(bgr[2] - color.r)});
}

}  // namespace avs::bench::plot::testing
