#include "scripts/bench/measurements.hpp"

#include <sys/vfs.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "scripts/bench/encoder_bench.hpp"
#include "scripts/bench/loop_bench.hpp"
#include "scripts/bench/protocol_bench.hpp"
#include "scripts/bench/replay_bench.hpp"
#include "scripts/bench/step_bench.hpp"

namespace exo::bench {
namespace {

namespace fs = std::filesystem;

/// Seconds one timed measurement should take, per kind.
struct Targets {
  double main_s;     ///< kernel, device step, the two loop runs
  double part_s;     ///< parts of a step, nlohmann dump-only, file sink
  double encoder_s;  ///< encoder and nlohmann
};
constexpr Targets kFullTargets{0.3, 0.1, 0.2};
constexpr Targets kQuickTargets{0.06, 0.02, 0.04};
/// Replay: one hour of two-arm data at this rate.
constexpr double kReplayDuration_s = 3600;
constexpr double kReplayRate_Hz = 100;
/// Distinct sample records the encoder figures cycle through.
constexpr size_t kEncoderSamples = 256;
/// What a failed calibration run reports, s (ends the calibration at once).
constexpr double kFailed_s = 1e9;
/// Most work calibrate() tries.
constexpr uint64_t kMaxWork = uint64_t{1} << 40;

/// Work for one measurement of about `target_s`: grows `first` fourfold until a run
/// takes a fifth of the target, then scales; two significant digits.
uint64_t calibrate(const std::function<double(uint64_t)>& time, uint64_t first, double target_s) {
  uint64_t n = first;
  double seconds = time(n);
  while (seconds < target_s / 5 && n < kMaxWork) {
    n *= 4;
    seconds = time(n);
  }
  const double scaled = static_cast<double>(n) * target_s / seconds;
  if (!(scaled >= 1)) return 1;
  const double unit = std::pow(10.0, std::floor(std::log10(scaled)) - 1);
  return static_cast<uint64_t>(std::max(unit, std::round(scaled / unit) * unit));
}

std::string temp_path(const std::string& suffix) {
  std::error_code ec;
  fs::path dir = fs::temp_directory_path(ec);
  if (ec) dir = ".";
  return (dir / ("exoctl_bench_" + std::to_string(getpid()) + suffix)).string();
}

/// The file system type of `path`'s directory, by its statfs magic number.
std::string file_system_of(const std::string& path) {
  struct statfs info {};
  if (statfs(fs::path(path).parent_path().c_str(), &info) != 0) return "unknown";
  constexpr long kTmpfs = 0x01021994, kExt4 = 0xEF53, kXfs = 0x58465342, kBtrfs = 0x9123683E, kOverlay = 0x794C7630;
  switch (static_cast<long>(info.f_type)) {
    case kTmpfs: return "tmpfs";
    case kExt4: return "ext2/3/4";
    case kXfs: return "xfs";
    case kBtrfs: return "btrfs";
    case kOverlay: return "overlayfs";
  }
  char text[32];
  std::snprintf(text, sizeof text, "statfs type 0x%lx", static_cast<unsigned long>(info.f_type));
  return text;
}

double per(double total, uint64_t count) { return total / static_cast<double>(count); }

class Run {
 public:
  Run(const Plan& plan, Results* results)
      : plan_(plan),
        profile_(*plan.profile),
        scenario_(plan.scenario),
        sizes_(results->sizes),
        q_(results->q),
        telemetry_path_(temp_path("_telemetry.ndjson")),
        csv_path_(temp_path("_trace.csv")),
        sink_path_(temp_path("_sink.ndjson")),
        samples_(make_samples(kEncoderSamples, scenario_.seed)),
        trace_(make_trace(kReplayDuration_s, kReplayRate_Hz, scenario_.seed)) {
    if (plan.flexos_profile == nullptr)
      flexos_error_ = "no Flexos profile";
    else if (plan.flexos_profile->device != "flexos")
      flexos_error_ = plan.flexos_profile->source + ": the profile is for '" + plan.flexos_profile->device +
                      "', not 'flexos'";
    round_trip_ = check_round_trip(samples_);
    csv_error_ = write_csv(trace_, csv_path_);
    std::error_code ec;
    const uintmax_t csv_bytes = fs::file_size(csv_path_, ec);
    sizes_["replay_csv_bytes"] = ec ? 0 : csv_bytes;
    sizes_["replay_samples"] = trace_.size();
    sizes_["encoder_samples"] = samples_.size();
    results->temp_dir = fs::path(telemetry_path_).parent_path().string();
    results->temp_fs = file_system_of(telemetry_path_);
  }
  ~Run() {
    std::error_code ec;
    for (const std::string& path : {telemetry_path_, csv_path_, sink_path_}) fs::remove(path, ec);
  }
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  void calibrate_all() {
    const Targets t = plan_.quick ? kQuickTargets : kFullTargets;
    const Profile& p = profile_;
    const Scenario& s = scenario_;
    sizes_["kernel_steps"] = calibrate([&](uint64_t n) { return time_kernel(p, s, n).wall_s; }, 1 << 14, t.main_s);
    sizes_["device_steps"] =
        calibrate([&](uint64_t n) { return time_device_step(p, s, n).wall_s; }, 1 << 14, t.main_s);
    sizes_["part_steps"] =
        calibrate([&](uint64_t n) { return time_device_update(p, s, n).wall_s; }, 1 << 14, t.part_s);
    const auto loop_seconds = [&](const LoopRun& run) {
      if (!run.error.empty()) loop_error_ = run.error;
      return run.error.empty() ? run.seconds : kFailed_s;
    };
    sizes_["loop_ticks"] =
        calibrate([&](uint64_t n) { return loop_seconds(time_fast_loop(p, s, n, "")); }, 1 << 16, t.main_s);
    sizes_["empty_loop_ticks"] =
        calibrate([&](uint64_t n) { return loop_seconds(time_empty_loop(p, n)); }, 1 << 16, t.part_s);
    sizes_["loop_telemetry_ticks"] = calibrate(
        [&](uint64_t n) { return loop_seconds(time_fast_loop(p, s, n, telemetry_path_)); }, 1 << 14, t.main_s);
    if (flexos_error_.empty()) calibrate_flexos(t);
    if (round_trip_.empty()) {
      sizes_["encoder_records"] =
          calibrate([&](uint64_t n) { return time_encoder(samples_, n).wall_s; }, 1 << 12, t.encoder_s);
      sizes_["nlohmann_records"] =
          calibrate([&](uint64_t n) { return time_nlohmann(samples_, n).wall_s; }, 1 << 12, t.encoder_s);
      sizes_["nlohmann_dump_records"] =
          calibrate([&](uint64_t n) { return time_nlohmann_dump_only(samples_, n).wall_s; }, 1 << 12, t.part_s);
    }
    sizes_["file_sink_records"] = calibrate(
        [&](uint64_t n) {
          uint64_t written = 0;
          const Timing timing = time_file_sink(samples_, n, sink_path_, &written);
          if (written == 0) sink_error_ = sink_path_ + ": cannot write";
          return written == 0 ? kFailed_s : timing.wall_s * static_cast<double>(n) / static_cast<double>(written);
        },
        1 << 12, t.part_s);
  }

