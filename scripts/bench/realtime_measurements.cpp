#include "scripts/bench/realtime_measurements.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <optional>

#include "scripts/bench/cyclictest.hpp"
#include "scripts/bench/histogram_percentiles.hpp"
#include "scripts/bench/rt_loop_bench.hpp"
#include "src/core/rng.hpp"

namespace exo::bench {
namespace {

/// Length of one loop-beside-cyclictest run, and of one telemetry run, s.
constexpr int kFullSideBySide_s = 60, kQuickSideBySide_s = 5;
constexpr int kFullTelemetry_s = 20, kQuickTelemetry_s = 3;
/// The simulator's seed; the command thread's seed derives from it per repetition.
constexpr uint64_t kSeed = 1;
/// The stalled reader reads nothing during the middle third of its run.
constexpr double kStallStartShare = 1.0 / 3, kStallEndShare = 2.0 / 3;
/// cyclictest's histogram spans the loop's (1 µs buckets, the same overflow).
constexpr size_t kHistogramBuckets = LatencyHistogram::kBucketCount;

constexpr std::initializer_list<const char*> kLoopLatency = {
    "rt.loop_p50_us", "rt.loop_p99_us", "rt.loop_p999_us", "rt.loop_max_us", "rt.loop_late_wakeups"};
constexpr std::initializer_list<const char*> kCyclictest = {
    "rt.cyclictest_p50_us", "rt.cyclictest_p99_us", "rt.cyclictest_p999_us", "rt.cyclictest_max_us",
    "rt.cyclictest_late_wakeups"};
constexpr std::initializer_list<const char*> kRatios = {
    "loop_vs_cyclictest.p50_ratio", "loop_vs_cyclictest.p99_ratio", "loop_vs_cyclictest.p999_ratio",
    "loop_vs_cyclictest.max_ratio", "loop_vs_cyclictest.overrun_ratio"};
constexpr std::initializer_list<const char*> kSkipped = {"rt.loop_skipped_periods"};
constexpr std::initializer_list<const char*> kCommandLatency = {
    "command_latency_ticks.p50", "command_latency_ticks.p999", "command_latency_ticks.max"};
constexpr std::initializer_list<const char*> kTelemetry = {
    "telemetry.off_p99_us", "telemetry.pipe_p99_us", "telemetry.stalled_p99_us",
    "telemetry_isolation.p99_ratio", "telemetry_isolation.stalled_p99_ratio",
    "telemetry_isolation.drops_keeping_up", "telemetry_isolation.drops_stalled",
    "telemetry_isolation.drops_unaccounted"};
constexpr std::initializer_list<const char*> kHygiene = {"loop_allocations", "loop_minor_faults"};

/// One latency histogram's figures, by the same definitions for the loop and cyclictest.
struct Figures {
  double p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0;
  uint64_t late_wakeups = 0;  ///< a whole period or more late
};

Figures figures_of(const LatencyCounts& counts, uint64_t period_us) {
  return {percentile_us(counts, 50), percentile_us(counts, 99), percentile_us(counts, 99.9), counts.max_us,
          late_wakeups(counts, period_us)};
}

/// Why the loop thread did not run as cyclictest's does ("" when it did): SCHED_FIFO,
/// mlockall and the one CPU asked for.
std::string refusal(const RtGrant& grant, int cpu) {
  if (!grant.sched_fifo) return grant.fifo_reason;
  if (!grant.mlockall) return grant.mlock_reason;
  if (grant.cpu != cpu) return grant.cpu_reason.empty() ? "the loop thread is not pinned" : grant.cpu_reason;
  return "";
}

/// The loop's histogram must mean what cyclictest's does (cyclictest.hpp): each
/// wake-up counted once with its whole lateness against the deadline it slept until
/// (LatencyHistogram: bucket floor(lateness_ns / 1000), as cyclictest's whole
/// microseconds). Then a wake-up late by L skipped floor(L / period) periods under both
/// clocks' policy, and these, summed over the histogram, equal the periods the loop's
/// clock counts as skipped. A histogram of the lateness left after skipping (below
/// one period) fails this: its percentiles, max and late wake-ups are another
/// quantity than cyclictest's. "" when it holds.
std::string histogram_mismatch(const RtLoopRun& run, uint64_t period_us) {
  const uint64_t known = skipped_periods_below_overflow(run.latency, period_us);
  const uint64_t overflowed = run.latency.overflow * (run.latency.buckets.size() / period_us);
  const bool holds = run.latency.overflow == 0 ? known == run.skipped_periods : known + overflowed <= run.skipped_periods;
  if (holds) return "";
  return "the loop skipped " + std::to_string(run.skipped_periods) + " periods but its wake-up histogram accounts for " +
         std::to_string(known) +
         ": it does not hold each wake-up's whole lateness as cyclictest's does (RealTimeClock::wait_next records "
         "what is left after skipping), so it cannot be compared with cyclictest's";
}

/// Records lost without a trace: those the reader found missing (samples and windows;
/// the periods the loop skipped have no sample and are no loss) against the stream's
/// drops records, plus those against the loop's dropped(). 0 when every lost record
/// is accounted for.
uint64_t unaccounted(const RtLoopRun& run) {
  const auto missing = static_cast<int64_t>(run.pipe.ticks_absent) - static_cast<int64_t>(run.skipped_periods) +
                       static_cast<int64_t>(run.pipe.windows_missing);
  const auto reported = static_cast<int64_t>(run.pipe.drops_reported);
  return static_cast<uint64_t>(std::llabs(missing - reported) +
                               std::llabs(reported - static_cast<int64_t>(run.dropped)));
}

const char* mode_text(TelemetryMode mode) {
  switch (mode) {
    case TelemetryMode::kOff: return "telemetry off";
    case TelemetryMode::kPipe: return "1 kHz NDJSON to a pipe, the reader keeps up";
    case TelemetryMode::kStalledPipe: return "1 kHz NDJSON to a pipe, the reader stalls";
  }
  return "";
}

class RealtimeRun {
 public:
  RealtimeRun(const RealtimePlan& plan, Results* results,
              const std::function<void(const std::string&)>& progress)
      : plan_(plan),
        sizes_(results->sizes),
        q_(results->q),
        progress_(progress),
        side_by_side_s_(plan.quick ? kQuickSideBySide_s : kFullSideBySide_s),
        telemetry_s_(plan.quick ? kQuickTelemetry_s : kFullTelemetry_s),
        period_us_(static_cast<uint64_t>(std::llround(1e6 / plan.flexos_profile->value("loop.rate_Hz")))) {
    // The ring must overflow during the stall: at most half the stall's ticks (and a
    // power of two, as SpscQueue rounds to one).
    const double stall_s = (kStallEndShare - kStallStartShare) * telemetry_s_;
    const auto stall_ticks = static_cast<size_t>(stall_s * 1e6 / static_cast<double>(period_us_));
    while (ring_records_ * 2 <= stall_ticks / 2) ring_records_ *= 2;
    sizes_["rt_seconds_per_run"] = static_cast<uint64_t>(side_by_side_s_);
    sizes_["telemetry_seconds_per_run"] = static_cast<uint64_t>(telemetry_s_);
    sizes_["telemetry_stall_ms"] = static_cast<uint64_t>(std::llround(stall_s * 1000));
    sizes_["telemetry_ring_records"] = ring_records_;
    sizes_["rt_histogram_buckets"] = kHistogramBuckets;
    for (const char* key : {"rt_commands", "rt_commands_refused", "rt_loop_wakeups", "rt_cyclictest_wakeups",
                            "rt_runs_not_assisting_at_end"})
      sizes_[key] = 0;
  }

