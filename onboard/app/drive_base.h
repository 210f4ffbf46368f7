// The robot's wheel base on its CAN drives (DESIGN.md §5 "Drives"): the control
// loop's BaseInterface over canopen::DriveSystem. The same class drives real
// CiA 402 controllers (SocketCAN) and the simulator's (in-process or UDP): the
// backend only chooses the bus.
//
// Axes: the drives config must name one axis "left" and one "right".
// Write(): a quick stop quick-stops every axis; otherwise the axes are asked
// for Operation Enabled (idempotent; refused while a fault stop is latched,
// which only RequestFaultReset() clears) and given their wheel velocities.
// Read(): wheel angles and velocities from the encoder TPDOs; `fault` while any
// axis has a latched fault or the system stop is latched; `heartbeat_lost`
// when a drive's heartbeat timed out; the last EMCY error code.
//
// Lifecycle: Configure() configures the bus and the drive system; Activate()
// activates the bus; supervision (boot and heartbeat timeouts) starts at the
// first Read(), on the loop's clock; Read/Write are RT-safe (noexcept, no
// allocation); Deactivate() sends a final quick stop.
#pragma once

#include <chrono>
#include <cstddef>

#include "onboard/control/hardware_interface.h"
#include "onboard/drivers/canopen/drive_system.h"
#include "onboard/hal/can/can_bus_interface.h"

namespace avs::onboard::app {

class DriveBase : public control::BaseInterface {
 public:
  // `bus` must outlive this object; DriveBase runs its lifecycle.
  DriveBase(drivers::canopen::DrivesConfig config, hal::CanBusInterface* bus);

  absl::Status Configure() override;
  absl::Status Activate() override;
  control::IoResult Read(double now_s, double period_s, control::WheelFeedback* out) noexcept override;
  control::IoResult Write(double now_s, double period_s, double left_radps, double right_radps,
                          bool quick_stop) noexcept override;
  void RequestFaultReset() noexcept override { drives_.RequestFaultReset(); }
  void Deactivate() override;

  const drivers::canopen::DriveSystem& drives() const { return drives_; }
  size_t left_axis() const { return left_; }
  size_t right_axis() const { return right_; }

 private:
  static std::chrono::nanoseconds ToNs(double s) {
    return std::chrono::nanoseconds(static_cast<int64_t>(s * 1e9));
  }

  hal::CanBusInterface* bus_;
  drivers::canopen::DriveSystem drives_;
  size_t left_ = 0, right_ = 1;
  bool active_ = false;
  bool start_pending_ = false;  // supervision starts at the first Read()
  bool start_failed_ = false;
};

}  // namespace avs::onboard::app
