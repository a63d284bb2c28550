#pragma once
/// \file
/// The real-time figures (figures 1, 2, 3 and 6 of performance.md), each repetition
/// with the loop pinned to CPU r % 2: the loop beside cyclictest on the other CPU, both
/// started together at the same SCHED_FIFO priority, with a console thread queueing
/// harmless commands; then the same loop with telemetry off, to a pipe read by a
/// reader that keeps up, and by one that stalls, in an order rotated per repetition.
/// Every run also gives the loop's allocations and page faults.
#include <functional>
#include <string>

#include "scripts/bench/results.hpp"
#include "src/config/profile.hpp"

namespace exo::bench {

struct RealtimePlan {
  const Profile* flexos_profile = nullptr;  ///< profiles/flexos.json, checked (1 kHz loop)
  bool quick = false;                       ///< short runs (a smoke test, well under 60 s total)
  int runs = 5;                             ///< interleaved repetitions (cores swapped each one)
  int fifo_priority = 80;                   ///< the same for the loop and cyclictest
};

/// Adds the real-time quantities to results->q and their work sizes to results->sizes.
///
/// Quantities, one value per repetition: rt.loop_p50_us, rt.loop_p99_us,
/// rt.loop_p999_us, rt.loop_max_us (µs), rt.loop_late_wakeups, rt.loop_skipped_periods
/// (1), rt.cyclictest_p50_us .. rt.cyclictest_max_us (µs), rt.cyclictest_late_wakeups
/// (1); loop_vs_cyclictest.p50_ratio, .p99_ratio, .p999_ratio, .max_ratio,
/// .overrun_ratio (1); telemetry.off_p99_us, telemetry.pipe_p99_us,
/// telemetry.stalled_p99_us (µs); telemetry_isolation.p99_ratio, .stalled_p99_ratio (1),
/// .drops_keeping_up, .drops_stalled, .drops_unaccounted (records); loop_allocations
/// (allocations), loop_minor_faults (faults); command_latency_ticks.p50, .p999, .max
/// (ticks). A figure that cannot be measured is marked aborted with the reason.
void measure_realtime(const RealtimePlan& plan, Results* results,
                      const std::function<void(const std::string&)>& progress);

}  // namespace exo::bench