  void repetition(int r) {
    const int loop_cpu = r % 2;
    const int other_cpu = 1 - loop_cpu;
    hygiene_ = {};
    side_by_side(r, loop_cpu, other_cpu);
    telemetry(r, loop_cpu, other_cpu);
    if (hygiene_.runs == 0) {
      abort(kHygiene, "no real-time run worked");
    } else if (hygiene_.allocations < 0) {
      abort({"loop_allocations"}, "not counted in this build (AddressSanitizer)");
      add("loop_minor_faults", "faults", static_cast<double>(hygiene_.minor_faults));
    } else {
      add("loop_allocations", "allocations", static_cast<double>(hygiene_.allocations));
      add("loop_minor_faults", "faults", static_cast<double>(hygiene_.minor_faults));
    }
  }

 private:
  /// The worst of a repetition's runs (loop_allocations, loop_minor_faults).
  struct Hygiene {
    int runs = 0;
    int64_t allocations = 0;  ///< -1 once a run could not count
    long minor_faults = 0;
  };

  std::string prefix(int r) const {
    return "real time " + std::to_string(r + 1) + " of " + std::to_string(plan_.runs) + ": ";
  }

  RtLoopSpec spec(int loop_cpu, int other_cpu) const {
    RtLoopSpec spec;
    spec.profile = plan_.flexos_profile;
    spec.seed = kSeed;
    spec.cpu = loop_cpu;
    spec.reader_cpu = other_cpu;
    spec.fifo_priority = plan_.fifo_priority;
    return spec;
  }

