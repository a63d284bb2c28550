#pragma once
/// \file
/// The simulated H-PULSE hardware's constants and the profile keys they come from.
///
/// Keys the simulator binds (owner kHalOwner): `spindle.speed_mm_per_s`,
/// `spindle.accel_mm_per_s2`, `spindle.position_gain_1_per_s`,
/// `spindle.encoder_resolution_mm`, `spindle.quick_stop_mm_per_s2`,
/// `spindle.switch_band_mm`, `sensor.*`, `subject.*`. It also reads
/// `loop.rate_Hz` and `spindle.range_mm`, which the device binds (a key is bound once
/// per ParamTable): both are not live, so the simulator's copies stay right.
///
/// For the subject's effort it also needs the arm model (`arm.*`, `subject.mass_kg`,
/// `subject.height_m`) and the spring (`spring.peak_torque_min_Nm`,
/// `spring.peak_torque_max_Nm`, live, and the table `spring.shape`, read): SimHal
/// binds those keys or follows the device's bindings (see effort_params.hpp).
#include "src/config/param_table.hpp"
#include "src/config/profile.hpp"
#include "src/core/status.hpp"
#include "src/hal/sim/angle_sensor_sim.hpp"
#include "src/hal/sim/effort_params.hpp"
#include "src/hal/sim/spindle_sim.hpp"
#include "src/model/spring_torque.hpp"

namespace exo {

struct SimConfig {
  double loop_rate_Hz = 0;          ///< physics step rate, Hz (`loop.rate_Hz`, read)
  SpindleSimConfig spindle;         ///< `spindle.*` (range_mm read, the rest bound)
  double angle_noise_deg = 0;       ///< `sensor.angle_noise_deg`
  double angle_resolution_deg = 0;  ///< `sensor.angle_resolution_deg`
  double transition_s = 0;          ///< `subject.transition_s`
  double angle_min_deg = 0;         ///< `subject.angle_min_deg`: arm down, the sensor's floor
  double angle_max_deg = 0;         ///< `subject.angle_max_deg`: the sensor's ceiling
  /// Step h of the forward differences q(t), q(t + h), q(t + 2h) that give the
  /// subject's shoulder acceleration for the effort, s (`subject.accel_step_s`).
  double accel_step_s = 0;
  EffortParams effort;              ///< `arm.*`, `subject.mass_kg`, `subject.height_m`
  /// The spring the device drives, for the exoskeleton's true torque (range from
  /// `spindle.range_mm`, peaks `spring.peak_torque_*`, shape `spring.shape`).
  SpringConfig spring;

  /// The sensor model's constants. Real-time safe.
  AngleSensorConfig sensor() const noexcept {
    return {angle_noise_deg, angle_resolution_deg, angle_min_deg, angle_max_deg};
  }
};

/// Registers the simulator's own keys with targets inside *config (live: the spindle
/// dynamics and switches, `sensor.*`, `subject.transition_s`; not live: `subject.angle_min_deg`,
/// `subject.angle_max_deg`). Not real-time.
void register_sim_params(SimConfig* config, ParamTable* table, int owner);

/// Positive rates, resolutions, quick-stop deceleration and switch band, gain · speed ≤ accel (no overshoot), gain · dt ≤ 1,
/// angle_min < angle_max, a positive accel step, a spring shape of at least two points
/// (x and y of equal length); the message starts with the offending key. Not real-time.
Status validate_sim_config(const SimConfig& config);

/// Reads (bound keys with refuse_unknown = false, the two shared keys, the effort's
/// and the spring's) and validates; messages start with the profile's source.
/// Not real-time.
Result<SimConfig> sim_config_from_profile(const Profile& profile);

}  // namespace exo
