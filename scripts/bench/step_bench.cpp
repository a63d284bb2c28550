#include "scripts/bench/step_bench.hpp"

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "scripts/bench/bench_stats.hpp"
#include "scripts/bench/flexos_kernel.hpp"
#include "scripts/bench/plant_kernel.hpp"

namespace exo::bench {
namespace {

/// Ticks run untimed before a measurement: past the first closed window.
constexpr uint64_t kWarmupTicks = 20'000;
/// Frames recorded for time_device_update (replayed cyclically).
constexpr size_t kRecordedFrames = 4096;

/// Counts the records a device pushes, as the loop's ring would take them.
class CountingSink final : public RecordSink {
 public:
  void push(const Record& record) noexcept override { count_ += record.kind == RecordKind::kWindow ? 1 : 0; }
  uint64_t count() const { return count_; }

 private:
  uint64_t count_ = 0;
};

/// A rig configured and running the scenario; the profile was checked before, so a
/// failure here is a broken benchmark.
struct Prepared {
  std::unique_ptr<SimulatedRig> rig;
  Device* device = nullptr;
  Hal* hal = nullptr;
  double dt_s = 0;
  CountingSink sink;
  uint64_t tick = 0;
  ActuatorCommand last_command;
  std::vector<LoopCommand> commands;  ///< the scenario, applied in warm_up() at their ticks
  size_t next_command = 0;

  Prepared(const Profile& profile, const Scenario& scenario) : commands(scenario_commands(profile, scenario)) {
    Result<std::unique_ptr<SimulatedRig>> made = make_configured_rig(profile, scenario.seed);
    if (!made.ok()) {
      std::fprintf(stderr, "exoctl_bench: %s\n", made.status().message().c_str());
      std::exit(1);
    }
    rig = std::move(made.value());
    device = rig->device.get();
    hal = rig->hal.get();
    dt_s = 1.0 / profile.value("loop.rate_Hz");
  }

  /// One loop body without the loop: read, update, write. Returns the first arm's
  /// actuator command (spindle target, mm, or motor torque, N·m).
  double step() {
    SensorFrame frame;
    hal->read(&frame);
    last_command = device->update(frame, tick++, dt_s, sink);
    hal->write(last_command);
    return last_command.arm[0].spindle_target_mm + last_command.arm[0].motor_torque_Nm;
  }

  void warm_up() {
    double sum = 0;
    for (uint64_t i = 0; i < kWarmupTicks; ++i) {
      for (; next_command < commands.size() && commands[next_command].apply_tick <= tick; ++next_command)
        apply_directly(commands[next_command], device, hal);
      sum += step();
    }
    if (next_command < commands.size()) {
      std::fprintf(stderr, "exoctl_bench: the scenario does not fit in the warm-up\n");
      std::exit(1);
    }
    escape(sum);
  }
};

/// A kernel's `steps` after a warm-up.
template <class Kernel>
Timing time_kernel_steps(const Profile& profile, const Scenario& scenario, uint64_t steps) {
  Kernel kernel(profile, scenario);
  escape(kernel.run(kWarmupTicks));
  const Stopwatch watch;
  escape(kernel.run(steps));
  return watch.elapsed();
}

}  // namespace

Timing time_kernel(const Profile& profile, const Scenario& scenario, uint64_t steps) {
  return time_kernel_steps<PlantKernel>(profile, scenario, steps);
}

Timing time_flexos_kernel(const Profile& profile, const Scenario& scenario, uint64_t steps) {
  return time_kernel_steps<FlexosKernel>(profile, scenario, steps);
}

Timing time_device_step(const Profile& profile, const Scenario& scenario, uint64_t steps) {
  Prepared prepared(profile, scenario);
  prepared.warm_up();
  double sum = 0;
  const Stopwatch watch;
  for (uint64_t i = 0; i < steps; ++i) sum += prepared.step();
  const Timing elapsed = watch.elapsed();
  escape(sum + static_cast<double>(prepared.sink.count()));
  return elapsed;
}

Timing time_device_update(const Profile& profile, const Scenario& scenario, uint64_t steps) {
  Prepared prepared(profile, scenario);
  prepared.warm_up();
  std::vector<SensorFrame> frames(kRecordedFrames);
  for (SensorFrame& frame : frames) {
    prepared.hal->read(&frame);
    prepared.hal->write(prepared.last_command);
  }
  Device& device = *prepared.device;
  uint64_t tick = prepared.tick;
  double sum = 0;
  const Stopwatch watch;
  for (uint64_t i = 0; i < steps; ++i, ++tick) {
    const ActuatorCommand command = device.update(frames[i % kRecordedFrames], tick, prepared.dt_s, prepared.sink);
    sum += command.arm[0].spindle_target_mm + command.arm[0].motor_torque_Nm;
  }
  const Timing elapsed = watch.elapsed();
  escape(sum);
  return elapsed;
}

Timing time_sim(const Profile& profile, const Scenario& scenario, uint64_t steps) {
  Prepared prepared(profile, scenario);
  prepared.warm_up();
  Hal& hal = *prepared.hal;
  const ActuatorCommand command = prepared.last_command;
  SensorFrame frame;
  double sum = 0;
  const Stopwatch watch;
  for (uint64_t i = 0; i < steps; ++i) {
    hal.read(&frame);
    hal.write(command);
    sum += frame.arm[0].theta_deg + frame.arm[0].imu_q_deg;
  }
  const Timing elapsed = watch.elapsed();
  escape(sum);
  return elapsed;
}

Timing time_device_fill(const Profile& profile, const Scenario& scenario, uint64_t steps) {
  Prepared prepared(profile, scenario);
  prepared.warm_up();
  const Device& device = *prepared.device;
  Sample sample;
  double sum = 0;
  const Stopwatch watch;
  for (uint64_t i = 0; i < steps; ++i) {
    device.fill(&sample);
    sum += sample.arm[0].tau_Nm + sample.arm[0].tau_m_Nm;
  }
  const Timing elapsed = watch.elapsed();
  escape(sum);
  return elapsed;
}

}  // namespace exo::bench