  /// Figures 1 and 6: the loop and cyclictest side by side, commands queued meanwhile.
  void side_by_side(int r, int loop_cpu, int other_cpu) {
    CyclictestOptions options;
    options.cpu = other_cpu;
    options.priority = plan_.fifo_priority;
    options.interval_us = static_cast<int>(period_us_);
    options.seconds = side_by_side_s_;
    options.buckets = kHistogramBuckets;
    progress_(prefix(r) + "the loop on CPU " + std::to_string(loop_cpu) + ", commands queued, beside `" +
              cyclictest_command(options) + "`");
    RtLoopSpec loop_spec = spec(loop_cpu, other_cpu);
    loop_spec.command_traffic = true;
    loop_spec.command_seed = Rng::derive(kSeed, static_cast<uint64_t>(r));
    RtLoop loop(loop_spec);
    // Started together: cyclictest's process (its timer thread starts a few ms
    // later), then the loop, which runs until cyclictest has ended (and as long as it
    // would have if cyclictest failed).
    Cyclictest cyclictest(options);
    Status started = loop.start();
    if (started) started = loop.assist();
    const Result<LatencyCounts> reference =
        started ? cyclictest.finish() : Result<LatencyCounts>(Status::Error("not run: " + started.message()));
    if (started) loop.run_until(side_by_side_s_);
    RtLoopRun run = loop.finish();
    if (run.error.empty() && !started) run.error = started.message();
    note(run);
    sizes_["rt_commands"] += run.commands_queued;
    sizes_["rt_commands_refused"] += run.commands_refused;

    std::optional<Figures> ours, theirs;
    std::string why_not = run.error;  // why the ratios cannot be taken
    if (!run.error.empty()) {
      abort(kLoopLatency, run.error);
      abort(kSkipped, run.error);
      abort(kCommandLatency, run.error);
    } else {
      add("command_latency_ticks.p50", "ticks", static_cast<double>(run.command_latency_p50_ticks));
      add("command_latency_ticks.p999", "ticks", static_cast<double>(run.command_latency_p999_ticks));
      add("command_latency_ticks.max", "ticks", static_cast<double>(run.command_latency_max_ticks));
      if (why_not = refusal(run.grant, loop_cpu); !why_not.empty()) {
        abort(kLoopLatency, why_not);
        abort(kSkipped, why_not);
      } else {
        add("rt.loop_skipped_periods", "1", static_cast<double>(run.skipped_periods));
        sizes_["rt_loop_wakeups"] += run.latency.total();
        if (why_not = histogram_mismatch(run, period_us_); !why_not.empty()) {
          abort(kLoopLatency, why_not);
        } else {
          ours = figures_of(run.latency, period_us_);
          add_figures("rt.loop_", *ours);
        }
      }
    }
    if (!reference.ok()) {
      why_not = reference.status().message();
      abort(kCyclictest, why_not);
    } else {
      theirs = figures_of(reference.value(), period_us_);
      add_figures("rt.cyclictest_", *theirs);
      sizes_["rt_cyclictest_wakeups"] += reference.value().total();
    }
    if (!ours || !theirs) {
      abort(kRatios, why_not);
      return;
    }
    add("loop_vs_cyclictest.p50_ratio", "1", ours->p50_us / theirs->p50_us);
    add("loop_vs_cyclictest.p99_ratio", "1", ours->p99_us / theirs->p99_us);
    add("loop_vs_cyclictest.p999_ratio", "1", ours->p999_us / theirs->p999_us);
    add("loop_vs_cyclictest.max_ratio", "1", ours->max_us / theirs->max_us);
    // Add-one ratio, (loop + 1) / (cyclictest + 1): defined when cyclictest was never
    // late, and 1 when both were late equally often.
    add("loop_vs_cyclictest.overrun_ratio", "1",
        static_cast<double>(ours->late_wakeups + 1) / static_cast<double>(theirs->late_wakeups + 1));
  }

