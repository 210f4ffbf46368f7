// A scripted CanBusInterface for unit tests of protocol code: frames queued with
// Inject() are returned by Receive() in order; frames passed to Send() are
// recorded in sent(). The state and send result can be forced.
//
// Invariant: Send()/Receive() do not allocate as long as fewer than
// `capacity` frames are injected or sent between Clear*() calls (storage is
// reserved by the constructor), so RT no-allocation tests can use it.
// Single-threaded.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "onboard/hal/can/can_bus_interface.h"

namespace avs::onboard::hal {

class FakeCanBus final : public CanBusInterface {
 public:
  explicit FakeCanBus(size_t capacity = 4096, std::string name = "fake") : name_(std::move(name)) {
    rx_.reserve(capacity);
    sent_.reserve(capacity);
  }

  absl::Status Configure() override {
    configured_ = true;
    return absl::OkStatus();
  }
  absl::Status Activate() override {
    active_ = configured_;
    return configured_ ? absl::OkStatus() : absl::FailedPreconditionError("fake: Activate() before Configure()");
  }
  absl::Status Deactivate() override {
    active_ = false;
    return absl::OkStatus();
  }

  CanSendResult Send(const CanFrame& frame) noexcept override {
    if (!active_) return CanSendResult::kNotActive;
    if (!frame.IsValid()) return CanSendResult::kInvalidFrame;
    if (send_result_ != CanSendResult::kOk) {
      ++counters_.tx_dropped;
      return send_result_;
    }
    if (sent_.size() == sent_.capacity()) {
      ++counters_.tx_dropped;
      return CanSendResult::kQueueFull;
    }
    sent_.push_back(frame);
    ++counters_.tx_frames;
    return CanSendResult::kOk;
  }

  CanReceiveResult Receive(CanFrame* frame) noexcept override {
    if (!active_) return CanReceiveResult::kNotActive;
    if (rx_next_ == rx_.size()) return CanReceiveResult::kEmpty;
    *frame = rx_[rx_next_++];
    ++counters_.rx_frames;
    if (rx_next_ == rx_.size()) rx_.clear(), rx_next_ = 0;
    return CanReceiveResult::kFrame;
  }

  CanBusState state() const noexcept override { return active_ ? state_ : CanBusState::kStopped; }
  CanBusCounters counters() const noexcept override { return counters_; }
  const std::string& name() const noexcept override { return name_; }

  // Test controls.
  void Inject(const CanFrame& frame) { rx_.push_back(frame); }
  const std::vector<CanFrame>& sent() const { return sent_; }
  void ClearSent() { sent_.clear(); }
  void set_state(CanBusState state) { state_ = state; }
  void set_send_result(CanSendResult result) { send_result_ = result; }
  size_t pending_rx() const { return rx_.size() - rx_next_; }

 private:
  std::string name_;
  bool configured_ = false;
  bool active_ = false;
  CanBusState state_ = CanBusState::kErrorActive;
  CanSendResult send_result_ = CanSendResult::kOk;
  std::vector<CanFrame> rx_;
  size_t rx_next_ = 0;
  std::vector<CanFrame> sent_;
  CanBusCounters counters_;
};

}  // namespace avs::onboard::hal
