#pragma once
/// \file
/// Configuring a device and its hardware backend from one profile, the one way the
/// program and its benchmarks do it: the device registers its keys, then the backend,
/// then the runtime's own, and every key is bound once with none unknown. Not real-time.
#include <memory>
#include <string>

#include "src/config/param_table.hpp"
#include "src/config/profile.hpp"
#include "src/devices/device.hpp"
#include "src/hal/hal.hpp"
#include "src/safety/safety_config.hpp"

namespace exo {

/// Keys the runtime and the console read themselves (owner kRuntimeOwner).
struct RuntimeParams {
  /// loop.command_lead_s: how far ahead of the loop a script's commands are stamped, s.
  double command_lead_s = 0;
  /// The population the `subject` command draws a simulated subject's build from when
  /// the protocol gives none (keys `subject.height_mean_m`, `subject.height_sd_m`, and
  /// either `subject.mass_mean_kg` / `subject.mass_sd_kg` or `subject.bmi_mean_kg_m2` /
  /// `subject.bmi_sd_kg_m2`, each optional, live). The console reads them from the
  /// profile in force; they are bound here so that the profile may hold them.
  double population[6] = {};
  /// The safety supervisor's thresholds (`safety.*` and the device keys it reads);
  /// complete and validated after configure_rig.
  SafetyConfig safety;
  /// Registers command_lead_s, those population keys the profile has, and the
  /// device's `safety.*` keys.
  void register_in(const Profile& profile, ParamTable* params);
};

/// device.configure, hal.configure, runtime keys, bind, then the safety config's
/// cross-key checks. On error the pieces must be discarded (some may be configured).
Status configure_rig(const Profile& profile, Device* device, Hal* hal, ParamTable* params, RuntimeParams* runtime);

/// A device and its simulated hardware, configured from one profile (configure_rig).
/// Stays where it was made (bound parameters point into it).
struct SimulatedRig {
  std::unique_ptr<Device> device;
  std::unique_ptr<Hal> hal;
  RuntimeParams runtime;
  ParamTable params;

  Status configure(const Profile& profile) {
    return configure_rig(profile, device.get(), hal.get(), &params, &runtime);
  }
};

/// An unconfigured rig for "hpulse" or "flexos" (anything else: H-PULSE); `seed`
/// drives the simulator. Not real-time.
std::unique_ptr<SimulatedRig> make_simulated_rig(const std::string& device, uint64_t seed);

}  // namespace exo
