#pragma once
/// \file
/// Loop statistics: a fixed-bucket latency histogram and the loop's counters.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace exo {

/// Histogram of latencies in 1 µs buckets up to 10 ms, plus one overflow bucket.
///
/// One thread records (the loop); any thread may read at the same time. Every
/// counter is an atomic written only by the recording thread, so reading is race
/// free, but a reader may see a sample in one counter and not yet in another.
/// The buckets are a plain array inside the object: nothing is allocated.
struct LatencyHistogram {
  /// Width of one bucket, ns.
  static constexpr int64_t kBucketWidth_ns = 1000;
  /// Number of regular buckets; bucket i holds [i, i + 1) × kBucketWidth_ns, and
  /// latencies of kBucketCount × kBucketWidth_ns or more go to the overflow bucket.
  static constexpr size_t kBucketCount = 10000;

  /// Adds one latency, ns (negative values count in the first bucket). Recording
  /// thread only. Real-time safe.
  void record(int64_t latency_ns) noexcept {
    const size_t bucket =
        latency_ns <= 0 ? 0
                        : static_cast<size_t>(std::min<int64_t>(
                              latency_ns / kBucketWidth_ns, static_cast<int64_t>(kBucketCount)));
    increment(&buckets_[bucket]);
    sum_ns_.store(sum_ns_.load(std::memory_order_relaxed) + latency_ns, std::memory_order_relaxed);
    if (latency_ns > max_ns_.load(std::memory_order_relaxed)) {
      max_ns_.store(latency_ns, std::memory_order_relaxed);
    }
    if (latency_ns < min_ns_.load(std::memory_order_relaxed)) {
      min_ns_.store(latency_ns, std::memory_order_relaxed);
    }
    // Last, with release: a reader that sees this count sees this sample's extremes.
    count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

  /// Latencies recorded. Any thread. Real-time safe.
  uint64_t count() const noexcept { return count_.load(std::memory_order_acquire); }

  /// Largest latency recorded, ns (0 when none). Any thread. Real-time safe.
  int64_t max_ns() const noexcept { return count() == 0 ? 0 : max_ns_.load(std::memory_order_relaxed); }

  /// Smallest latency recorded, ns (0 when none). Any thread. Real-time safe.
  int64_t min_ns() const noexcept { return count() == 0 ? 0 : min_ns_.load(std::memory_order_relaxed); }

  /// Latencies counted in bucket `i` (0..kBucketCount; kBucketCount is the overflow
  /// bucket), e.g. for comparing with another tool's histogram. Any thread.
  uint64_t bucket(size_t i) const noexcept {
    return i <= kBucketCount ? buckets_[i].load(std::memory_order_relaxed) : 0;
  }

  /// Mean latency, ns (0 when none). Any thread. Real-time safe.
  double mean_ns() const noexcept {
    const uint64_t n = count();
    return n == 0 ? 0.0
                  : static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) /
                        static_cast<double>(n);
  }

  /// The latency at `percent` (0..100, e.g. 99.9), ns: the upper edge of the bucket
  /// holding the sample of that rank, never above max_ns(); max_ns() if that sample
  /// overflowed; 0 when nothing was recorded. Any thread. Not for the loop: it scans
  /// every bucket.
  int64_t percentile(double percent) const noexcept {
    uint64_t total = 0;
    for (const auto& bucket : buckets_) {
      total += bucket.load(std::memory_order_relaxed);
    }
    if (total == 0) {
      return 0;
    }
    const double share = std::clamp(percent, 0.0, 100.0) * static_cast<double>(total) / 100.0;
    const uint64_t rank = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(share)));
    uint64_t seen = 0;
    for (size_t i = 0; i < kBucketCount; ++i) {
      seen += buckets_[i].load(std::memory_order_relaxed);
      if (seen >= rank) {
        return std::min(static_cast<int64_t>(i + 1) * kBucketWidth_ns, max_ns());
      }
    }
    return max_ns();
  }

 private:
  // Single writer: a load and a store, no read-modify-write needed.
  static void increment(std::atomic<uint64_t>* counter) noexcept {
    counter->store(counter->load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  std::array<std::atomic<uint64_t>, kBucketCount + 1> buckets_{};
  std::atomic<uint64_t> count_{0};
  std::atomic<int64_t> sum_ns_{0};
  std::atomic<int64_t> max_ns_{std::numeric_limits<int64_t>::min()};
  std::atomic<int64_t> min_ns_{std::numeric_limits<int64_t>::max()};
};

/// Histogram of small whole numbers of ticks (a command's queued-to-applied delay):
/// one bucket per tick count up to kBucketCount - 1, plus an overflow bucket. Same
/// threading as LatencyHistogram: one recording thread, readers anywhere; nothing is
/// allocated.
struct TickHistogram {
  /// Regular buckets: bucket i counts delays of exactly i ticks; kBucketCount ticks or
  /// more go to the overflow bucket.
  static constexpr size_t kBucketCount = 64;

  /// Adds one delay, ticks. Recording thread only. Real-time safe.
  void record(uint64_t ticks) noexcept {
    const size_t bucket = static_cast<size_t>(std::min<uint64_t>(ticks, kBucketCount));
    buckets_[bucket].store(buckets_[bucket].load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    if (ticks > max_.load(std::memory_order_relaxed)) max_.store(ticks, std::memory_order_relaxed);
    count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

  /// Delays recorded. Any thread.
  uint64_t count() const noexcept { return count_.load(std::memory_order_acquire); }
  /// Longest delay recorded, ticks (0 when none). Any thread.
  uint64_t max() const noexcept { return max_.load(std::memory_order_relaxed); }

  /// The delay at `percent` (0..100), ticks: the smallest delay that at least that
  /// share of the recorded ones do not exceed; max() for a rank in the overflow
  /// bucket; 0 when nothing was recorded. Any thread; scans the buckets.
  uint64_t percentile(double percent) const noexcept {
    uint64_t total = 0;
    for (const auto& bucket : buckets_) total += bucket.load(std::memory_order_relaxed);
    if (total == 0) return 0;
    const double share = std::clamp(percent, 0.0, 100.0) * static_cast<double>(total) / 100.0;
    const uint64_t rank = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(share)));
    uint64_t seen = 0;
    for (size_t i = 0; i < kBucketCount; ++i) {
      seen += buckets_[i].load(std::memory_order_relaxed);
      if (seen >= rank) return i;
    }
    return max();
  }

 private:
  std::array<std::atomic<uint64_t>, kBucketCount + 1> buckets_{};
  std::atomic<uint64_t> count_{0};
  std::atomic<uint64_t> max_{0};
};

/// The loop's counters, as published to the console (trivially copyable).
struct LoopStats {
  uint64_t ticks = 0;             ///< ticks finished or skipped (LoopClock::completed())
  uint64_t overruns = 0;          ///< of those, periods skipped because the loop was late
  uint64_t longest_overrun = 0;   ///< most periods skipped at once
  uint64_t late_commands = 0;     ///< commands applied after the tick they were queued for
};

}  // namespace exo