  void repetition() {
    // Figures 1 and 2 side by side: kernel, device step (and fill), the loops.
    const uint64_t kernel_steps = sizes_["kernel_steps"];
    const Timing kernel = time_kernel(profile_, scenario_, kernel_steps);
    const double kernel_ns = per(kernel.wall_s * 1e9, kernel_steps);
    add("kernel_ns_per_step", "ns/step", kernel_ns);
    add("kernel_steps_per_s", "steps/s", 1e9 / kernel_ns);
    add("kernel_cpu_ns_per_step", "ns/step", per(kernel.cpu_s * 1e9, kernel_steps));
    const double device_ns = add_step("device_step", time_device_step(profile_, scenario_, sizes_["device_steps"]),
                                      sizes_["device_steps"]);
    add("control_step_vs_kernel", "1", kernel_ns / device_ns);
    const uint64_t parts = sizes_["part_steps"];
    add_step("device_fill", time_device_fill(profile_, scenario_, parts), parts);
    loops(kernel_ns);
    add_step("device_update", time_device_update(profile_, scenario_, parts), parts);
    add_step("sim_read_write", time_sim(profile_, scenario_, parts), parts);
    if (flexos_error_.empty()) flexos_repetition();
    // Figure 3, and the file sink part of telemetry.
    if (round_trip_.empty()) {
      const double ours = add_rate("encoder", time_encoder(samples_, sizes_["encoder_records"]),
                                   sizes_["encoder_records"]);
      const double theirs = add_rate("nlohmann", time_nlohmann(samples_, sizes_["nlohmann_records"]),
                                     sizes_["nlohmann_records"]);
      add("encoder_vs_nlohmann", "1", ours / theirs);
      add_rate("nlohmann_dump_only", time_nlohmann_dump_only(samples_, sizes_["nlohmann_dump_records"]),
               sizes_["nlohmann_dump_records"]);
    }
    if (sink_error_.empty()) {
      uint64_t written = 0;
      const Timing timing = time_file_sink(samples_, sizes_["file_sink_records"], sink_path_, &written);
      if (written == 0) sink_error_ = sink_path_ + ": cannot write";
      else add_step("file_sink", timing, written, "ns/record");
    }
    // Figure 4.
    size_t windows = 0;
    const Timing replay = time_replay_trace(plan_.algo, trace_, kReplayRate_Hz, &windows);
    add("replay_hour_s", "s", replay.wall_s);
    add("replay_hour_cpu_s", "s", replay.cpu_s);
    sizes_["replay_windows"] = windows;
    if (csv_error_.empty()) {
      int code = 0;
      std::string message;
      const Timing csv = time_run_replay(plan_.algo, csv_path_, &code, &message);
      if (code != 0) {
        csv_error_ = "run_replay exited " + std::to_string(code) + ": " + message;
      } else {
        add("replay_hour_csv_s", "s", csv.wall_s);
        add("replay_hour_csv_cpu_s", "s", csv.cpu_s);
      }
    }
  }

