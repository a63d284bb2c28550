#include "scripts/bench/histogram_percentiles.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "runtime/loop_stats.hpp"
#include "runtime/periodic_clock.hpp"

namespace exo::bench {
namespace {

/// The loop's period in the benchmark, µs and ns (1 kHz).
constexpr uint64_t kPeriod_us = 1000;
constexpr int64_t kPeriod_ns = 1'000'000;
/// First latency that overflows the loop's histogram, ns (10 000 buckets of 1 µs).
constexpr int64_t kOverflow_ns =
    static_cast<int64_t>(LatencyHistogram::kBucketCount) * LatencyHistogram::kBucketWidth_ns;

std::unique_ptr<LatencyHistogram> histogram_of(const std::vector<int64_t>& latencies_ns) {
  auto histogram = std::make_unique<LatencyHistogram>();
  for (int64_t latency_ns : latencies_ns) histogram->record(latency_ns);
  return histogram;
}

/// Counts in the loop's shape (10 000 buckets of 1 µs), all zero.
LatencyCounts empty_counts() {
  LatencyCounts counts;
  counts.buckets.assign(LatencyHistogram::kBucketCount, 0);
  return counts;
}

TEST(PercentileUs, AgreesWithTheLoopsOwnHistogramOnTheSameLatencies) {
  struct Point {
    double percent;
    double expected_us;  ///< worked out by hand from the definition
  };
  struct Case {
    std::string name;
    std::vector<int64_t> latencies_ns;
    std::vector<Point> points;
  };
  const std::vector<Case> cases = {
      {"nothing recorded", {}, {{0, 0}, {50, 0}, {100, 0}}},
      {"one sample: never above the maximum", {40'300}, {{0, 40.3}, {50, 40.3}, {100, 40.3}}},
      {"four samples: upper bucket edges, the last one capped by the maximum",
       {1'500, 2'500, 3'500, 4'500},
       {{0, 2}, {25, 2}, {50, 3}, {75, 4}, {99, 4.5}, {100, 4.5}}},
      {"an overflowed sample gives the maximum at its rank",
       {1'000, 2'000, 12'000'000},
       {{33.3, 2}, {50, 3}, {99.9, 12'000}, {100, 12'000}}},
      {"early wake-ups count in the first bucket; the last bucket's edge is its upper one",
       {-700, 0, 999, 1'000, kOverflow_ns - 1, kOverflow_ns},
       {{50, 1}, {60, 2}, {80, 10'000}, {100, 10'000}}},
      {"percentages outside 0..100 are clamped", {1'500, 2'500}, {{-5, 2}, {150, 2.5}}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto histogram = histogram_of(c.latencies_ns);
    const LatencyCounts counts = counts_of(*histogram);
    for (const Point& point : c.points) {
      SCOPED_TRACE(point.percent);
      const double loop_us = static_cast<double>(histogram->percentile(point.percent)) / 1000.0;
      EXPECT_DOUBLE_EQ(percentile_us(counts, point.percent), loop_us);
      EXPECT_DOUBLE_EQ(percentile_us(counts, point.percent), point.expected_us);
    }
  }
}

TEST(PercentileUs, IsZeroForCountsWithNoBucketsAtAll) {
  EXPECT_EQ(percentile_us(LatencyCounts{}, 50), 0.0);
}

TEST(PercentileUs, GivesTheMaximumWhenTheRankFallsAmongTheOverflows) {
  // cyclictest's shape: fewer buckets than the loop, the maximum from its summary.
  LatencyCounts counts;
  counts.buckets = {0, 0, 0, 5, 3, 0, 0, 0};
  counts.overflow = 2;
  counts.max_us = 155;
  EXPECT_DOUBLE_EQ(percentile_us(counts, 50), 4);    // rank 5: bucket 3
  EXPECT_DOUBLE_EQ(percentile_us(counts, 80), 5);    // rank 8: bucket 4
  EXPECT_DOUBLE_EQ(percentile_us(counts, 90), 155);  // rank 9: an overflow
}

TEST(CountsOf, CopiesEveryBucketTheOverflowAndTheMaximumInMicroseconds) {
  const auto histogram = histogram_of({-700, 0, 999, 1'000, kOverflow_ns - 1, kOverflow_ns, 25'000'000});
  const LatencyCounts counts = counts_of(*histogram);
  ASSERT_EQ(counts.buckets.size(), LatencyHistogram::kBucketCount);
  EXPECT_EQ(counts.buckets[0], 3u);
  EXPECT_EQ(counts.buckets[1], 1u);
  EXPECT_EQ(counts.buckets[LatencyHistogram::kBucketCount - 1], 1u);
  EXPECT_EQ(counts.overflow, 2u);
  EXPECT_DOUBLE_EQ(counts.max_us, 25'000);
  EXPECT_EQ(counts.total(), histogram->count());
  uint64_t elsewhere = 0;
  for (size_t i = 2; i + 1 < counts.buckets.size(); ++i) elsewhere += counts.buckets[i];
  EXPECT_EQ(elsewhere, 0u);
}

TEST(CountsOf, OfAnEmptyHistogramIsAllZeros) {
  const auto histogram = histogram_of({});
  const LatencyCounts counts = counts_of(*histogram);
  EXPECT_EQ(counts.buckets.size(), LatencyHistogram::kBucketCount);
  EXPECT_EQ(counts.total(), 0u);
  EXPECT_EQ(counts.max_us, 0.0);
}

TEST(LatencyCountsTotal, IncludesTheOverflow) {
  LatencyCounts counts;
  counts.buckets = {1, 2, 3};
  counts.overflow = 4;
  EXPECT_EQ(counts.total(), 10u);
}

TEST(LateWakeups, CountsWakeUpsAWholePeriodLateOrMoreAndTheOverflows) {
  struct Case {
    std::string name;
    std::vector<int64_t> latencies_ns;
    uint64_t late;
  };
  const std::vector<Case> cases = {
      {"none", {}, 0},
      {"one µs less than a period is not late", {999'000}, 0},
      {"just under a period is not late", {999'999}, 0},
      {"exactly one period late counts", {kPeriod_ns}, 1},
      {"several periods late counts once", {2'500'000}, 1},
      {"an overflowed wake-up counts", {kOverflow_ns + 5'000'000}, 1},
      {"mixed", {20'000, 999'999, kPeriod_ns, 2'500'000, kOverflow_ns - 1, 11'000'000, 30'000'000}, 5},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(late_wakeups(counts_of(*histogram_of(c.latencies_ns)), kPeriod_us), c.late);
  }
}

TEST(LateWakeups, WithAPeriodBeyondTheBucketsCountsOnlyTheOverflows) {
  LatencyCounts counts;
  counts.buckets = {1, 1, 1, 1};
  counts.overflow = 3;
  EXPECT_EQ(late_wakeups(counts, 10), 3u);
  EXPECT_EQ(late_wakeups(counts, 2), 5u);
}

TEST(SkippedPeriodsBelowOverflow, SumsTheWholePeriodsEachWakeUpMissedWithoutTheOverflows) {
  LatencyCounts counts = empty_counts();
  counts.buckets[999] = 4;   // less than a period: nothing skipped
  counts.buckets[1000] = 3;  // one period each
  counts.buckets[1999] = 1;  // still one
  counts.buckets[2000] = 2;  // two each
  counts.buckets[9999] = 1;  // nine
  counts.overflow = 5;       // not counted
  struct Case {
    uint64_t period_us;
    uint64_t skipped;
  };
  const Case cases[] = {
      {1000, 3 + 1 + 2 * 2 + 9},
      {500, 4 * 1 + 3 * 2 + 1 * 3 + 2 * 4 + 19},
      {20'000, 0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.period_us);
    EXPECT_EQ(skipped_periods_below_overflow(counts, c.period_us), c.skipped);
  }
}

/// Each sleep ends at its deadline plus the next scripted lateness (then 0).
class ScriptedLateness final : public TimeSource {
 public:
  explicit ScriptedLateness(std::vector<int64_t> late_ns) : late_ns_(std::move(late_ns)) {}
  int64_t now_ns() noexcept override { return now_ns_; }
  void sleep_until_ns(int64_t deadline_ns) noexcept override {
    const int64_t late_ns = next_ < late_ns_.size() ? late_ns_[next_++] : 0;
    now_ns_ = (deadline_ns > now_ns_ ? deadline_ns : now_ns_) + late_ns;
  }

 private:
  std::vector<int64_t> late_ns_;
  size_t next_ = 0;
  int64_t now_ns_ = 1'000'000'000;
};

TEST(SkippedPeriodsBelowOverflow, MatchesTheLoopClocksOverrunsExceptTheOverflowedWakeUps) {
  // The loop's own clock (skip policy), woken late by these amounts, ns; the last one
  // overflows the histogram and skips 15 periods.
  const std::vector<int64_t> late_ns = {20'000, 999'999, kPeriod_ns, 2'500'000, 15'000'000, 40'000};
  ScriptedLateness time(late_ns);
  RealTimeClock clock(kPeriod_ns, time, OverrunPolicy::kSkip);
  clock.start();
  for (size_t i = 0; i < late_ns.size(); ++i) {
    uint64_t tick = 0;
    ASSERT_TRUE(clock.wait_next(&tick));
    clock.tick_done(tick);
  }
  const LatencyCounts counts = counts_of(clock.latency());
  EXPECT_EQ(counts.total(), late_ns.size());
  EXPECT_EQ(clock.overruns(), 1u + 2u + 15u);
  EXPECT_EQ(skipped_periods_below_overflow(counts, kPeriod_us), 1u + 2u);
  EXPECT_EQ(late_wakeups(counts, kPeriod_us), 3u);
  EXPECT_DOUBLE_EQ(counts.max_us, 15'000);
}

}  // namespace
}  // namespace exo::bench
