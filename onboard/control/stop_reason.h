// Words for the control loop's StopReason (control_types.h): why a command
// ended BLOCKED, ABORTED_SAFETY, TIMED_OUT or FAILED, with the figures that
// decided it, e.g. "laser stale: last scan 0.62 s ago (limit 0.5 s)" or
// "link lost: server silent 2.1 s wall (abort after 2.0 s)". The text goes into
// CommandResult.message and the robot's log.
//
// NOT RT-safe (these allocate): call them where the CommandDone is turned into
// the protocol's CommandResult (the link thread), never from ControlLoop::Step.
#pragma once

#include <string>

#include "onboard/control/control_types.h"

namespace avs::onboard::control {

// A short stable name for logs and counters: "laser_stale", "link_lost", ...;
// "none" for kNone.
const char* StopCauseName(StopCause cause);

// One line saying which check fired and its figures, then what else held in
// the same cycle ("; also: ..."). Empty for kNone.
std::string DescribeStop(const StopReason& reason);

}  // namespace avs::onboard::control