  /// Figure 5: the protocol, once (it takes seconds, not milliseconds).
  void protocol_run() {
    const char* names[] = {"protocol_session1_s", "protocol_session1_cpu_s", "protocol_session1_speedup"};
    const auto skip = [&](const std::string& why) {
      for (const char* name : names) q_[name].error = why;
    };
    if (plan_.quick) return skip("not run with --quick (a whole protocol takes about 10 s)");
    if (plan_.exoctl.empty()) return skip("no exoctl beside exoctl_bench");
    const ProtocolRun run = time_protocol_run(
        plan_.exoctl, {"--fast", "--seed", std::to_string(scenario_.seed), "--script", plan_.protocol},
        temp_path("_protocol.ndjson"));
    if (!run.error.empty()) return skip(run.error);
    add(names[0], "s", run.wall_s);
    add(names[1], "s", run.cpu_s);
    add(names[2], "1", run.simulated_s / run.wall_s);
    sizes_["protocol_records"] = run.records;
    sizes_["protocol_bytes"] = run.file_bytes;
    sizes_["protocol_simulated_s"] = static_cast<uint64_t>(std::llround(run.simulated_s));
  }

  /// Marks the figures that could not be measured, with why.
  void finish() {
    const auto abort = [&](std::initializer_list<const char*> names, const std::string& error) {
      if (error.empty()) return;
      for (const char* name : names) q_[name].error = error;
    };
    abort({"loop_steps_per_s", "loop_telemetry_steps_per_s", "fast_vs_kernel.hpulse", "fast_telemetry_vs_off",
           "loop_thread_cpu_ns_per_step", "empty_loop_thread_cpu_ns_per_step", "writer_thread_cpu_ns_per_record"},
          loop_error_);
    abort({"flexos_kernel_ns_per_step", "flexos_kernel_steps_per_s", "flexos_kernel_cpu_ns_per_step",
           "flexos_device_step_ns", "flexos_device_step_cpu_ns", "flexos_control_step_vs_kernel",
           "flexos_device_fill_ns", "flexos_device_fill_cpu_ns", "flexos_device_update_ns",
           "flexos_device_update_cpu_ns", "flexos_sim_read_write_ns", "flexos_sim_read_write_cpu_ns"},
          flexos_error_);
    abort({"flexos_loop_steps_per_s", "flexos_loop_telemetry_steps_per_s", "fast_vs_kernel.flexos",
           "fast_telemetry_vs_off.flexos", "flexos_loop_thread_cpu_ns_per_step",
           "flexos_loop_telemetry_thread_cpu_ns_per_step", "flexos_writer_thread_cpu_ns_per_record",
           "flexos_telemetry_bytes_per_record"},
          flexos_error_.empty() ? flexos_loop_error_ : flexos_error_);
    abort({"encoder_records_per_s", "nlohmann_records_per_s", "encoder_vs_nlohmann"}, round_trip_);
    abort({"file_sink_ns", "file_sink_cpu_ns"}, sink_error_);
    abort({"replay_hour_csv_s", "replay_hour_csv_cpu_s"}, csv_error_);
  }

 private:
  void add(const std::string& name, const std::string& unit, double value) {
    Quantity& quantity = q_[name];
    quantity.unit = unit;
    quantity.series.add(value);
  }

