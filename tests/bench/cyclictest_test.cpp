#include "scripts/bench/cyclictest.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "runtime/loop_stats.hpp"
#include "scripts/bench/histogram_percentiles.hpp"

namespace exo::bench {
namespace {

using ::testing::HasSubstr;

/// Buckets of kOutput (cyclictest -h 12).
constexpr size_t kBuckets = 12;

/// What `cyclictest -q -m -t 1 -a 0 -p 80 -i 1000 -h 12 -D 1` prints (rt-tests 2.4,
/// print_hist(): "%06d " and "%06lu" per row, "# Total:" " %09llu" (the buckets' sum,
/// overflows not included), the other summary lines " %05lu").
const std::string kOutput =
    "# /dev/cpu_dma_latency set to 0us\n"
    "# Histogram\n"
    "000000 000000\n"
    "000001 000000\n"
    "000002 000000\n"
    "000003 000012\n"
    "000004 000530\n"
    "000005 000301\n"
    "000006 000101\n"
    "000007 000040\n"
    "000008 000010\n"
    "000009 000004\n"
    "000010 000001\n"
    "000011 000001\n"
    "# Total: 000001000\n"
    "# Min Latencies: 00003\n"
    "# Avg Latencies: 00004\n"
    "# Max Latencies: 00011\n"
    "# Histogram Overflows: 00000\n"
    "# Histogram Overflow at cycle number:\n"
    "# Thread 0:\n";

/// `text` with its first `from` replaced by `to` (the test fails if it is absent).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// cyclictest's -h output for these whole-µs latencies, in its format.
std::string cyclictest_output(const std::vector<uint64_t>& latencies_us, size_t buckets) {
  std::vector<uint64_t> rows(buckets, 0);
  uint64_t total = 0, overflows = 0, max_us = 0, min_us = UINT64_MAX;
  for (uint64_t latency_us : latencies_us) {
    if (latency_us < buckets) {
      ++rows[latency_us];
      ++total;
    } else {
      ++overflows;
    }
    max_us = std::max(max_us, latency_us);
    min_us = std::min(min_us, latency_us);
  }
  std::string text = "# /dev/cpu_dma_latency set to 0us\n# Histogram\n";
  char line[64];
  for (size_t i = 0; i < buckets; ++i) {
    std::snprintf(line, sizeof line, "%06zu %06llu\n", i, static_cast<unsigned long long>(rows[i]));
    text += line;
  }
  std::snprintf(line, sizeof line, "# Total: %09llu\n", static_cast<unsigned long long>(total));
  text += line;
  std::snprintf(line, sizeof line, "# Min Latencies: %05llu\n", static_cast<unsigned long long>(min_us));
  text += line;
  text += "# Avg Latencies: 00001\n";
  std::snprintf(line, sizeof line, "# Max Latencies: %05llu\n", static_cast<unsigned long long>(max_us));
  text += line;
  std::snprintf(line, sizeof line, "# Histogram Overflows: %05llu\n", static_cast<unsigned long long>(overflows));
  text += line;
  text += "# Histogram Overflow at cycle number:\n# Thread 0:";
  for (size_t i = 0; i < overflows; ++i) text += " 0000" + std::to_string(i + 1);
  return text + "\n";
}

TEST(ParseCyclictestHistogram, ReadsEveryBucketTheMaximumAndTheOverflowsOfARealOutput) {
  const Result<LatencyCounts> counts = parse_cyclictest_histogram(kOutput, kBuckets);
  ASSERT_TRUE(counts.ok()) << counts.status().message();
  const std::vector<uint64_t> expected = {0, 0, 0, 12, 530, 301, 101, 40, 10, 4, 1, 1};
  EXPECT_EQ(counts->buckets, expected);
  EXPECT_EQ(counts->overflow, 0u);
  EXPECT_EQ(counts->total(), 1000u);
  EXPECT_DOUBLE_EQ(counts->max_us, 11);
  EXPECT_DOUBLE_EQ(percentile_us(counts.value(), 50), 5);    // rank 500: bucket 4
  EXPECT_DOUBLE_EQ(percentile_us(counts.value(), 99), 9);    // rank 990: bucket 8
  EXPECT_DOUBLE_EQ(percentile_us(counts.value(), 100), 11);  // capped by the maximum
}

TEST(ParseCyclictestHistogram, CountsOverflowsBesideTheTotalWhichLeavesThemOut) {
  std::string text = replaced(kOutput, "# Max Latencies: 00011", "# Max Latencies: 00155");
  text = replaced(text, "# Histogram Overflows: 00000", "# Histogram Overflows: 00002");
  text = replaced(text, "# Thread 0:", "# Thread 0: 00417 00923");
  const Result<LatencyCounts> counts = parse_cyclictest_histogram(text, kBuckets);
  ASSERT_TRUE(counts.ok()) << counts.status().message();
  EXPECT_EQ(counts->overflow, 2u);
  EXPECT_EQ(counts->total(), 1002u);
  EXPECT_DOUBLE_EQ(counts->max_us, 155);
  EXPECT_DOUBLE_EQ(percentile_us(counts.value(), 100), 155);
  EXPECT_EQ(late_wakeups(counts.value(), 11), 1u + 2u);
}

TEST(ParseCyclictestHistogram, SkipsMessagesAndNumbersOutsideTheHistogram) {
  std::string text = "WARN: Running on unknown kernel version...YMMV\n123 456\n" + kOutput;
  text = replaced(text, "000006 000101\n", "000006 000101\nsome message between the rows\n\n");
  const Result<LatencyCounts> counts = parse_cyclictest_histogram(text, kBuckets);
  ASSERT_TRUE(counts.ok()) << counts.status().message();
  EXPECT_EQ(counts->total(), 1000u);
}

TEST(ParseCyclictestHistogram, AcceptsOutputWithoutATrailingNewline) {
  const std::string text = kOutput.substr(0, kOutput.size() - 1);
  EXPECT_TRUE(parse_cyclictest_histogram(text, kBuckets).ok());
}

TEST(ParseCyclictestHistogram, GivesTheLoopsFiguresForTheSameLatencies) {
  // Whole-µs latencies, one beyond the 10 000 buckets; recorded by the loop's
  // histogram and printed by cyclictest -h 10000.
  const std::vector<uint64_t> latencies_us = {3, 4, 4, 5, 40, 40, 41, 155, 999, 1000, 2000, 2500, 12'000};
  auto loop = std::make_unique<LatencyHistogram>();
  for (uint64_t latency_us : latencies_us) loop->record(static_cast<int64_t>(latency_us) * 1000);
  const LatencyCounts from_loop = counts_of(*loop);
  const Result<LatencyCounts> from_cyclictest =
      parse_cyclictest_histogram(cyclictest_output(latencies_us, LatencyHistogram::kBucketCount),
                                 LatencyHistogram::kBucketCount);
  ASSERT_TRUE(from_cyclictest.ok()) << from_cyclictest.status().message();
  EXPECT_EQ(from_cyclictest->buckets, from_loop.buckets);
  EXPECT_EQ(from_cyclictest->overflow, 1u);
  EXPECT_EQ(from_cyclictest->overflow, from_loop.overflow);
  EXPECT_DOUBLE_EQ(from_cyclictest->max_us, from_loop.max_us);
  for (double percent : {0.0, 50.0, 90.0, 99.0, 99.9, 100.0}) {
    SCOPED_TRACE(percent);
    EXPECT_DOUBLE_EQ(percentile_us(from_cyclictest.value(), percent), percentile_us(from_loop, percent));
  }
  EXPECT_EQ(late_wakeups(from_cyclictest.value(), 1000), 4u);
  EXPECT_EQ(late_wakeups(from_loop, 1000), 4u);
  EXPECT_EQ(skipped_periods_below_overflow(from_cyclictest.value(), 1000), 1u + 2u + 2u);
  EXPECT_EQ(skipped_periods_below_overflow(from_loop, 1000), 1u + 2u + 2u);
}

TEST(ParseCyclictestHistogram, RefusesMalformedOutputNamingWhatIsWrong) {
  struct Case {
    std::string name;
    std::string text;
    size_t buckets;
    std::string error;  ///< part of the message
  };
  const std::string no_row_11 = replaced(replaced(kOutput, "000011 000001\n", ""), "000001000", "000000999");
  const std::vector<Case> cases = {
      {"no '# Total'", replaced(kOutput, "# Total: 000001000\n", ""), kBuckets, "'# Total'"},
      {"'# Total' without a number", replaced(kOutput, "# Total: 000001000", "# Total:"), kBuckets, "'# Total'"},
      {"no '# Max Latencies'", replaced(kOutput, "# Max Latencies: 00011\n", ""), kBuckets, "'# Max Latencies'"},
      {"no overflow count", replaced(kOutput, "# Histogram Overflows: 00000\n", ""), kBuckets, "no '# Histogram Overflows' line"},
      {"a total that is not the rows' sum", replaced(kOutput, "000001000", "000000999"), kBuckets,
       "'# Total: 999' is not the buckets' sum 1000"},
      {"a row missing", no_row_11, kBuckets, "histogram has 11 rows, expected 12"},
      {"more buckets asked for than printed", kOutput, 10'000, "histogram has 12 rows, expected 10000"},
      {"a row beyond the buckets", replaced(kOutput, "# Total:", "000012 000001\n# Total:"), kBuckets,
       "unexpected histogram line '000012 000001'"},
      {"a bucket twice", replaced(kOutput, "000011 000001", "000010 000001"), kBuckets,
       "unexpected histogram line '000010 000001'"},
      {"a row without its count", replaced(kOutput, "000005 000301", "000005"), kBuckets,
       "unexpected histogram line '000005'"},
      {"a row whose count is not a number", replaced(kOutput, "000005 000301", "000005 lots"), kBuckets,
       "unexpected histogram line '000005 lots'"},
      {"a row with a negative count", replaced(kOutput, "000005 000301", "000005 -00301"), kBuckets,
       "unexpected histogram line '000005 -00301'"},
      {"output cut off in the histogram", kOutput.substr(0, kOutput.find("000007")), kBuckets,
       "histogram has 7 rows, expected 12"},
      {"only cyclictest's complaint",
       "Unable to change scheduling policy!\nProbably missing capabilities, either run as root or increase "
       "RLIMIT_RTPRIO limits.\n",
       kBuckets, "histogram has 0 rows, expected 12"},
      {"rows but no '# Histogram' line", replaced(kOutput, "# Histogram\n", ""), kBuckets,
       "histogram has 0 rows, expected 12"},
      {"nothing at all", "", kBuckets, "histogram has 0 rows, expected 12"},
      {"a bucket number with a suffix", replaced(kOutput, "000005 000301", "000005x 000301"), kBuckets,
       "unexpected histogram line '000005x 000301'"},
      {"a row with more than two numbers", replaced(kOutput, "000005 000301", "000005 000301 junk"), kBuckets,
       "unexpected histogram line '000005 000301 junk'"},
      {"a count in exponent form", replaced(kOutput, "000005 000301", "000005 3e2"), kBuckets,
       "unexpected histogram line '000005 3e2'"},
      {"a maximum below a counted bucket", replaced(kOutput, "# Max Latencies: 00011", "# Max Latencies: 00009"),
       kBuckets, "'# Max Latencies: 9' is below the latest counted wake-up (11 us)"},
      {"overflows with a maximum inside the buckets",
       replaced(kOutput, "# Histogram Overflows: 00000", "# Histogram Overflows: 00002"), kBuckets,
       "'# Max Latencies: 11' is below the latest counted wake-up (12 us)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Result<LatencyCounts> counts = parse_cyclictest_histogram(c.text, c.buckets);
    ASSERT_FALSE(counts.ok());
    EXPECT_THAT(counts.status().message(), HasSubstr(c.error));
  }
}

TEST(CyclictestCommand, IsTheDocumentedCommandLineWithTheDefaults) {
  EXPECT_EQ(cyclictest_command(CyclictestOptions{}), "cyclictest -q -m -t 1 -a 0 -p 80 -i 1000 -h 10000 -D 60");
}

TEST(CyclictestCommand, CarriesEveryOption) {
  CyclictestOptions options;
  options.cpu = 1;
  options.priority = 90;
  options.interval_us = 500;
  options.seconds = 5;
  options.buckets = 2000;
  EXPECT_EQ(cyclictest_command(options), "cyclictest -q -m -t 1 -a 1 -p 90 -i 500 -h 2000 -D 5");
}

}  // namespace
}  // namespace exo::bench
