#include "runtime/loop_stats.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <type_traits>

namespace exo {
namespace {

TEST(LatencyHistogram, EmptyHistogramReportsZeros) {
  const auto histogram = std::make_unique<LatencyHistogram>();
  EXPECT_EQ(histogram->count(), 0u);
  EXPECT_EQ(histogram->max_ns(), 0);
  EXPECT_EQ(histogram->min_ns(), 0);
  EXPECT_EQ(histogram->mean_ns(), 0.0);
  EXPECT_EQ(histogram->percentile(50), 0);
}

TEST(LatencyHistogram, PercentilesGiveTheUpperEdgeOfTheBucketOfThatRank) {
  auto histogram = std::make_unique<LatencyHistogram>();
  // 100 samples: 1.5 µs, 2.5 µs, ..., 100.5 µs.
  for (int64_t i = 1; i <= 100; ++i) {
    histogram->record(i * 1000 + 500);
  }
  struct Case {
    double percent;
    int64_t expected_ns;
  };
  const Case cases[] = {{0, 2000}, {1, 2000}, {50, 51'000}, {99, 100'000}, {99.9, 100'500},
                        {100, 100'500}, {150, 100'500}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.percent);
    EXPECT_EQ(histogram->percentile(c.percent), c.expected_ns);
  }
  EXPECT_EQ(histogram->count(), 100u);
  EXPECT_EQ(histogram->min_ns(), 1500);
  EXPECT_EQ(histogram->max_ns(), 100'500);
  EXPECT_DOUBLE_EQ(histogram->mean_ns(), 51'000.0);
}

TEST(LatencyHistogram, LatenciesBeyondTheLastBucketOverflowAndReportTheMaximum) {
  auto histogram = std::make_unique<LatencyHistogram>();
  const int64_t range_ns =
      static_cast<int64_t>(LatencyHistogram::kBucketCount) * LatencyHistogram::kBucketWidth_ns;
  histogram->record(10'000);
  histogram->record(range_ns + 123);
  histogram->record(3 * range_ns);
  EXPECT_EQ(histogram->percentile(30), 11'000);
  EXPECT_EQ(histogram->percentile(60), 3 * range_ns);
  EXPECT_EQ(histogram->max_ns(), 3 * range_ns);
}

TEST(LatencyHistogram, EarlyWakeUpsCountInTheFirstBucket) {
  auto histogram = std::make_unique<LatencyHistogram>();
  histogram->record(-700);
  histogram->record(0);
  EXPECT_EQ(histogram->count(), 2u);
  EXPECT_EQ(histogram->min_ns(), -700);
  EXPECT_EQ(histogram->percentile(100), 0);
}

TEST(LatencyHistogram, BucketsCountEachLatencyUnderItsWholeMicrosecondAndOverflowLast) {
  LatencyHistogram histogram;
  histogram.record(999);
  histogram.record(1000);
  histogram.record(1999);
  histogram.record(static_cast<int64_t>(LatencyHistogram::kBucketCount) * 1000 + 5);
  EXPECT_EQ(histogram.bucket(0), 1u);
  EXPECT_EQ(histogram.bucket(1), 2u);
  EXPECT_EQ(histogram.bucket(2), 0u);
  EXPECT_EQ(histogram.bucket(LatencyHistogram::kBucketCount), 1u);
  EXPECT_EQ(histogram.bucket(LatencyHistogram::kBucketCount + 1), 0u) << "past the overflow bucket: nothing";
}

TEST(TickHistogram, EmptyHistogramReportsZeros) {
  const TickHistogram histogram;
  EXPECT_EQ(histogram.count(), 0u);
  EXPECT_EQ(histogram.max(), 0u);
  EXPECT_EQ(histogram.percentile(50), 0u);
  EXPECT_EQ(histogram.percentile(99.9), 0u);
}

TEST(TickHistogram, PercentilesGiveTheDelayOfThatRank) {
  TickHistogram histogram;
  for (int i = 0; i < 998; ++i) histogram.record(1);
  histogram.record(2);
  histogram.record(5);
  EXPECT_EQ(histogram.count(), 1000u);
  EXPECT_EQ(histogram.percentile(50), 1u);
  EXPECT_EQ(histogram.percentile(99.8), 1u);
  EXPECT_EQ(histogram.percentile(99.9), 2u);
  EXPECT_EQ(histogram.percentile(100), 5u);
  EXPECT_EQ(histogram.max(), 5u);
}

TEST(TickHistogram, DelaysBeyondTheLastBucketOverflowAndReportTheMaximum) {
  TickHistogram histogram;
  histogram.record(0);
  histogram.record(TickHistogram::kBucketCount + 100);
  EXPECT_EQ(histogram.percentile(50), 0u);
  EXPECT_EQ(histogram.percentile(100), TickHistogram::kBucketCount + 100);
}

TEST(LoopStats, IsTriviallyCopyableForTheSnapshot) {
  EXPECT_TRUE(std::is_trivially_copyable_v<LoopStats>);
  const LoopStats stats;
  EXPECT_EQ(stats.ticks + stats.overruns + stats.longest_overrun + stats.late_commands, 0u);
}

}  // namespace
}  // namespace exo
