#pragma once
/// \file
/// The benchmark's rigs and scenario. A rig is a device and its simulator configured
/// from a profile the way exoctl's composition root (src/app/main.cpp, run_console)
/// does it: HpulseRig for H-PULSE alone, make_configured_rig for the device the
/// profile names. The scenario: both arms swinging on a sine, the device enabled in
/// adaptive mode; on Flexos after an IMU calibration, as a session starts.
#include <cstdint>
#include <memory>
#include <vector>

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

/// The device `profile.device` names ("hpulse" or "flexos") and its simulator, made by
/// make_simulated_rig and configured from the profile, as the program does.
Result<std::unique_ptr<SimulatedRig>> make_configured_rig(const Profile& profile, uint64_t seed);

/// The scenario as loop commands due at tick 0 (sine first, then the mode).
LoopCommand sine_command(const Scenario& scenario);
LoopCommand adaptive_mode_command();
LoopCommand enable_command();
/// Flexos: an IMU calibration over the profile's `calibration.seconds`.
LoopCommand calibrate_imu_command();

/// Tick at which the scenario starts (the sine, the enable, the mode): 0 on H-PULSE;
/// on Flexos after the calibration that starts at tick 0 (`calibration.seconds`) and a
/// pause, the subject standing still, upright, arms down meanwhile (as the simulator
/// starts).
uint64_t scenario_start_tick(const Profile& profile);
/// The scenario's commands with their apply ticks, in order: on Flexos the
/// calibration at tick 0, then (both devices) sine, enable and adaptive mode at
/// scenario_start_tick().
std::vector<LoopCommand> scenario_commands(const Profile& profile, const Scenario& scenario);
/// Applies a command without a loop or supervisor, where the loop sends it: the
/// simulator's commands (kSim*) to the backend, the others to the device.
void apply_directly(const LoopCommand& command, Device* device, Hal* hal);

/// The sample fields `telemetry start` writes by default for the profile's device
/// (commands/cmd_telemetry.cpp): kHpulseSampleFields, or kFlexosSampleFields with
/// level_cmd.
uint32_t device_sample_fields(const Profile& profile);

/// Loop options of `exoctl --fast` (main.cpp): simulated clock, catch-up policy, no
/// SCHED_FIFO, no mlockall.
LoopOptions fast_loop_options(const Profile& profile);

}  // namespace exo::bench
