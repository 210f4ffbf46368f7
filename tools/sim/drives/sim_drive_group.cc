#include "tools/sim/drives/sim_drive_group.h"

#include "onboard/common/status_macros.h"

namespace avs::sim {

namespace {
// Per drive and step: a heartbeat, up to 4 TPDOs and 4 EMCYs, the boot-up.
constexpr size_t kFramesPerDrivePerStep = 10;
}  // namespace

SimDriveGroup::SimDriveGroup(std::vector<SimDriveOptions> drives, onboard::hal::CanBusInterface* bus)
    : bus_(bus), tx_(drives.size() * kFramesPerDrivePerStep + 1) {
  drives_.reserve(drives.size());
  for (SimDriveOptions& o : drives) drives_.emplace_back(std::move(o));
}

absl::StatusOr<std::unique_ptr<SimDriveGroup>> SimDriveGroup::Create(const canopen::DrivesConfig& config,
                                                                     const SimDriveDynamics& dynamics,
                                                                     onboard::hal::CanBusInterface* bus) {
  AVS_RETURN_IF_ERROR(canopen::ValidateDrivesConfig(config));
  if (bus == nullptr) return absl::InvalidArgumentError("sim drives: no CAN bus");
  std::vector<SimDriveOptions> drives;
  for (size_t i = 0; i < config.axes.size(); ++i) drives.push_back(MakeSimDriveOptions(config, i, dynamics));
  return std::make_unique<SimDriveGroup>(std::move(drives), bus);
}

void SimDriveGroup::ReceiveFrames(std::chrono::nanoseconds now) noexcept {
  CanFrame frame;
  // Bounded per call so a flood cannot stall a simulation tick.
  for (int i = 0; i < 4096 && bus_->Receive(&frame) == onboard::hal::CanReceiveResult::kFrame; ++i) {
    ++frames_received_;
    for (SimCia402Drive& d : drives_) d.OnFrame(frame, now);
  }
}

void SimDriveGroup::Step(std::chrono::nanoseconds now, std::chrono::nanoseconds dt) noexcept {
  ReceiveFrames(now);
  tx_.Clear();
  for (SimCia402Drive& d : drives_) d.Step(now, dt, &tx_);
  for (const CanFrame& f : tx_.frames()) {
    if (bus_->Send(f) == onboard::hal::CanSendResult::kOk) {
      ++frames_sent_;
    } else {
      ++send_failures_;
    }
  }
}

}  // namespace avs::sim
