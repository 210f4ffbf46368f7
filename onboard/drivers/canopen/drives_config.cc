#include "onboard/drivers/canopen/drives_config.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <set>

#include "absl/strings/str_cat.h"
#include "onboard/drivers/canopen/canopen_protocol.h"

namespace avs::onboard::drivers::canopen {
namespace {

using common::ConfigReader;
using common::Range;

// "0x201" (hex) or "513" (decimal); YAML hands hex integers over as text.
std::optional<uint32_t> ParseUnsigned(const std::string& text) {
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const char* begin = text.data() + (hex ? 2 : 0);
  const char* end = text.data() + text.size();
  uint32_t v = 0;
  auto [ptr, ec] = std::from_chars(begin, end, v, hex ? 16 : 10);
  if (ec != std::errc() || ptr != end || begin == end) return std::nullopt;
  return v;
}

void ReadCobId(ConfigReader& r, std::string_view key, uint32_t* out) {
  std::string text;
  r.Required(key, &text);
  if (!r.ok()) return;
  const std::optional<uint32_t> v = ParseUnsigned(text);
  if (!v) {
    r.Error(key, "expected a COB-id such as 0x181, got '" + text + "'");
  } else if (!IsPdoCobId(*v)) {
    r.Error(key, absl::StrCat("PDO COB-id 0x", absl::Hex(*v), " is outside 0x181..0x57F"));
  } else {
    *out = *v;
  }
}

const std::vector<std::pair<std::string_view, PdoObject>>& ObjectChoices() {
  static const auto* choices = new std::vector<std::pair<std::string_view, PdoObject>>{
      {"controlword", PdoObject::kControlword},        {"0x6040", PdoObject::kControlword},
      {"target_velocity", PdoObject::kTargetVelocity}, {"0x60FF", PdoObject::kTargetVelocity},
      {"statusword", PdoObject::kStatusword},          {"0x6041", PdoObject::kStatusword},
      {"velocity_actual", PdoObject::kVelocityActual}, {"0x606C", PdoObject::kVelocityActual},
      {"position_actual", PdoObject::kPositionActual}, {"0x6064", PdoObject::kPositionActual},
      {"0x60ff", PdoObject::kTargetVelocity},          {"0x606c", PdoObject::kVelocityActual},
  };
  return *choices;
}

void ReadPdos(ConfigReader& r, std::string_view key, bool master_to_drive, std::vector<PdoMapping>* out) {
  out->clear();
  r.List(key, true, [&](ConfigReader& p, size_t) {
    PdoMapping m;
    ReadCobId(p, "cob_id", &m.cob_id);
    unsigned next_offset = 0;
    p.List("map", true, [&](ConfigReader& e, size_t) {
      PdoEntry entry;
      e.Enum("object", &entry.object, ObjectChoices(), true);
      uint32_t offset = next_offset;
      e.Optional("offset", &offset, Range{0, 7});
      entry.offset_bytes = static_cast<uint8_t>(offset);
      next_offset = offset + GetPdoObjectInfo(entry.object).size_bytes;
      m.entries.push_back(entry);
    });
    if (p.ok()) {
      if (std::string err = CheckPdoMapping(m, master_to_drive); !err.empty()) p.Error("map", err);
    }
    out->push_back(std::move(m));
  });
}

// Rules shared by the parser and ValidateDrivesConfig. Each returns "" when OK.
std::string CheckTiming(const DrivesConfig& c, std::string* key) {
  if (c.heartbeat_timeout_s <= c.drive_heartbeat_period_s) {
    *key = "heartbeat_timeout_s";
    return absl::StrCat("must exceed drive_heartbeat_period_s (", c.drive_heartbeat_period_s,
                        " s) or every drive is reported lost");
  }
  if (c.drive_heartbeat_timeout_s <= c.heartbeat_period_s) {
    *key = "drive_heartbeat_timeout_s";
    return absl::StrCat("must exceed heartbeat_period_s (", c.heartbeat_period_s,
                        " s) or the drives quick-stop on a healthy master");
  }
  if (!IsValidNodeId(c.master_node_id)) {
    *key = "master_node_id";
    return "expected a node id in [1, 127]";
  }
  if (c.max_fault_resets_per_min < 1 || c.max_fault_resets_per_min > 60) {
    *key = "max_fault_resets_per_min";
    return "expected an integer in [1, 60]";
  }
  return {};
}

std::string CheckAxis(const AxisConfig& a, std::string* key) {
  if (a.name.empty()) return (*key = "name"), "must not be empty";
  if (!IsValidNodeId(a.node_id)) return (*key = "node_id"), "expected a node id in [1, 127]";
  if (a.encoder_counts_per_rev == 0) return (*key = "encoder_counts_per_rev"), "must be positive";
  if (!(a.gear_ratio > 0) || !std::isfinite(a.gear_ratio)) return (*key = "gear_ratio"), "must be positive";
  if (!(a.max_velocity_radps > 0) || !std::isfinite(a.max_velocity_radps)) {
    return (*key = "max_velocity_radps"), "must be positive";
  }
  const double max_counts = a.max_velocity_radps * a.encoder_counts_per_rev * a.gear_ratio / (2 * std::numbers::pi);
  if (max_counts > std::numeric_limits<int32_t>::max()) {
    *key = "max_velocity_radps";
    return absl::StrCat("is ", max_counts, " counts/s at the drive, beyond the int32 range of 0x60FF");
  }
  if (std::string err = CheckPdoLayout(a.pdo); !err.empty()) return (*key = "pdo"), err;
  return {};
}

// Cross-axis rules for axis `i` against axes [0, i).
std::string CheckAgainstEarlier(const DrivesConfig& c, size_t i, std::string* key) {
  const AxisConfig& a = c.axes[i];
  if (a.node_id == c.master_node_id) {
    *key = "node_id";
    return absl::StrCat("node id ", a.node_id, " is the master's (master_node_id)");
  }
  for (size_t j = 0; j < i; ++j) {
    const AxisConfig& b = c.axes[j];
    if (b.name == a.name)
      return (*key = "name"), absl::StrCat("duplicate axis name '", a.name, "' (also axes[", j, "])");
    if (b.node_id == a.node_id) {
      *key = "node_id";
      return absl::StrCat("duplicate node id ", a.node_id, " (also axes[", j, "] '", b.name, "')");
    }
  }
  std::set<uint32_t> earlier;
  for (size_t j = 0; j < i; ++j) {
    for (const auto* list : {&c.axes[j].pdo.rpdos, &c.axes[j].pdo.tpdos}) {
      for (const PdoMapping& m : *list) earlier.insert(m.cob_id);
    }
  }
  std::set<uint32_t> own;
  for (const auto* list : {&a.pdo.rpdos, &a.pdo.tpdos}) {
    for (const PdoMapping& m : *list) {
      if (earlier.contains(m.cob_id) || !own.insert(m.cob_id).second) {
        *key = "pdo";
        return absl::StrCat("PDO COB-id 0x", absl::Hex(m.cob_id), " is used twice");
      }
    }
  }
  return {};
}

}  // namespace

absl::Status ParseDrivesConfig(ConfigReader& r, DrivesConfig* out) {
  r.Optional("heartbeat_period_s", &out->heartbeat_period_s, Range{0.01, 10})
      .Optional("heartbeat_timeout_s", &out->heartbeat_timeout_s, Range{0.02, 60})
      .Optional("boot_timeout_s", &out->boot_timeout_s, Range{0.1, 600})
      .Optional("enable_timeout_s", &out->enable_timeout_s, Range{0.1, 60})
      .Optional("drive_heartbeat_period_s", &out->drive_heartbeat_period_s, Range{0.01, 10})
      .Optional("drive_heartbeat_timeout_s", &out->drive_heartbeat_timeout_s, Range{0.02, 60})
      .Optional("master_node_id", &out->master_node_id, Range{1, 127})
      .Optional("auto_reset_comm_faults", &out->auto_reset_comm_faults)
      .Optional("max_fault_resets_per_min", &out->max_fault_resets_per_min, Range{1, 60});
  if (r.ok()) {
    std::string key;
    if (std::string err = CheckTiming(*out, &key); !err.empty()) r.Error(key, err);
  }
  out->axes.clear();
  r.List("axes", true, [&](ConfigReader& a, size_t i) {
    AxisConfig axis;
    a.Required("name", &axis.name)
        .Required("node_id", &axis.node_id, Range{1, 127})
        .Required("encoder_counts_per_rev", &axis.encoder_counts_per_rev, Range{1, 1e9})
        .Required("gear_ratio", &axis.gear_ratio, Range{1e-3, 1e4})
        .Optional("invert", &axis.invert)
        .Required("max_velocity_radps", &axis.max_velocity_radps, Range{1e-3, 1e4});
    axis.pdo = DefaultPdoLayout(axis.node_id);
    a.Section("pdo", false, [&](ConfigReader& p) {
      ReadPdos(p, "rpdo", true, &axis.pdo.rpdos);
      ReadPdos(p, "tpdo", false, &axis.pdo.tpdos);
      if (p.ok()) {
        if (std::string err = CheckPdoLayout(axis.pdo); !err.empty()) p.Error("", err);
      }
    });
    out->axes.push_back(std::move(axis));
    if (!a.ok()) return;
    std::string key;
    std::string err = CheckAxis(out->axes[i], &key);
    if (err.empty()) err = CheckAgainstEarlier(*out, i, &key);
    if (!err.empty()) a.Error(key, err);
  });
  if (r.ok() && out->axes.empty()) r.Error("axes", "at least one axis is required");
  return r.Finish();
}

absl::Status ValidateDrivesConfig(const DrivesConfig& c) {
  std::string key;
  if (std::string err = CheckTiming(c, &key); !err.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("drives.", key, ": ", err));
  }
  for (const double v : {c.heartbeat_period_s, c.heartbeat_timeout_s, c.boot_timeout_s, c.enable_timeout_s,
                         c.drive_heartbeat_period_s, c.drive_heartbeat_timeout_s}) {
    if (!(v > 0) || !std::isfinite(v))
      return absl::InvalidArgumentError("drives: every time must be positive and finite");
  }
  if (c.axes.empty()) return absl::InvalidArgumentError("drives.axes: at least one axis is required");
  for (size_t i = 0; i < c.axes.size(); ++i) {
    std::string err = CheckAxis(c.axes[i], &key);
    if (err.empty()) err = CheckAgainstEarlier(c, i, &key);
    if (!err.empty()) return absl::InvalidArgumentError(absl::StrCat("drives.axes[", i, "].", key, ": ", err));
  }
  return absl::OkStatus();
}

AxisScaling::AxisScaling(const AxisConfig& axis)
    : counts_per_rad_(static_cast<double>(axis.encoder_counts_per_rev) * axis.gear_ratio / (2 * std::numbers::pi)),
      sign_(axis.invert ? -1 : 1) {}

int32_t AxisScaling::WheelVelocityToCounts(double wheel_radps) const noexcept {
  if (!std::isfinite(wheel_radps)) return 0;
  const double counts = std::round(sign_ * wheel_radps * counts_per_rad_);
  constexpr double kMax = std::numeric_limits<int32_t>::max();
  constexpr double kMin = std::numeric_limits<int32_t>::min();
  return static_cast<int32_t>(counts > kMax ? kMax : counts < kMin ? kMin : counts);
}

double AxisScaling::CountsToWheelVelocity(int32_t counts_per_s) const noexcept {
  return sign_ * static_cast<double>(counts_per_s) / counts_per_rad_;
}

double AxisScaling::CountsToWheelAngle(int64_t counts) const noexcept {
  return sign_ * static_cast<double>(counts) / counts_per_rad_;
}

}  // namespace avs::onboard::drivers::canopen
