// The simulated drives of one CAN bus behind one bus endpoint: every received
// frame is shown to every drive, every drive's frames are sent on the bus.
// This is what the simulator (and the avs-sim-drives helper program) steps
// each tick, on simulated time.
//
// Invariants: the transmit buffer is sized in the constructor; ReceiveFrames()
// and Step() are noexcept, allocate nothing and read no clock. The bus must
// outlive the group; its lifecycle (Configure/Activate) is the caller's.
// Single-threaded.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "onboard/hal/can/can_bus_interface.h"
#include "tools/sim/drives/sim_cia402_drive.h"

namespace avs::sim {

class SimDriveGroup {
 public:
  SimDriveGroup(std::vector<SimDriveOptions> drives, onboard::hal::CanBusInterface* bus);

  // All axes of `config` with `dynamics` (see MakeSimDriveOptions).
  static absl::StatusOr<std::unique_ptr<SimDriveGroup>> Create(const canopen::DrivesConfig& config,
                                                               const SimDriveDynamics& dynamics,
                                                               onboard::hal::CanBusInterface* bus);

  // Drains the bus, handing every frame to every drive at time `now`.
  void ReceiveFrames(std::chrono::nanoseconds now) noexcept;
  // ReceiveFrames(now), then steps every drive by `dt` and sends their frames.
  void Step(std::chrono::nanoseconds now, std::chrono::nanoseconds dt) noexcept;

  size_t size() const noexcept { return drives_.size(); }
  SimCia402Drive& drive(size_t i) { return drives_[i]; }
  const SimCia402Drive& drive(size_t i) const { return drives_[i]; }
  uint64_t frames_received() const noexcept { return frames_received_; }
  uint64_t frames_sent() const noexcept { return frames_sent_; }
  uint64_t send_failures() const noexcept { return send_failures_; }

 private:
  std::vector<SimCia402Drive> drives_;
  onboard::hal::CanBusInterface* bus_;
  CanFrameBuffer tx_;
  uint64_t frames_received_ = 0;
  uint64_t frames_sent_ = 0;
  uint64_t send_failures_ = 0;
};

}  // namespace avs::sim
