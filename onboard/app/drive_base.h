// The robot's wheel base on its CAN drives (DESIGN.md §5 "Drives"): the control
// loop's BaseInterface over canopen::DriveSystem. The same class drives real
// CiA 402 controllers (SocketCAN) and the simulator's (in-process or UDP): the
// backend only chooses the bus.
//
// Axes: the drives config must name one axis "left" and one "right".
// Write(): a quick stop quick-stops every axis; otherwise the axes are asked
// for Operation Enabled (idempotent; refused while a fault stop is latched)
// and given their wheel velocities.
// Read(): wheel angles and velocities from the encoder TPDOs; `fault` while any
// axis has a latched fault or the system stop is latched; `fault_recovering`
// while the drive system is resetting transient communication faults by
// itself (canopen/fault_recovery.h: EMCY 0x8110/0x8120/0x8130/0x8140, e.g.
// after this process paused longer than the drives' heartbeat consumer time);
// `heartbeat_lost` when a drive's heartbeat timed out; the last EMCY code.
// Any other fault stays latched until RequestFaultReset() (a person's call).
//
// Recovery log: what the automatic recovery did or declined (each reset, e.g.
// "drives: fault reset after EMCY 0x8130 on axis left (1 of 3 this minute)",
// and each fault it leaves for a person) leaves the control thread through an
// SPSC queue. With a LogSink, a log thread started by Activate() words every
// event and hands the line to the sink; without one, PopRecoveryEvent() reads
// them (one consumer). Counts are in drives().status() (auto_fault_resets, ...).
//
// Lifecycle: Configure() configures the bus and the drive system; Activate()
// activates the bus; supervision (boot and heartbeat timeouts) starts at the
// first Read(), on the loop's clock; Read/Write are RT-safe (noexcept, no
// allocation, no lock); Deactivate() sends a final quick stop and stops the
// log thread after handing it the last events.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "onboard/common/spsc_queue.h"
#include "onboard/control/hardware_interface.h"
#include "onboard/drivers/canopen/drive_system.h"
#include "onboard/hal/can/can_bus_interface.h"

namespace avs::onboard::app {

class DriveBase : public control::BaseInterface {
 public:
  // Receives one worded recovery event per call, on DriveBase's log thread.
  using LogSink = std::function<void(const std::string& line)>;

  // `bus` must outlive this object; DriveBase runs its lifecycle.
  DriveBase(drivers::canopen::DrivesConfig config, hal::CanBusInterface* bus, LogSink log = nullptr);
  ~DriveBase() override;

  absl::Status Configure() override;
  absl::Status Activate() override;
  control::IoResult Read(double now_s, double period_s, control::WheelFeedback* out) noexcept override;
  control::IoResult Write(double now_s, double period_s, double left_radps, double right_radps,
                          bool quick_stop) noexcept override;
  void RequestFaultReset() noexcept override { drives_.RequestFaultReset(); }
  void Deactivate() override;

  // Without a LogSink: the next recovery event, oldest first (one consumer
  // thread; not RT).
  bool PopRecoveryEvent(drivers::canopen::RecoveryEvent* out) { return events_.TryPop(out); }
  // `event` as a log line, with the axis's name.
  std::string Describe(const drivers::canopen::RecoveryEvent& event) const;
  // Events lost because the queue to the log was full.
  uint64_t recovery_events_lost() const { return events_lost_.load(std::memory_order_relaxed); }

  const drivers::canopen::DriveSystem& drives() const { return drives_; }
  size_t left_axis() const { return left_; }
  size_t right_axis() const { return right_; }

 private:
  static std::chrono::nanoseconds ToNs(double s) { return std::chrono::nanoseconds(static_cast<int64_t>(s * 1e9)); }
  void LogLoop();
  void DrainToLog();
  void StopLog();

  hal::CanBusInterface* bus_;
  drivers::canopen::DriveSystem drives_;
  size_t left_ = 0, right_ = 1;
  bool active_ = false;
  bool start_pending_ = false;  // supervision starts at the first Read()
  bool start_failed_ = false;

  LogSink log_;
  common::SpscQueue<drivers::canopen::RecoveryEvent> events_{64};
  std::atomic<uint64_t> events_lost_{0};
  std::atomic<bool> logging_{false};
  std::mutex log_mu_;  // log thread wake-up only; never taken by Read/Write
  std::condition_variable log_cv_;
  std::thread log_thread_;
};

}  // namespace avs::onboard::app
