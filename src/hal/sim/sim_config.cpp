#include "src/hal/sim/sim_config.hpp"

#include "src/core/value_checks.hpp"

#include <charconv>
#include <string>

#include "src/devices/device.hpp"

namespace exo {
namespace {


}  // namespace

void register_sim_params(SimConfig* config, ParamTable* table, int owner) {
  constexpr bool kLive = true;
  constexpr bool kFixed = false;
  SpindleSimConfig& spindle = config->spindle;
  table->add("spindle.speed_mm_per_s", "mm/s", kLive, &spindle.speed_mm_per_s, owner);
  table->add("spindle.accel_mm_per_s2", "mm/s^2", kLive, &spindle.accel_mm_per_s2, owner);
  table->add("spindle.position_gain_1_per_s", "1/s", kLive, &spindle.position_gain_1_per_s, owner);
  table->add("spindle.encoder_resolution_mm", "mm", kLive, &spindle.encoder_resolution_mm, owner);
  table->add("spindle.quick_stop_mm_per_s2", "mm/s^2", kLive, &spindle.quick_stop_mm_per_s2, owner);
  table->add("spindle.switch_band_mm", "mm", kLive, &spindle.switch_band_mm, owner);
  table->add("sensor.angle_noise_deg", "deg", kLive, &config->angle_noise_deg, owner);
  table->add("sensor.angle_resolution_deg", "deg", kLive, &config->angle_resolution_deg, owner);
  table->add("subject.transition_s", "s", kLive, &config->transition_s, owner);
  table->add("subject.angle_min_deg", "deg", kFixed, &config->angle_min_deg, owner);
  table->add("subject.angle_max_deg", "deg", kFixed, &config->angle_max_deg, owner);
  table->add("subject.accel_step_s", "s", kLive, &config->accel_step_s, owner);
}

Status validate_sim_config(const SimConfig& config) {
  const SpindleSimConfig& spindle = config.spindle;
  for (const Status& status : {
           must_be_positive("loop.rate_Hz", config.loop_rate_Hz),
           must_be_positive("spindle.range_mm", spindle.range_mm),
           must_be_positive("spindle.speed_mm_per_s", spindle.speed_mm_per_s),
           must_be_positive("spindle.accel_mm_per_s2", spindle.accel_mm_per_s2),
           must_be_positive("spindle.position_gain_1_per_s", spindle.position_gain_1_per_s),
           must_be_positive("spindle.encoder_resolution_mm", spindle.encoder_resolution_mm),
           must_be_positive("spindle.quick_stop_mm_per_s2", spindle.quick_stop_mm_per_s2),
           must_be_positive("spindle.switch_band_mm", spindle.switch_band_mm),
           must_not_be_negative("sensor.angle_noise_deg", config.angle_noise_deg),
           must_be_positive("sensor.angle_resolution_deg", config.angle_resolution_deg),
           must_not_be_negative("subject.transition_s", config.transition_s),
           must_be_positive("subject.accel_step_s", config.accel_step_s),
       })
    if (!status.ok()) return status;
  const double approach_accel = spindle.position_gain_1_per_s * spindle.speed_mm_per_s;
  if (approach_accel > spindle.accel_mm_per_s2)
    return Status::Error("spindle.position_gain_1_per_s: gain * spindle.speed_mm_per_s = " + number_text(approach_accel) +
                         " mm/s^2 exceeds spindle.accel_mm_per_s2 = " + number_text(spindle.accel_mm_per_s2) +
                         " mm/s^2 (the servo would overshoot its target)");
  if (spindle.position_gain_1_per_s > config.loop_rate_Hz)
    return Status::Error("spindle.position_gain_1_per_s: must not exceed loop.rate_Hz (" +
                         number_text(spindle.position_gain_1_per_s) + " > " + number_text(config.loop_rate_Hz) +
                         ": the discrete position loop would overshoot)");
  if (!(config.angle_min_deg < config.angle_max_deg))
    return Status::Error("subject.angle_min_deg: must be below subject.angle_max_deg (" +
                         number_text(config.angle_min_deg) + " >= " + number_text(config.angle_max_deg) + ")");
  const SpringConfig& spring = config.spring;
  if (spring.shape_x_deg.size() < 2 || spring.shape_x_deg.size() != spring.shape_y.size())
    return Status::Error("tables.spring.shape: needs x and y columns of equal length, at least 2 points");
  return Status::Ok();
}

Result<SimConfig> sim_config_from_profile(const Profile& profile) {
  SimConfig config;
  ParamTable table;
  register_sim_params(&config, &table, kHalOwner);
  if (Status s = table.bind(profile, /*refuse_unknown=*/false); !s) return s;
  if (Status s = profile.read("loop.rate_Hz", "Hz", &config.loop_rate_Hz); !s) return s;
  if (Status s = profile.read("spindle.range_mm", "mm", &config.spindle.range_mm); !s) return s;
  Result<EffortParams> effort = EffortParams::from_profile(profile);
  if (!effort.ok()) return effort.status();
  config.effort = effort.value();
  SpringConfig& spring = config.spring;
  spring.range_mm = config.spindle.range_mm;
  if (Status s = profile.read("spring.peak_torque_min_Nm", "N·m", &spring.peak_torque_min_Nm); !s) return s;
  if (Status s = profile.read("spring.peak_torque_max_Nm", "N·m", &spring.peak_torque_max_Nm); !s) return s;
  if (const ProfileTable* shape = profile.find_table("spring.shape"); shape != nullptr) {
    spring.shape_x_deg = shape->x;
    spring.shape_y = shape->y;
  }
  if (Status s = validate_sim_config(config); !s) return s.prefixed(profile.source);
  return config;
}

}  // namespace exo
