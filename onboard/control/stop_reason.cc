#include "onboard/control/stop_reason.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace avs::onboard::control {
namespace {

// Seconds and metres with two decimals, a trailing zero dropped ("0.62", "0.5", "2.0").
std::string Num(double v) {
  std::string s = absl::StrFormat("%.2f", v);
  if (s.size() >= 2 && s.back() == '0' && s[s.size() - 2] != '.') s.pop_back();
  return s;
}

// " (X s wall at time scale S)" when loop time runs faster or slower than the wall.
std::string WallAside(double loop_s, double time_scale) {
  if (!(time_scale > 0) || std::abs(time_scale - 1.0) < 1e-9) return "";
  return absl::StrCat("; ", Num(loop_s / time_scale), " s wall at time scale ", Num(time_scale));
}

// The EMCY error codes our drives send (CiA 301 §7.2.7.1, CiA 402; the same as
// onboard/drivers/canopen/canopen_protocol.h), named; others by number only.
const char* EmcyName(uint32_t code) {
  switch (code) {
    case 0x1000: return "generic error";
    case 0x2310: return "continuous over-current";
    case 0x3210: return "DC link over-voltage";
    case 0x3220: return "DC link under-voltage";
    case 0x4310: return "drive over-temperature";
    case 0x8100: return "communication error";
    case 0x8130: return "heartbeat or life guard error: the drive lost the master's heartbeat";
    case 0x8611: return "following error";
    default: return nullptr;
  }
}

std::string Emcy(uint32_t code) {
  const char* name = EmcyName(code);
  return name != nullptr ? absl::StrFormat("EMCY 0x%04X (%s)", code, name) : absl::StrFormat("EMCY 0x%04X", code);
}

std::string Scan(const StopReason& r) {
  return r.scan_age_s < 0 ? std::string("no scan yet") : absl::StrCat("last scan ", Num(r.scan_age_s), " s ago");
}

std::string Main(const StopReason& r) {
  switch (r.cause) {
    case StopCause::kNone: return "";
    case StopCause::kLinkLost:
      return absl::StrCat("link lost: server silent ", Num(r.value), " s wall (abort after ", Num(r.limit), " s)");
    case StopCause::kLaserStale:
      return absl::StrCat("laser stale: last scan ", Num(r.value), " s ago (limit ", Num(r.limit), " s",
                          WallAside(r.value, r.time_scale), ")");
    case StopCause::kLaserNoScan:
      return absl::StrCat("laser: no scan in the ", Num(r.value), " s since start (startup grace ", Num(r.limit), " s",
                          WallAside(r.value, r.time_scale), ")");
    case StopCause::kDriveHeartbeatLost:
      return absl::StrCat("drive heartbeat lost (an axis silent beyond drives.heartbeat_timeout_s)",
                          r.code != 0 ? absl::StrCat(", last ", Emcy(r.code)) : std::string());
    case StopCause::kDriveFault:
      return r.code != 0 ? absl::StrCat("drive fault: ", Emcy(r.code)) : "drive fault (no EMCY code reported)";
    case StopCause::kBaseIoError: return "base IO error: reading the drives failed (bus error)";
    case StopCause::kBlocked: {
      std::string s = absl::StrCat("blocked ", Num(r.value), " s (limit ", Num(r.limit), " s): ");
      if (!r.obstacle_found) return s + "no laser return on the path's arc (held by the turn-rate limit)";
      const double range = std::hypot(r.obstacle_x_m, r.obstacle_y_m);
      const double bearing_deg = std::atan2(r.obstacle_y_m, r.obstacle_x_m) * 180.0 / M_PI;
      return s + absl::StrFormat(
                     "laser return %s m from the robot's centre at %+.0f deg (radius + margin %s m), "
                     "%s m free along the path",
                     Num(range), bearing_deg, Num(r.keep_m), Num(r.free_path_m));
    }
    case StopCause::kViewNotSettled:
      return absl::StrCat("view not captured ", Num(r.value), " s after arrival (limit ", Num(r.limit),
                          " s): base still: ", (r.code & kViewBaseStill) != 0 ? "yes" : "no",
                          ", pan-tilt in position: ", (r.code & kViewPanTiltReady) != 0 ? "yes" : "no");
    case StopCause::kViewNoAnswer:
      return absl::StrCat("view captured, no answer from the perception ", Num(r.value), " s after arrival (limit ",
                          Num(r.limit), " s)");
    case StopCause::kViewNoCamera: return "no camera to capture the view";
    case StopCause::kViewCaptureFailed: return "the perception could not capture or process the view";
  }
  return "unknown stop cause";
}

}  // namespace

const char* StopCauseName(StopCause cause) {
  switch (cause) {
    case StopCause::kNone: return "none";
    case StopCause::kLinkLost: return "link_lost";
    case StopCause::kLaserStale: return "laser_stale";
    case StopCause::kLaserNoScan: return "laser_no_scan";
    case StopCause::kDriveHeartbeatLost: return "drive_heartbeat_lost";
    case StopCause::kDriveFault: return "drive_fault";
    case StopCause::kBaseIoError: return "base_io_error";
    case StopCause::kBlocked: return "blocked";
    case StopCause::kViewNotSettled: return "view_not_settled";
    case StopCause::kViewNoAnswer: return "view_no_answer";
    case StopCause::kViewNoCamera: return "view_no_camera";
    case StopCause::kViewCaptureFailed: return "view_capture_failed";
  }
  return "unknown";
}

std::string DescribeStop(const StopReason& r) {
  std::string text = Main(r);
  if (text.empty()) return text;
  std::vector<std::string> also;
  if ((r.also & kStopFlagLinkLost) != 0) {
    also.push_back(absl::StrCat("link lost (silent ", Num(r.link_silent_wall_s), " s wall)"));
  } else if ((r.also & kStopFlagLinkSilent) != 0) {
    also.push_back(absl::StrCat("link silent ", Num(r.link_silent_wall_s), " s wall"));
  }
  if ((r.also & kStopFlagLaserStale) != 0) also.push_back(absl::StrCat("laser stale (", Scan(r), ")"));
  if ((r.also & kStopFlagHeartbeatLost) != 0) also.push_back("drive heartbeat lost");
  if ((r.also & kStopFlagDriveFault) != 0) {
    // (A heartbeat cause already named the code.)
    also.push_back(r.code != 0 && r.cause != StopCause::kDriveHeartbeatLost
                       ? absl::StrCat("drive fault (", Emcy(r.code), ")")
                       : std::string("drive fault"));
  }
  if ((r.also & kStopFlagBaseIoError) != 0) also.push_back("base IO error");
  if (!also.empty()) absl::StrAppend(&text, "; also: ", absl::StrJoin(also, ", "));
  return text;
}

}  // namespace avs::onboard::control
