// CanBusCounters kept as relaxed atomics so the RT thread can count while a
// telemetry thread reads. Shared by the transports of this folder.
//
// Invariant: only increments after construction; Snapshot() may be torn across
// fields (each field is exact on its own).
#pragma once

#include <atomic>
#include <cstdint>

#include "onboard/hal/can/can_bus_interface.h"

namespace avs::onboard::hal {

class AtomicCanCounters {
 public:
  void AddTx() noexcept { Inc(tx_frames_); }
  void AddRx() noexcept { Inc(rx_frames_); }
  void AddTxDropped() noexcept { Inc(tx_dropped_); }
  void AddRxDropped(uint64_t n = 1) noexcept { rx_dropped_.fetch_add(n, std::memory_order_relaxed); }
  void AddError() noexcept { Inc(errors_); }
  void AddBusOff() noexcept { Inc(bus_off_events_); }
  void AddRestart() noexcept { Inc(restarts_); }

  CanBusCounters Snapshot() const noexcept {
    CanBusCounters c;
    c.tx_frames = tx_frames_.load(std::memory_order_relaxed);
    c.rx_frames = rx_frames_.load(std::memory_order_relaxed);
    c.tx_dropped = tx_dropped_.load(std::memory_order_relaxed);
    c.rx_dropped = rx_dropped_.load(std::memory_order_relaxed);
    c.errors = errors_.load(std::memory_order_relaxed);
    c.bus_off_events = bus_off_events_.load(std::memory_order_relaxed);
    c.restarts = restarts_.load(std::memory_order_relaxed);
    return c;
  }

 private:
  static void Inc(std::atomic<uint64_t>& c) noexcept { c.fetch_add(1, std::memory_order_relaxed); }
  std::atomic<uint64_t> tx_frames_{0}, rx_frames_{0}, tx_dropped_{0}, rx_dropped_{0}, errors_{0}, bus_off_events_{0},
      restarts_{0};
};

}  // namespace avs::onboard::hal
