#pragma once
/// \file
/// The simulated Flexos hardware's constants and the profile keys they come from.
///
/// Keys the simulator binds (owner kHalOwner): `sea.link_inertia_kg_m2`,
/// `sea.deflection_resolution_rad`, `drive.viscous_friction_Nm_s_per_rad`,
/// `drive.coulomb_friction_Nm`, `drive.friction_smoothing_rad_per_s`,
/// `drive.encoder_resolution_rad`, `imu.*`, `subject.transition_s`,
/// `subject.angle_min_deg`, `subject.angle_max_deg`. It also reads `loop.rate_Hz`,
/// `sea.stiffness_Nm_per_rad`, `sea.motor_inertia_kg_m2` and
/// `drive.torque_constant_Nm_per_A`, which the device binds, and
/// `safety.encoder_range_rad`, which the safety supervisor binds (a key is bound once
/// per ParamTable): none of them is live, so the copies stay right. For the subject's effort it needs `arm.*`, `subject.mass_kg` and
/// `subject.height_m`, which the device binds (live): FlexosSimHal follows the
/// device's bindings (binding them itself when configured alone; effort_params.hpp).
#include "src/config/param_table.hpp"
#include "src/config/profile.hpp"
#include "src/core/status.hpp"
#include "src/hal/sim/effort_params.hpp"
#include "src/hal/sim/imu_sim.hpp"
#include "src/hal/sim/sea_plant.hpp"

namespace exo {

struct FlexosSimConfig {
  double loop_rate_Hz = 0;           ///< physics step rate, Hz (`loop.rate_Hz`, read)
  SeaPlantConfig plant;              ///< kj and B read, the rest bound
  ImuSimConfig imu;                  ///< `imu.*` common to the three IMUs (offset unused)
  double trunk_mounting_offset_deg = 0;  ///< back IMU misalignment, deg (`imu.trunk_mounting_offset_deg`)
  double arm_mounting_offset_deg = 0;    ///< each arm IMU's misalignment, deg (`imu.arm_mounting_offset_deg`)
  double transition_s = 0;           ///< blend time of a new arm or trunk trajectory, s (`subject.transition_s`)
  double angle_min_deg = 0;          ///< lowest shoulder flexion, the rest posture, deg (`subject.angle_min_deg`)
  double angle_max_deg = 0;          ///< highest shoulder flexion, deg (`subject.angle_max_deg`)
  /// Step h of the forward differences q(t), q(t + h), q(t + 2h) that give the
  /// subject's shoulder acceleration for the effort, s (`subject.accel_step_s`).
  double accel_step_s = 0;
  EffortParams effort;               ///< `arm.*`, `subject.mass_kg`, `subject.height_m` (read)
  /// KT of the drive: its measured current is the applied torque / KT, N·m/A
  /// (`drive.torque_constant_Nm_per_A`, read).
  double torque_constant_Nm_per_A = 0;
  /// One turn of the motor encoder's raw reading (the `encoder_wrap` fault's roll-over
  /// step), rad (`safety.encoder_range_rad`, read).
  double encoder_range_rad = 0;

  /// The back IMU's and an arm IMU's constants. Real-time safe.
  ImuSimConfig trunk_imu() const noexcept;
  ImuSimConfig arm_imu() const noexcept;
};

/// Registers the simulator's own keys with targets inside *config (live: friction and
/// `subject.transition_s`, `subject.accel_step_s`; not live: the link inertia, the resolutions, `imu.*` (an
/// ImuSim is configured once, sizing its delay line) and the angle limits).
/// Not real-time.
void register_flexos_sim_params(FlexosSimConfig* config, ParamTable* table, int owner);

/// validate_sea_plant_config, validate_imu_sim_config, a non-negative transition,
/// angle_min < angle_max, a positive accel step, KT and encoder range; the message starts with the offending key. Not real-time.
Status validate_flexos_sim_config(const FlexosSimConfig& config);

/// Reads (bound keys with refuse_unknown = false, the five shared keys, the effort's) and
/// validates; messages start with the profile's source. Not real-time.
Result<FlexosSimConfig> flexos_sim_config_from_profile(const Profile& profile);

}  // namespace exo
