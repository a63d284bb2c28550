#include "src/hal/sim/flexos_sim_config.hpp"

#include <string>

#include "src/core/number_text.hpp"
#include "src/core/value_checks.hpp"
#include "src/devices/device.hpp"

namespace exo {
namespace {


}  // namespace

ImuSimConfig FlexosSimConfig::trunk_imu() const noexcept {
  ImuSimConfig config = imu;
  config.mounting_offset_deg = trunk_mounting_offset_deg;
  return config;
}

ImuSimConfig FlexosSimConfig::arm_imu() const noexcept {
  ImuSimConfig config = imu;
  config.mounting_offset_deg = arm_mounting_offset_deg;
  return config;
}

void register_flexos_sim_params(FlexosSimConfig* config, ParamTable* table, int owner) {
  constexpr bool kLive = true;
  constexpr bool kFixed = false;
  SeaPlantConfig& plant = config->plant;
  table->add("sea.link_inertia_kg_m2", "kg·m^2", kFixed, &plant.link_inertia_kg_m2, owner);
  table->add("sea.deflection_resolution_rad", "rad", kFixed, &plant.deflection_resolution_rad, owner);
  table->add("drive.viscous_friction_Nm_s_per_rad", "N·m·s/rad", kLive, &plant.viscous_friction_Nm_s_per_rad, owner);
  table->add("drive.coulomb_friction_Nm", "N·m", kLive, &plant.coulomb_friction_Nm, owner);
  table->add("drive.friction_smoothing_rad_per_s", "rad/s", kLive, &plant.friction_smoothing_rad_per_s, owner);
  table->add("drive.encoder_resolution_rad", "rad", kFixed, &plant.motor_encoder_resolution_rad, owner);
  ImuSimConfig& imu = config->imu;
  table->add("imu.rate_Hz", "Hz", kFixed, &imu.rate_Hz, owner);
  table->add("imu.latency_samples", "samples", kFixed, &imu.latency_samples, owner);
  table->add("imu.angle_noise_deg", "deg", kFixed, &imu.angle_noise_deg, owner);
  table->add("imu.rate_noise_dps", "deg/s", kFixed, &imu.rate_noise_dps, owner);
  table->add("imu.rate_bias_dps", "deg/s", kFixed, &imu.rate_bias_dps, owner);
  table->add("imu.trunk_mounting_offset_deg", "deg", kFixed, &config->trunk_mounting_offset_deg, owner);
  table->add("imu.arm_mounting_offset_deg", "deg", kFixed, &config->arm_mounting_offset_deg, owner);
  table->add("imu.angle_range_deg", "deg", kFixed, &imu.angle_range_deg, owner);
  table->add("imu.rate_range_dps", "deg/s", kFixed, &imu.rate_range_dps, owner);
  table->add("subject.transition_s", "s", kLive, &config->transition_s, owner);
  table->add("subject.angle_min_deg", "deg", kFixed, &config->angle_min_deg, owner);
  table->add("subject.angle_max_deg", "deg", kFixed, &config->angle_max_deg, owner);
  table->add("subject.accel_step_s", "s", kLive, &config->accel_step_s, owner);
}

Status validate_flexos_sim_config(const FlexosSimConfig& config) {
  if (Status s = must_be_positive("loop.rate_Hz", config.loop_rate_Hz); !s) return s;
  if (Status s = validate_sea_plant_config(config.plant, config.loop_rate_Hz); !s) return s;
  if (Status s = validate_imu_sim_config(config.imu); !s) return s;
  if (Status s = must_not_be_negative("subject.transition_s", config.transition_s); !s) return s;
  if (Status s = must_be_positive("subject.accel_step_s", config.accel_step_s); !s) return s;
  if (Status s = must_be_positive("drive.torque_constant_Nm_per_A", config.torque_constant_Nm_per_A); !s) return s;
  if (Status s = must_be_positive("safety.encoder_range_rad", config.encoder_range_rad); !s) return s;
  if (!(config.angle_min_deg < config.angle_max_deg))
    return Status::Error("subject.angle_min_deg: must be below subject.angle_max_deg (" +
                         number_text(config.angle_min_deg) + " >= " + number_text(config.angle_max_deg) + ")");
  return Status::Ok();
}

Result<FlexosSimConfig> flexos_sim_config_from_profile(const Profile& profile) {
  Result<FlexosSimConfig> bound = bind_config<FlexosSimConfig>(
      profile, "flexos", [](FlexosSimConfig* config, ParamTable* table) { register_flexos_sim_params(config, table, kHalOwner); });
  if (!bound.ok()) return bound.status();
  FlexosSimConfig& config = bound.value();
  if (Status s = profile.read("loop.rate_Hz", "Hz", &config.loop_rate_Hz); !s) return s;
  if (Status s = profile.read("sea.stiffness_Nm_per_rad", "N·m/rad", &config.plant.stiffness_Nm_per_rad); !s)
    return s;
  if (Status s = profile.read("sea.motor_inertia_kg_m2", "kg·m^2", &config.plant.motor_inertia_kg_m2); !s)
    return s;
  if (Status s = profile.read("drive.torque_constant_Nm_per_A", "N·m/A", &config.torque_constant_Nm_per_A); !s)
    return s;
  if (Status s = profile.read("safety.encoder_range_rad", "rad", &config.encoder_range_rad); !s) return s;
  Result<EffortParams> effort = EffortParams::from_profile(profile);
  if (!effort.ok()) return effort.status();
  config.effort = effort.value();
  if (Status s = validate_flexos_sim_config(config); !s) return s.prefixed(profile.source);
  return config;
}

}  // namespace exo
