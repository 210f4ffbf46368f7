#include "onboard/app/sim_overrides.h"

#include <cmath>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "tools/sim/world/vocabulary.h"

namespace avs::onboard::app {
namespace {

absl::StatusOr<std::vector<double>> Numbers(const std::string& text, char separator, const std::string& flag) {
  std::vector<double> out;
  const std::vector<std::string> parts = absl::StrSplit(text, separator);
  for (const std::string& part : parts) {
    double v = 0;
    if (!absl::SimpleAtod(part, &v) || !std::isfinite(v)) {
      return absl::InvalidArgumentError(absl::StrCat(flag, ": '", part, "' is not a finite number"));
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace

absl::StatusOr<std::array<double, 3>> ParseStartPose(const std::string& text) {
  absl::StatusOr<std::vector<double>> v = Numbers(text, ',', "--start");
  if (!v.ok()) return v.status();
  if (v->size() != 3) return absl::InvalidArgumentError(absl::StrCat("--start: want X,Y,YAW, got '", text, "'"));
  return std::array<double, 3>{(*v)[0], (*v)[1], (*v)[2]};
}

absl::StatusOr<sim::ObjectSpec> ParseObjectPlacement(const std::string& text) {
  const size_t at = text.find('@');
  if (at == std::string::npos || at == 0 || at + 1 == text.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--place-object: want LABEL@FURNITURE[:DX:DY[:YAW]], e.g. cereal_box@k_table, got '", text, "'"));
  }
  sim::ObjectSpec spec;
  const std::string label = text.substr(0, at);
  std::optional<sim::ObjectLabel> parsed = sim::ParseObjectLabel(label);
  if (!parsed) return absl::InvalidArgumentError(absl::StrCat("--place-object: unknown object label '", label, "'"));
  spec.label = *parsed;
  std::string rest = text.substr(at + 1);
  const size_t colon = rest.find(':');
  if (colon != std::string::npos) {
    absl::StatusOr<std::vector<double>> offset = Numbers(rest.substr(colon + 1), ':', "--place-object");
    if (!offset.ok()) return offset.status();
    if (offset->size() != 2 && offset->size() != 3) {
      return absl::InvalidArgumentError(absl::StrCat("--place-object: after the furniture comes DX:DY[:YAW], got '", text, "'"));
    }
    spec.offset = {(*offset)[0], (*offset)[1]};
    if (offset->size() == 3) spec.yaw_rad = (*offset)[2];
    rest = rest.substr(0, colon);
  }
  spec.on = rest;
  spec.id = absl::StrCat("placed_", label);
  return spec;
}

}  // namespace avs::onboard::app
