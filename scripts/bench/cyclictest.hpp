#pragma once
/// \file
/// cyclictest (Debian rt-tests) as the kernel's reference for the loop's wake-up
/// latency: one timer thread on one CPU, run for a fixed time, its histogram parsed.
///
/// What it measures (rt-tests 2.4, src/cyclictest/cyclictest.c, timerthread(), in its
/// default clock_nanosleep mode): the thread sleeps with clock_nanosleep(CLOCK_MONOTONIC,
/// TIMER_ABSTIME, &next), reads CLOCK_MONOTONIC on waking and takes diff = now − next in
/// whole microseconds (calcdiff(): the seconds' difference × 10⁶ plus the nanoseconds'
/// difference / 1000, truncated). With -h N, bucket `diff` (0..N−1) counts it and a diff
/// of N or more counts as an overflow; "# Total:" is the buckets' sum (overflows not
/// included), "# Max Latencies:" the largest diff. Then `next += interval` and
/// `while (tsgreater(&now, &next)) next += interval;`: the deadlines that passed while it
/// was late are skipped, not run late, so a wake-up late by L counts once, with the
/// whole L, and skips floor(L / interval) periods. Its first deadline is one interval
/// after its start; -D ends the run at the first wake-up at or after start + D.
#include <sys/types.h>

#include <cstddef>
#include <string>
#include <string_view>

#include "scripts/bench/histogram_percentiles.hpp"
#include "src/core/status.hpp"

namespace exo::bench {

struct CyclictestOptions {
  int cpu = 0;             ///< -a: the CPU its one thread (-t 1) is pinned to
  int priority = 80;       ///< -p: SCHED_FIFO priority
  int interval_us = 1000;  ///< -i: period, µs
  int seconds = 60;        ///< -D: run length, s
  size_t buckets = 10000;  ///< -h: histogram buckets of 1 µs
};

/// The command line of a run: `cyclictest -q -m -t 1 -a CPU -p PRIORITY -i INTERVAL
/// -h BUCKETS -D SECONDS` (summary only, memory locked, one thread).
std::string cyclictest_command(const CyclictestOptions& options);

/// One cyclictest run of cyclictest_command(), started on construction. Not copyable; the destructor kills and reaps a run not finished.
class Cyclictest {
 public:
  explicit Cyclictest(const CyclictestOptions& options);
  ~Cyclictest();
  Cyclictest(const Cyclictest&) = delete;
  Cyclictest& operator=(const Cyclictest&) = delete;

  /// Blocks until it ends, then parses its histogram; an error says why it could not
  /// start, failed, or printed no histogram.
  Result<LatencyCounts> finish();

 private:
  CyclictestOptions options_;
  pid_t pid_ = -1;
  int output_fd_ = -1;  ///< read end of its stdout and stderr
  std::string error_;   ///< why it did not start
};

/// cyclictest's -h output for one thread: `buckets` lines "BUCKET COUNT" (after
/// "# Histogram"), then "# Total:", "# Max Latencies:" and "# Histogram Overflows:";
/// other lines are skipped. An error names what is missing or inconsistent.
Result<LatencyCounts> parse_cyclictest_histogram(std::string_view text, size_t buckets);

}  // namespace exo::bench
