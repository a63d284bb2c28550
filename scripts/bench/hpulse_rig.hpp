#pragma once
/// \file
/// The H-PULSE device and simulator configured from a profile the way exoctl's
/// composition root (src/app/main.cpp, run_console) does it, and the benchmark's
/// scenario: both arms swinging on a sine, the device in adaptive mode.
#include <cstdint>

#include "runtime/control_loop.hpp"
#include "runtime/rig_config.hpp"
#include "src/config/param_table.hpp"
#include "src/config/profile.hpp"
#include "src/devices/device_command.hpp"
#include "src/devices/hpulse/hpulse_device.hpp"
#include "src/hal/sim/sim_hal.hpp"

namespace exo::bench {

/// What the simulated subject does during every measurement (benchmark inputs, not
/// device constants).
struct Scenario {
  double mean_deg = 90;       ///< centre of the swing, deg
  double amplitude_deg = 40;  ///< half the swing, deg
  double period_s = 3;        ///< period of the swing, s
  uint64_t seed = 1;          ///< simulator seed
};

/// A configured device, simulator and parameter table. Stays where it was built (the
/// table points into the device and the simulator).
struct HpulseRig {
  HpulseDevice device;
  SimHal hal;
  ParamTable params;
  RuntimeParams runtime;      ///< the runtime's own keys
  double dt_s = 0;            ///< loop period, s

  explicit HpulseRig(uint64_t seed) : hal(seed) {}
  HpulseRig(const HpulseRig&) = delete;
  HpulseRig& operator=(const HpulseRig&) = delete;

  /// configure_rig(), as the program does.
  Status configure(const Profile& profile);
  /// Applies the scenario directly (no loop): sine on both arms, adaptive mode.
  void apply_scenario(const Scenario& scenario);
};

/// The scenario as loop commands due at tick 0 (sine first, then the mode).
LoopCommand sine_command(const Scenario& scenario);
LoopCommand adaptive_mode_command();
LoopCommand enable_command();

/// Loop options of `exoctl --fast` (main.cpp): simulated clock, catch-up policy, no
/// SCHED_FIFO, no mlockall.
LoopOptions fast_loop_options(const Profile& profile);

}  // namespace exo::bench
