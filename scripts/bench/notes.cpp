#include "scripts/bench/notes.hpp"

#include "scripts/bench/encoder_bench.hpp"
#include "scripts/bench/format.hpp"

namespace exo::bench {
namespace {

double median(const Results& results, const std::string& name) {
  const auto it = results.q.find(name);
  return it == results.q.end() || !it->second.measured() ? NAN : it->second.series.median();
}

uint64_t size(const Results& results, const std::string& name) {
  const auto it = results.sizes.find(name);
  return it == results.sizes.end() ? 0 : it->second;
}

std::string ns(double value) { return significant(value) + " ns"; }
std::string percent(double part, double whole) { return significant(100 * part / whole, 2) + "%"; }

}  // namespace

std::vector<std::string> breakdown_notes(const Results& results) {
  const auto m = [&](const char* name) { return median(results, name); };
  std::vector<std::string> notes;
  const double kernel = m("kernel_ns_per_step");
  const double kernel_cpu = m("kernel_cpu_ns_per_step");
  const double device_cpu = m("device_step_cpu_ns");
  const double update_cpu = m("device_update_cpu_ns");
  const double sim_cpu = m("sim_read_write_cpu_ns");
  const double fill_cpu = m("device_fill_cpu_ns");
  const double loop_sps = m("loop_steps_per_s");
  const double telemetry_sps = m("loop_telemetry_steps_per_s");

  notes.push_back("Kernel (the reference): per arm and step, a sine angle plus uniform noise, a running mean and "
                  "variance, a level from the spread, a rate-limited spindle, a table-lookup spring torque; " +
                  rate_text(1e9 / kernel, "steps") + " wall here, " + ns(kernel_cpu) + " CPU per step (" + ns(kernel) +
                  " wall: the rest the thread waited for a CPU). performance.md quotes about 9 M steps/s for a "
                  "minimal 2-DOF kernel on one core.");
  notes.push_back("CPU time per step, each part measured apart on the benchmark thread: SimHal read+write " +
                  ns(sim_cpu) + ", HpulseDevice::update " + ns(update_cpu) + ", read+update+write together " +
                  ns(device_cpu) + ", HpulseDevice::fill " + ns(fill_cpu) + ". The simulator is " +
                  percent(sim_cpu, sim_cpu + update_cpu) + " of read+update+write.");
  if (std::isfinite(loop_sps)) {
    const double cpu = m("loop_thread_cpu_ns_per_step");
    const double fast_ratio = m("fast_vs_kernel.hpulse");
    notes.push_back(std::string(fast_ratio >= 0.5 ? "" : "fast_vs_kernel missed its goal (>= 0.5). ") +
                    "Fast-mode loop, telemetry off: " + ns(1e9 / loop_sps) + " wall per step; the loop thread ran " +
                    ns(cpu) + " per step on a CPU and waited " + ns(m("loop_thread_runqueue_wait_ns_per_step")) +
                    " for one (schedstat). The same loop around a device and backend that do nothing: " +
                    ns(m("empty_loop_thread_cpu_ns_per_step")) + " CPU (" + ns(m("empty_loop_ns_per_step")) +
                    " wall) per step, ControlLoop's own per-tick work (command queue, status snapshot, simulated "
                    "clock, the calls); device step + fill measured apart: " + ns(device_cpu + fill_cpu) +
                    " CPU. Kernel CPU / loop thread CPU per step: " + significant(kernel_cpu / cpu, 2) + ".");
    if (std::isfinite(telemetry_sps)) {
      const double writer = m("writer_thread_cpu_ns_per_record");
      const double writer_wait = m("writer_thread_runqueue_wait_ns_per_record");
      const double bytes = m("telemetry_bytes_per_record");
      const double telemetry = 1e9 / telemetry_sps;
      notes.push_back("Full-rate file telemetry: " + ns(telemetry) + " wall per step (" +
                      ns(telemetry - 1e9 / loop_sps) + " more than off). The writer thread ran " + ns(writer) +
                      " per sample record on a CPU and waited " + ns(writer_wait) + " for one (running or runnable " +
                      percent(m("writer_thread_busy_fraction"), 1) + " of the wall time). Measured apart (CPU): "
                      "encode_sample " + ns(m("encoder_cpu_ns")) + ", FileSink write+flush " + ns(m("file_sink_cpu_ns")) +
                      " per record; " + significant(bytes) + " bytes/record, " +
                      significant(telemetry_sps * bytes / 1e6) + " MB/s to a file in " + results.temp_dir + " (" +
                      results.temp_fs + "). The loop thread ran " + ns(m("loop_telemetry_thread_cpu_ns_per_step")) +
                      " per step on a CPU (ControlLoop::push retries with sched_yield while the ring is full).");
    }
    notes.push_back("Loop runs are timed from raising the horizon until the writer has written the last sample and "
                    "both threads have stopped (a 1 ms poll, a writer idle sleep of up to 1 ms); records dropped "
                    "over all runs: " +
                    std::to_string(size(results, "loop_dropped")) + ".");
  }
  const auto encoder = results.q.find("encoder_records_per_s");
  if (encoder != results.q.end() && encoder->second.measured()) {
    notes.push_back("Round trip checked before timing: " + std::to_string(size(results, "encoder_samples")) +
                    " sample records, each encoded by encode_sample and by nlohmann, parsed back with nlohmann: all " +
                    std::to_string(sample_record_values()) + " values equal to the source, exactly.");
    notes.push_back("CPU per record: encode_sample " + ns(m("encoder_cpu_ns")) + ", nlohmann build+dump " +
                    ns(m("nlohmann_cpu_ns")) + ", nlohmann dump() alone of objects built beforehand " +
                    ns(m("nlohmann_dump_only_cpu_ns")) + ".");
  }
  if (results.rt_runs > 0) {
    const double p50 = m("loop_vs_cyclictest.p50_ratio"), p99 = m("loop_vs_cyclictest.p99_ratio");
    if (std::isfinite(p50) && std::isfinite(p99))
      notes.push_back(std::string(p50 <= 1.1 && p99 <= 1.1 ? "" : "loop_vs_cyclictest missed its goal (<= 1.1). ") +
                      "Wake-up latency, loop / cyclictest, per repetition (the loop's histogram and cyclictest's "
                      "-h histogram, both 1 us buckets): p50 " + significant(m("rt.loop_p50_us")) + " / " +
                      significant(m("rt.cyclictest_p50_us")) + " us, p99 " + significant(m("rt.loop_p99_us")) +
                      " / " + significant(m("rt.cyclictest_p99_us")) + " us at the median; " +
                      std::to_string(size(results, "rt_loop_wakeups")) + " loop and " +
                      std::to_string(size(results, "rt_cyclictest_wakeups")) +
                      " cyclictest wake-ups in all. On a shared 2-core virtual machine both tails follow the "
                      "host: a ratio near 1 at the median, tails that swing between repetitions either way.");
    const double p999 = m("command_latency_ticks.p999");
    if (std::isfinite(p999))
      notes.push_back(std::string(p999 <= 1 ? "" : "command_latency_ticks.p999 missed its goal (<= 1 tick). ") +
                      "Command latency: " + std::to_string(size(results, "rt_commands")) +
                      " commands queued by a console thread during the side-by-side runs (" +
                      std::to_string(size(results, "rt_commands_refused")) +
                      " refused by a full queue), ticks from the tick at which one was queued to the tick that "
                      "applied it. The loop drains the queue every tick, so the excess over 1 is periods the loop "
                      "skipped after waking a period or more late (" +
                      significant(m("rt.loop_skipped_periods")) + " skipped per run at the median): they count, as "
                      "the command waited that long.");
  }
  notes.push_back("Replay: " + std::to_string(size(results, "replay_samples")) + " samples per arm, " +
                  std::to_string(size(results, "replay_windows")) + " window records, CPU " +
                  significant(m("replay_hour_cpu_s")) + " s; from CSV (" +
                  significant(static_cast<double>(size(results, "replay_csv_bytes")) / 1e6) + " MB) CPU " +
                  significant(m("replay_hour_csv_cpu_s")) + " s.");
  return notes;
}

}  // namespace exo::bench
