// Wake-up latency of a periodic real-time thread: how late each cycle started
// against its absolute deadline (DESIGN.md §9 "control loop jitter at 100 Hz,
// p99 ≤ 1 ms"). A fixed histogram of 10 µs bins up to 20 ms plus an overflow
// bin; Record() is lock-free, allocation-free and wait-free (one writer, the
// loop thread); Snapshot() may run on any thread and is consistent per bin.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>

namespace avs::onboard::control {

class LatencyHistogram {
 public:
  static constexpr int64_t kBinNs = 10'000;
  static constexpr int kBins = 2000;  // 20 ms; later wake-ups land in the overflow bin

  void Record(int64_t latency_ns) noexcept {
    if (latency_ns < 0) latency_ns = 0;
    const int64_t bin = latency_ns / kBinNs;
    bins_[bin < kBins ? bin : kBins].fetch_add(1, std::memory_order_relaxed);
    int64_t max = max_ns_.load(std::memory_order_relaxed);
    while (latency_ns > max && !max_ns_.compare_exchange_weak(max, latency_ns, std::memory_order_relaxed)) {
    }
  }

  struct Summary {
    uint64_t samples = 0;
    double p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0;
  };

  // Percentiles are bin upper edges (resolution 10 µs); max is exact.
  Summary Summarize() const noexcept {
    std::array<uint64_t, kBins + 1> counts{};
    Summary s;
    for (int i = 0; i <= kBins; ++i) {
      counts[i] = bins_[i].load(std::memory_order_relaxed);
      s.samples += counts[i];
    }
    s.max_us = static_cast<double>(max_ns_.load(std::memory_order_relaxed)) / 1e3;
    if (s.samples == 0) return s;
    auto percentile = [&](double q) {
      // Nearest rank: the smallest value with at least q·n samples at or below it.
      const uint64_t rank = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(q * static_cast<double>(s.samples))));
      uint64_t seen = 0;
      for (int i = 0; i <= kBins; ++i) {
        seen += counts[i];
        if (seen >= rank) return i == kBins ? s.max_us : static_cast<double>((i + 1) * kBinNs) / 1e3;
      }
      return s.max_us;
    };
    s.p50_us = percentile(0.50);
    s.p99_us = percentile(0.99);
    s.p999_us = percentile(0.999);
    return s;
  }

 private:
  std::array<std::atomic<uint64_t>, kBins + 1> bins_{};
  std::atomic<int64_t> max_ns_{0};
};

}  // namespace avs::onboard::control
