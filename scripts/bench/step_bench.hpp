#pragma once
/// \file
/// Figure 4's control step and its breakdown: time per step of the hand-written
/// kernels, of the real device + simulator of the profile's device (read, update,
/// write), and of their parts. Each call builds its own rig from the profile, warms it
/// up untimed (the scenario running, windows closing), then times `steps` steps on the
/// calling thread.
#include <cstdint>

#include "scripts/bench/bench_stats.hpp"
#include "scripts/bench/hpulse_rig.hpp"
#include "src/config/profile.hpp"

namespace exo::bench {

/// PlantKernel::run(steps) (the H-PULSE profile).
Timing time_kernel(const Profile& profile, const Scenario& scenario, uint64_t steps);
/// FlexosKernel::run(steps) (the Flexos profile).
Timing time_flexos_kernel(const Profile& profile, const Scenario& scenario, uint64_t steps);
/// hal.read, device.update, hal.write per step, through the Device and Hal interfaces
/// as the loop calls them.
Timing time_device_step(const Profile& profile, const Scenario& scenario, uint64_t steps);
/// device.update alone, on frames recorded from the simulator beforehand.
Timing time_device_update(const Profile& profile, const Scenario& scenario, uint64_t steps);
/// hal.read + hal.write alone, the warm-up's last actuator command held.
Timing time_sim(const Profile& profile, const Scenario& scenario, uint64_t steps);
/// device.fill (the loop fills a sample every tick, telemetry or not).
Timing time_device_fill(const Profile& profile, const Scenario& scenario, uint64_t steps);

}  // namespace exo::bench
