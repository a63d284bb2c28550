#include "scripts/bench/hpulse_rig.hpp"

#include <cmath>

#include "runtime/rig_config.hpp"
#include "src/telemetry/ndjson_encoder.hpp"

namespace exo::bench {
namespace {

/// Flexos: pause between the end of the IMU calibration and the scenario, s (a
/// margin: the calibration's result is there one tick after its averaging time).
constexpr double kAfterCalibration_s = 0.5;

bool is_flexos(const Profile& profile) { return profile.device == "flexos"; }

}  // namespace

Status HpulseRig::configure(const Profile& profile) {
  if (Status s = configure_rig(profile, &device, &hal, &params, &runtime); !s) return s;
  dt_s = 1.0 / profile.value("loop.rate_Hz");
  return Status::Ok();
}

void HpulseRig::apply_scenario(const Scenario& scenario) {
  hal.apply(sine_command(scenario));
  device.apply(enable_command());
  device.apply(adaptive_mode_command());
}

Result<std::unique_ptr<SimulatedRig>> make_configured_rig(const Profile& profile, uint64_t seed) {
  std::unique_ptr<SimulatedRig> rig = make_simulated_rig(profile.device, seed);
  if (Status s = rig->configure(profile); !s) return s;
  return rig;
}

LoopCommand enable_command() {
  LoopCommand command;
  command.kind = CommandKind::kEnable;
  command.flag = true;
  return command;
}

LoopCommand sine_command(const Scenario& scenario) {
  LoopCommand command;
  command.kind = CommandKind::kSimSine;
  command.arms = ArmMask::both();
  command.a = scenario.mean_deg;
  command.b = scenario.amplitude_deg;
  command.c = scenario.period_s;
  return command;
}

LoopCommand adaptive_mode_command() {
  LoopCommand command;
  command.kind = CommandKind::kSetMode;
  command.mode = Mode::kAdaptive;
  return command;
}

LoopCommand calibrate_imu_command() {
  LoopCommand command;
  command.kind = CommandKind::kCalibrateImu;
  command.value = 0;  // not positive: the profile's calibration.seconds
  return command;
}

uint64_t scenario_start_tick(const Profile& profile) {
  if (!is_flexos(profile)) return 0;
  const double seconds = profile.value("calibration.seconds") + kAfterCalibration_s;
  return static_cast<uint64_t>(std::llround(seconds * profile.value("loop.rate_Hz")));
}

std::vector<LoopCommand> scenario_commands(const Profile& profile, const Scenario& scenario) {
  std::vector<LoopCommand> commands;
  if (is_flexos(profile)) commands.push_back(calibrate_imu_command());
  const uint64_t start_tick = scenario_start_tick(profile);
  for (LoopCommand command : {sine_command(scenario), enable_command(), adaptive_mode_command()}) {
    command.apply_tick = start_tick;
    commands.push_back(command);
  }
  return commands;
}

void apply_directly(const LoopCommand& command, Device* device, Hal* hal) {
  switch (command.kind) {
    case CommandKind::kSimHold:
    case CommandKind::kSimSine:
    case CommandKind::kSimTrace:
    case CommandKind::kSimNoise:
    case CommandKind::kSimTrunk:
    case CommandKind::kSimLoad:
    case CommandKind::kSimWorn:
    case CommandKind::kSimFault:
      hal->apply(command);
      break;
    default:
      device->apply(command);
      break;
  }
}

uint32_t device_sample_fields(const Profile& profile) {
  return is_flexos(profile) ? (kFlexosSampleFields | kFieldLevelCmd) : kHpulseSampleFields;
}

LoopOptions fast_loop_options(const Profile& profile) {
  LoopOptions options;
  options.rate_Hz = profile.value("loop.rate_Hz");
  options.simulated_clock = true;
  options.overrun_policy = OverrunPolicy::kCatchUp;
  options.want_fifo = false;
  options.want_mlock = false;
  // Supervised, as the program runs it (the shipped profile's thresholds).
  if (Result<SafetyConfig> safety = safety_config_from_profile(profile); safety.ok()) options.safety = safety.value();
  return options;
}

}  // namespace exo::bench