  /// NAME_ns and NAME_cpu_ns per item; returns the wall time per item, ns.
  double add_step(const std::string& name, const Timing& timing, uint64_t count,
                  const std::string& unit = "ns/step") {
    const double wall_ns = per(timing.wall_s * 1e9, count);
    add(name + "_ns", unit, wall_ns);
    add(name + "_cpu_ns", unit, per(timing.cpu_s * 1e9, count));
    return wall_ns;
  }

  /// NAME_records_per_s (wall) and NAME_cpu_ns (per record); returns the rate.
  double add_rate(const std::string& name, const Timing& timing, uint64_t records) {
    const double rate = static_cast<double>(records) / timing.wall_s;
    add(name + "_records_per_s", "records/s", rate);
    add(name + "_cpu_ns", "ns/record", per(timing.cpu_s * 1e9, records));
    return rate;
  }

  void loops(double kernel_ns) {
    if (!loop_error_.empty()) return;
    const uint64_t off_ticks = sizes_["loop_ticks"];
    const uint64_t empty_ticks = sizes_["empty_loop_ticks"];
    const uint64_t on_ticks = sizes_["loop_telemetry_ticks"];
    const LoopRun off = time_fast_loop(profile_, scenario_, off_ticks, "");
    const LoopRun empty = time_empty_loop(profile_, empty_ticks);
    const LoopRun on = time_fast_loop(profile_, scenario_, on_ticks, telemetry_path_);
    for (const LoopRun* run : {&off, &empty, &on}) {
      if (!run->error.empty()) {
        loop_error_ = run->error;
        return;
      }
    }
    const double off_sps = static_cast<double>(off_ticks) / off.seconds;
    const double on_sps = static_cast<double>(on_ticks) / on.seconds;
    add("loop_steps_per_s", "steps/s", off_sps);
    add("loop_telemetry_steps_per_s", "steps/s", on_sps);
    add("fast_vs_kernel.hpulse", "1", off_sps * kernel_ns / 1e9);
    add("fast_telemetry_vs_off", "1", on_sps / off_sps);
    const double loop_cpu_ns = per(off.loop_thread.on_cpu_ns, off_ticks);
    add("loop_thread_cpu_ns_per_step", "ns/step", loop_cpu_ns);
    add("loop_thread_runqueue_wait_ns_per_step", "ns/step", per(off.loop_thread.waiting_ns, off_ticks));
    add("empty_loop_ns_per_step", "ns/step", empty.seconds * 1e9 / static_cast<double>(empty_ticks));
    add("empty_loop_thread_cpu_ns_per_step", "ns/step", per(empty.loop_thread.on_cpu_ns, empty_ticks));
    add("loop_telemetry_thread_cpu_ns_per_step", "ns/step", per(on.loop_thread.on_cpu_ns, on_ticks));
    add("writer_thread_cpu_ns_per_record", "ns/record", per(on.writer_thread.on_cpu_ns, on_ticks));
    add("writer_thread_runqueue_wait_ns_per_record", "ns/record", per(on.writer_thread.waiting_ns, on_ticks));
    add("writer_thread_busy_fraction", "1",
        (on.writer_thread.on_cpu_ns + on.writer_thread.waiting_ns) / (on.seconds * 1e9));
    if (on.records_written > 0)
      add("telemetry_bytes_per_record", "bytes", per(static_cast<double>(on.file_bytes), on.records_written));
    sizes_["loop_dropped"] += off.dropped + empty.dropped + on.dropped;
  }

  /// Work sizes of the Flexos figures (the same targets as H-PULSE's).
  void calibrate_flexos(const Targets& t) {
    const Profile& p = *plan_.flexos_profile;
    const Scenario& s = scenario_;
    sizes_["flexos_kernel_steps"] =
        calibrate([&](uint64_t n) { return time_flexos_kernel(p, s, n).wall_s; }, 1 << 14, t.main_s);
    sizes_["flexos_device_steps"] =
        calibrate([&](uint64_t n) { return time_device_step(p, s, n).wall_s; }, 1 << 12, t.main_s);
    sizes_["flexos_part_steps"] =
        calibrate([&](uint64_t n) { return time_device_update(p, s, n).wall_s; }, 1 << 12, t.part_s);
    const auto loop_seconds = [&](const LoopRun& run) {
      if (!run.error.empty()) flexos_loop_error_ = run.error;
      return run.error.empty() ? run.seconds : kFailed_s;
    };
    sizes_["flexos_loop_ticks"] =
        calibrate([&](uint64_t n) { return loop_seconds(time_fast_loop(p, s, n, "")); }, 1 << 14, t.main_s);
    sizes_["flexos_loop_telemetry_ticks"] = calibrate(
        [&](uint64_t n) { return loop_seconds(time_fast_loop(p, s, n, telemetry_path_)); }, 1 << 12, t.main_s);
  }

