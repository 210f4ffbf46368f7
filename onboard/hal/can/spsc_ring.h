// Bounded lock-free single-producer/single-consumer ring (STYLE.md: RT <-> non-RT
// through SPSC queues, never a mutex shared across priorities).
//
// Invariants: capacity is fixed at construction (the only allocation) and
// rounded up to a power of two; TryPush() fails instead of overwriting when
// full; exactly one thread pushes and exactly one thread pops at a time. Push
// and pop are wait-free, noexcept and never allocate.
#pragma once

#include <atomic>
#include <bit>
#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>

namespace avs::onboard::hal {

template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds plain values");

 public:
  explicit SpscRing(size_t min_capacity)
      : capacity_(std::bit_ceil(min_capacity < 1 ? size_t{1} : min_capacity)),
        mask_(capacity_ - 1),
        slots_(std::make_unique<T[]>(capacity_)) {}

  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer side. False when full.
  bool TryPush(const T& value) noexcept {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_cache_ == capacity_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail - head_cache_ == capacity_) return false;
    }
    slots_[tail & mask_] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer side: the oldest element, or nullptr when empty. Valid until Pop().
  const T* Peek() noexcept {
    const size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return nullptr;
    }
    return &slots_[head & mask_];
  }
  // Consumer side: drops the element returned by Peek(). Requires !empty.
  void Pop() noexcept { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  bool TryPop(T* out) noexcept {
    const T* v = Peek();
    if (v == nullptr) return false;
    *out = *v;
    Pop();
    return true;
  }

  size_t capacity() const noexcept { return capacity_; }
  // Approximate when called concurrently with push/pop.
  size_t size() const noexcept { return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire); }

 private:
  static constexpr size_t kLine = 64;  // keep producer and consumer indices on separate cache lines
  const size_t capacity_;
  const size_t mask_;
  std::unique_ptr<T[]> slots_;
  alignas(kLine) std::atomic<size_t> head_{0};  // consumer index
  size_t tail_cache_ = 0;                       // consumer's view of tail_
  alignas(kLine) std::atomic<size_t> tail_{0};  // producer index
  size_t head_cache_ = 0;                       // producer's view of head_
};

}  // namespace avs::onboard::hal
