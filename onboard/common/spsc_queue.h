// Single-producer/single-consumer ring buffer for handing data between the
// real-time control thread and non-RT threads (STYLE.md "Hardware and real time").
//
// Capacity is fixed at construction (the only allocation). TryPush/TryPop never
// block, never allocate and take no locks: RT-safe on both ends provided T's move
// assignment is (use plain structs with fixed-size members on RT paths).
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <optional>

namespace avs::common {

template <typename T>
class SpscQueue {
 public:
  explicit SpscQueue(size_t capacity) : capacity_(capacity + 1), slots_(new T[capacity + 1]) {}

  // Producer side. False (and `value` untouched) when full.
  bool TryPush(const T& value) noexcept {
    const size_t head = head_.load(std::memory_order_relaxed);
    const size_t next = Next(head);
    if (next == tail_.load(std::memory_order_acquire)) return false;
    slots_[head] = value;
    head_.store(next, std::memory_order_release);
    return true;
  }

  // Consumer side. False when empty.
  bool TryPop(T* out) noexcept {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *out = slots_[tail];
    tail_.store(Next(tail), std::memory_order_release);
    return true;
  }

  size_t capacity() const { return capacity_ - 1; }

 private:
  size_t Next(size_t i) const noexcept { return i + 1 == capacity_ ? 0 : i + 1; }

  const size_t capacity_;
  std::unique_ptr<T[]> slots_;
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
};

}  // namespace avs::common