  /// Figure 4 for Flexos, side by side: its kernel, device step (and fill), the loops,
  /// then the parts.
  void flexos_repetition() {
    const Profile& p = *plan_.flexos_profile;
    const uint64_t kernel_steps = sizes_["flexos_kernel_steps"];
    const Timing kernel = time_flexos_kernel(p, scenario_, kernel_steps);
    const double kernel_ns = per(kernel.wall_s * 1e9, kernel_steps);
    add("flexos_kernel_ns_per_step", "ns/step", kernel_ns);
    add("flexos_kernel_steps_per_s", "steps/s", 1e9 / kernel_ns);
    add("flexos_kernel_cpu_ns_per_step", "ns/step", per(kernel.cpu_s * 1e9, kernel_steps));
    const uint64_t device_steps = sizes_["flexos_device_steps"];
    const double device_ns = add_step("flexos_device_step", time_device_step(p, scenario_, device_steps), device_steps);
    add("flexos_control_step_vs_kernel", "1", kernel_ns / device_ns);
    const uint64_t parts = sizes_["flexos_part_steps"];
    add_step("flexos_device_fill", time_device_fill(p, scenario_, parts), parts);
    flexos_loops(p, kernel_ns);
    add_step("flexos_device_update", time_device_update(p, scenario_, parts), parts);
    add_step("flexos_sim_read_write", time_sim(p, scenario_, parts), parts);
  }

  void flexos_loops(const Profile& p, double kernel_ns) {
    if (!flexos_loop_error_.empty()) return;
    const uint64_t off_ticks = sizes_["flexos_loop_ticks"];
    const uint64_t on_ticks = sizes_["flexos_loop_telemetry_ticks"];
    const LoopRun off = time_fast_loop(p, scenario_, off_ticks, "");
    const LoopRun on = time_fast_loop(p, scenario_, on_ticks, telemetry_path_);
    for (const LoopRun* run : {&off, &on}) {
      if (!run->error.empty()) {
        flexos_loop_error_ = run->error;
        return;
      }
    }
    const double off_sps = static_cast<double>(off_ticks) / off.seconds;
    const double on_sps = static_cast<double>(on_ticks) / on.seconds;
    add("flexos_loop_steps_per_s", "steps/s", off_sps);
    add("flexos_loop_telemetry_steps_per_s", "steps/s", on_sps);
    add("fast_vs_kernel.flexos", "1", off_sps * kernel_ns / 1e9);
    add("fast_telemetry_vs_off.flexos", "1", on_sps / off_sps);
    add("flexos_loop_thread_cpu_ns_per_step", "ns/step", per(off.loop_thread.on_cpu_ns, off_ticks));
    add("flexos_loop_telemetry_thread_cpu_ns_per_step", "ns/step", per(on.loop_thread.on_cpu_ns, on_ticks));
    add("flexos_writer_thread_cpu_ns_per_record", "ns/record", per(on.writer_thread.on_cpu_ns, on_ticks));
    if (on.records_written > 0)
      add("flexos_telemetry_bytes_per_record", "bytes", per(static_cast<double>(on.file_bytes), on.records_written));
    sizes_["loop_dropped"] += off.dropped + on.dropped;
  }

  const Plan& plan_;
  const Profile& profile_;
  const Scenario& scenario_;
  std::map<std::string, uint64_t>& sizes_;
  std::map<std::string, Quantity>& q_;
  const std::string telemetry_path_, csv_path_, sink_path_;
  const std::vector<Sample> samples_;
  const Trace trace_;
  std::string round_trip_, csv_error_, sink_error_, loop_error_;
  std::string flexos_error_;       ///< why no Flexos figure can be measured ("" when they can)
  std::string flexos_loop_error_;  ///< why the Flexos loop figures failed
};

}  // namespace

void measure(const Plan& plan, Results* results, const std::function<void(const std::string&)>& progress) {
  Run run(plan, results);
  progress("calibrating");
  run.calibrate_all();
  for (int r = 0; r < plan.runs; ++r) {
    progress("repetition " + std::to_string(r + 1) + " of " + std::to_string(plan.runs));
    run.repetition();
  }
  progress("protocol run");
  run.protocol_run();
  run.finish();
}

}  // namespace exo::bench
