// A fixed-capacity list of CAN frames, used where protocol code produces frames
// in the control loop and a transport sends them afterwards (STYLE.md "Hardware
// and real time": buffers sized in Configure(), no push_back in the loop).
//
// Invariants: storage is allocated once by the constructor; Push() never
// allocates and fails (counting an overflow) when the buffer is full. Not
// thread-safe: one owner.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "onboard/hal/can/can_frame.h"

namespace avs::onboard::hal {

class CanFrameBuffer {
 public:
  explicit CanFrameBuffer(size_t capacity) : frames_(std::make_unique<CanFrame[]>(capacity)), capacity_(capacity) {}

  // Appends `frame`; false (and overflows() grows) when full. RT-safe.
  bool Push(const CanFrame& frame) noexcept {
    if (size_ == capacity_) {
      ++overflows_;
      return false;
    }
    frames_[size_++] = frame;
    return true;
  }
  void Clear() noexcept { size_ = 0; }

  std::span<const CanFrame> frames() const noexcept { return {frames_.get(), size_}; }
  size_t size() const noexcept { return size_; }
  size_t capacity() const noexcept { return capacity_; }
  bool empty() const noexcept { return size_ == 0; }
  // Frames refused by Push() since construction.
  uint64_t overflows() const noexcept { return overflows_; }

 private:
  std::unique_ptr<CanFrame[]> frames_;
  size_t capacity_;
  size_t size_ = 0;
  uint64_t overflows_ = 0;
};

}  // namespace avs::onboard::hal