  /// Figure 2: telemetry off, to a pipe read by a reader that keeps up, and by one
  /// that stalls, in an order rotated per repetition.
  void telemetry(int r, int loop_cpu, int other_cpu) {
    constexpr std::array<TelemetryMode, 3> kModes = {TelemetryMode::kOff, TelemetryMode::kPipe,
                                                     TelemetryMode::kStalledPipe};
    std::array<RtLoopRun, 3> runs;  // by kModes index
    for (size_t i = 0; i < kModes.size(); ++i) {
      const size_t m = (i + static_cast<size_t>(r)) % kModes.size();
      progress_(prefix(r) + "the loop on CPU " + std::to_string(loop_cpu) + ", " + mode_text(kModes[m]) + ", " +
                std::to_string(telemetry_s_) + " s");
      runs[m] = telemetry_run(kModes[m], loop_cpu, other_cpu);
    }
    for (const RtLoopRun& run : runs) {
      const std::string error = run.error.empty() ? refusal(run.grant, loop_cpu) : run.error;
      if (!error.empty()) {
        abort(kTelemetry, error);
        return;
      }
    }
    const RtLoopRun& off = runs[0];
    const RtLoopRun& pipe = runs[1];
    const RtLoopRun& stalled = runs[2];
    for (const RtLoopRun* run : {&pipe, &stalled}) {
      if (run->pipe.malformed > 0) {
        abort(kTelemetry, std::to_string(run->pipe.malformed) + " lines from the pipe could not be read");
        return;
      }
    }
    const double off_p99_us = percentile_us(off.latency, 99);
    const double pipe_p99_us = percentile_us(pipe.latency, 99);
    const double stalled_p99_us = percentile_us(stalled.latency, 99);
    add("telemetry.off_p99_us", "us", off_p99_us);
    add("telemetry.pipe_p99_us", "us", pipe_p99_us);
    add("telemetry.stalled_p99_us", "us", stalled_p99_us);
    add("telemetry_isolation.p99_ratio", "1", pipe_p99_us / off_p99_us);
    add("telemetry_isolation.stalled_p99_ratio", "1", stalled_p99_us / off_p99_us);
    add("telemetry_isolation.drops_keeping_up", "records", static_cast<double>(pipe.dropped));
    if (stalled.dropped == 0) abort({"telemetry_isolation.drops_stalled"}, "the reader's stall did not fill the ring");
    else add("telemetry_isolation.drops_stalled", "records", static_cast<double>(stalled.dropped));
    add("telemetry_isolation.drops_unaccounted", "records", static_cast<double>(unaccounted(pipe) + unaccounted(stalled)));
  }

  RtLoopRun telemetry_run(TelemetryMode mode, int loop_cpu, int other_cpu) {
    RtLoopSpec loop_spec = spec(loop_cpu, other_cpu);
    loop_spec.telemetry = mode;
    loop_spec.ring_capacity = ring_records_;
    loop_spec.stall_start_s = kStallStartShare * telemetry_s_;
    loop_spec.stall_end_s = kStallEndShare * telemetry_s_;
    RtLoop loop(loop_spec);
    Status started = loop.start();
    if (started) started = loop.assist();
    if (started) loop.run_until(telemetry_s_);
    RtLoopRun run = loop.finish();
    if (run.error.empty() && !started) run.error = started.message();
    note(run);
    return run;
  }

  /// Figure 3 and the work sizes, from every run.
  void note(const RtLoopRun& run) {
    if (!run.error.empty()) return;
    if (!run.assisting_at_end) ++sizes_["rt_runs_not_assisting_at_end"];
    ++hygiene_.runs;
    hygiene_.allocations = run.allocations < 0 || hygiene_.allocations < 0
                               ? -1
                               : std::max(hygiene_.allocations, run.allocations);
    hygiene_.minor_faults = std::max(hygiene_.minor_faults, run.minor_faults);
  }

  void add_figures(const std::string& prefix, const Figures& figures) {
    add(prefix + "p50_us", "us", figures.p50_us);
    add(prefix + "p99_us", "us", figures.p99_us);
    add(prefix + "p999_us", "us", figures.p999_us);
    add(prefix + "max_us", "us", figures.max_us);
    add(prefix + "late_wakeups", "1", static_cast<double>(figures.late_wakeups));
  }

  void add(const std::string& name, const std::string& unit, double value) {
    Quantity& quantity = q_[name];
    quantity.unit = unit;
    quantity.series.add(value);
  }

  /// Marks figures aborted; the first reason given stays.
  void abort(std::initializer_list<const char*> names, const std::string& reason) {
    for (const char* name : names) {
      Quantity& quantity = q_[name];
      if (quantity.error.empty()) quantity.error = reason;
    }
  }

  const RealtimePlan& plan_;
  std::map<std::string, uint64_t>& sizes_;
  std::map<std::string, Quantity>& q_;
  const std::function<void(const std::string&)>& progress_;
  const int side_by_side_s_;
  const int telemetry_s_;
  const uint64_t period_us_;
  size_t ring_records_ = 1;
  Hygiene hygiene_;
};

}  // namespace

void measure_realtime(const RealtimePlan& plan, Results* results,
                      const std::function<void(const std::string&)>& progress) {
  RealtimeRun run(plan, results, progress);
  for (int r = 0; r < plan.runs; ++r) run.repetition(r);
  // The loop's mlockall(MCL_FUTURE) is process-wide and outlives the loop: undone, so
  // that what is measured afterwards runs as it would without these runs.
  munlockall();
}

}  // namespace exo::bench
