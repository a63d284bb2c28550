#pragma once
/// \file
/// Wake-up latency histograms in 1 µs buckets, from the control loop
/// (LatencyHistogram) or from cyclictest (its -h output), and the figures both are
/// judged by, computed by the same functions for both.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "runtime/loop_stats.hpp"

namespace exo::bench {

/// Bucket i counts the wake-ups late by [i, i + 1) µs; later ones are in `overflow`.
struct LatencyCounts {
  std::vector<uint64_t> buckets;  ///< 1 µs wide, from 0
  uint64_t overflow = 0;          ///< wake-ups beyond the last bucket
  double max_us = 0;              ///< the latest wake-up, µs

  uint64_t total() const {
    uint64_t sum = overflow;
    for (uint64_t count : buckets) sum += count;
    return sum;
  }
};

/// The loop's histogram as read now (1 µs buckets, LatencyHistogram::kBucketCount of them).
inline LatencyCounts counts_of(const LatencyHistogram& histogram) {
  LatencyCounts counts;
  counts.buckets.resize(LatencyHistogram::kBucketCount);
  for (size_t i = 0; i < counts.buckets.size(); ++i) counts.buckets[i] = histogram.bucket(i);
  counts.overflow = histogram.bucket(LatencyHistogram::kBucketCount);
  counts.max_us = static_cast<double>(histogram.max_ns()) / 1000.0;
  return counts;
}

/// The latency at `percent` (0..100), µs, as LatencyHistogram::percentile() defines
/// it: the upper edge of the bucket holding the sample of rank ceil(percent × total /
/// 100) (at least 1), never above max_us; max_us when that sample overflowed; 0 when
/// nothing was counted.
inline double percentile_us(const LatencyCounts& counts, double percent) {
  const uint64_t total = counts.total();
  if (total == 0) return 0;
  const double share = std::clamp(percent, 0.0, 100.0) * static_cast<double>(total) / 100.0;
  const uint64_t rank = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(share)));
  uint64_t seen = 0;
  for (size_t i = 0; i < counts.buckets.size(); ++i) {
    seen += counts.buckets[i];
    if (seen >= rank) return std::min(static_cast<double>(i + 1), counts.max_us);
  }
  return counts.max_us;
}

/// Wake-ups `period_us` (> 0) or more late (a whole period: the policy skips the
/// periods missed), overflowed ones included.
inline uint64_t late_wakeups(const LatencyCounts& counts, uint64_t period_us) {
  uint64_t late = counts.overflow;
  for (size_t i = period_us; i < counts.buckets.size(); ++i) late += counts.buckets[i];
  return late;
}

/// Periods the counted wake-ups skipped, floor(latency / period) each, without the
/// overflowed ones (each of which skipped at least buckets.size() / period_us); 0 for
/// a period of 0.
inline uint64_t skipped_periods_below_overflow(const LatencyCounts& counts, uint64_t period_us) {
  uint64_t skipped = 0;
  if (period_us == 0) return 0;
  for (size_t i = period_us; i < counts.buckets.size(); ++i) skipped += counts.buckets[i] * (i / period_us);
  return skipped;
}

}  // namespace exo::bench
