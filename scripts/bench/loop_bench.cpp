#include "scripts/bench/loop_bench.hpp"

#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "exo/version.hpp"
#include "runtime/control_loop.hpp"
#include "runtime/telemetry_writer.hpp"
#include "scripts/bench/bench_stats.hpp"
#include "src/telemetry/recording_header.hpp"
#include "src/telemetry/sink.hpp"

namespace exo::bench {
namespace {

/// Ticks run before the timed part, in telemetry ring capacities: past the first
/// closed window, and with telemetry, long enough for the writer's buffers to reach
/// the size of a full drain pass.
constexpr uint64_t kWarmupRings = 2;
/// Poll period while the writer catches up.
constexpr auto kPoll = std::chrono::milliseconds(1);

SchedTimes minus(const SchedTimes& later, const SchedTimes& earlier) {
  return {later.on_cpu_ns - earlier.on_cpu_ns, later.waiting_ns - earlier.waiting_ns};
}

class EmptyDevice final : public Device {
 public:
  const char* name() const noexcept override { return "empty"; }
  Status configure(const Profile& /*profile*/, ParamTable* /*params*/) override { return Status::Ok(); }
  ActuatorCommand update(const SensorFrame& /*in*/, uint64_t /*tick*/, double /*dt_s*/,
                         RecordSink& /*records*/) noexcept override {
    return {};
  }
  void apply(const LoopCommand& /*command*/) noexcept override {}
  void param_changed(int /*param_index*/) noexcept override {}
  void fill(Sample* /*sample*/) const noexcept override {}
  bool enabled() const noexcept override { return false; }
};

class EmptyHal final : public Hal {
 public:
  Status configure(const Profile& /*profile*/, ParamTable* /*params*/) override { return Status::Ok(); }
  void read(SensorFrame* /*frame*/) noexcept override {}
  void write(const ActuatorCommand& /*command*/) noexcept override {}
  void apply(const LoopCommand& /*command*/) noexcept override {}
  void param_changed(int /*param_index*/) noexcept override {}
  bool is_simulated() const noexcept override { return true; }
  void emergency_stop() noexcept override {}
  void release_emergency_stop() noexcept override {}
};

/// Why the loop's device is not assisting as the scenario has it ("" when it is).
std::string not_assisting(const LoopStatus& status, const Profile& profile) {
  if (status.safety.state != SafetyState::kEnabled)
    return "after the warm-up the supervisor's state is " + std::string(safety_state_name(status.safety.state)) +
           ", not enabled";
  if (status.sample.mode != Mode::kAdaptive) return "after the warm-up the device is not in adaptive mode";
  if (profile.device != "flexos") return "";
  if (!status.sample.flexos.calibrated)
    return std::string("the IMU calibration failed: ") + status.sample.flexos.calibration_result.data();
  for (const ArmSample& arm : status.sample.arm)
    if (!arm.enabled) return "after the warm-up a Flexos motor is off";
  return "";
}

/// One timed run of a configured device and backend (see time_fast_loop); `commands`
/// are queued before the start, `fields` is the stream's field mask; `check` (the
/// real devices): the device must be assisting after the warm-up.
LoopRun run_loop(Device& device, Hal& hal, const ParamTable& params, const Profile& profile,
                 const std::vector<LoopCommand>& commands, uint32_t fields, uint64_t seed, bool check,
                 uint64_t ticks, const std::string& telemetry_path) {
  LoopRun run;
  const LoopOptions options = fast_loop_options(profile);
  const uint64_t warmup_ticks = kWarmupRings * options.ring_capacity;
  ControlLoop loop(device, hal, params, options);
  TelemetryWriter writer(loop.ring(), loop.dropped(), options.rate_Hz);
  const bool telemetry = !telemetry_path.empty();
  if (telemetry) {
    Result<std::unique_ptr<FileSink>> file = FileSink::open(telemetry_path);
    if (!file.ok()) {
      run.error = file.status().message();
      return run;
    }
    StreamConfig config;
    config.rate_Hz = options.rate_Hz;
    config.fields = fields;
    RecordingHeader header;
    header.version = kVersion;
    header.device = device.name();
    header.loop_rate_Hz = options.rate_Hz;
    header.rate_Hz = config.rate_Hz;
    header.fields = config.fields;
    header.profile = &profile;
    header.seed = seed;
    loop.want_samples(true);
    if (writer.add_stream(std::move(file.value()), config, encode_header(header)) == 0) {
      run.error = "telemetry stream refused";
      return run;
    }
  }
  for (const LoopCommand& command : commands) {
    if (!loop.enqueue(command)) {
      run.error = "command queue full";
      return run;
    }
  }

  const std::set<long> before_writer = thread_ids();
  writer.start();
  const std::set<long> before_loop = thread_ids();
  loop.start();
  const long writer_tid = new_thread(before_writer, before_loop);
  // The loop starts its watchdog's thread too: find its own by name.
  const long loop_tid = thread_named(thread_ids(), kLoopThreadName);
  loop.set_horizon(warmup_ticks);
  loop.wait_completed(warmup_ticks);
  // The writer has written `samples` sample lines (and the header); window records
  // count too, so this may end a few samples early.
  const auto wait_for_writer = [&](uint64_t samples) {
    while (telemetry) {
      const StreamInfo stream = writer.list().front();
      if (stream.records_written >= 1 + samples || stream.stopped) return;
      std::this_thread::sleep_for(kPoll);
    }
  };
  wait_for_writer(warmup_ticks);
  if (check) run.error = not_assisting(loop.status(), profile);
  const bool timed = run.error.empty();
  double start_s = 0;
  if (timed) {
    const SchedTimes loop_start = sched_times(loop_tid);
    const SchedTimes writer_start = sched_times(writer_tid);
    start_s = now_s();
    loop.set_horizon(warmup_ticks + ticks);
    loop.wait_completed(warmup_ticks + ticks);
    run.loop_thread = minus(sched_times(loop_tid), loop_start);
    wait_for_writer(warmup_ticks + ticks);
    run.writer_thread = minus(sched_times(writer_tid), writer_start);
  }
  loop.stop();
  writer.stop();
  if (timed) {
    run.seconds = now_s() - start_s;
    if (loop.completed() < warmup_ticks + ticks) run.error = "the loop stopped early";
  }
  run.dropped = loop.dropped().load();
  if (telemetry) {
    const StreamInfo stream = writer.list().front();
    run.records_written = stream.records_written;
    if (stream.failed) run.error = stream.message;
    std::error_code ec;
    run.file_bytes = std::filesystem::file_size(telemetry_path, ec);
    std::filesystem::remove(telemetry_path, ec);
  }
  return run;
}

}  // namespace

LoopRun time_fast_loop(const Profile& profile, const Scenario& scenario, uint64_t ticks,
                       const std::string& telemetry_path) {
  Result<std::unique_ptr<SimulatedRig>> rig = make_configured_rig(profile, scenario.seed);
  if (!rig.ok()) {
    LoopRun failed;
    failed.error = rig.status().message();
    return failed;
  }
  SimulatedRig& r = *rig.value();
  return run_loop(*r.device, *r.hal, r.params, profile, scenario_commands(profile, scenario),
                  device_sample_fields(profile), scenario.seed, true, ticks, telemetry_path);
}

LoopRun time_empty_loop(const Profile& profile, uint64_t ticks) {
  EmptyDevice device;
  EmptyHal hal;
  const ParamTable params;
  return run_loop(device, hal, params, profile, {}, 0, Scenario{}.seed, false, ticks, "");
}

}  // namespace exo::bench
