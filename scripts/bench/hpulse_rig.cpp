#include "scripts/bench/hpulse_rig.hpp"

#include "runtime/rig_config.hpp"

namespace exo::bench {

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
