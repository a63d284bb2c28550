#include "src/hal/sim/sea_plant.hpp"

#include <algorithm>
#include <cmath>

#include "src/core/number_text.hpp"
#include "src/core/value_checks.hpp"

namespace exo {
namespace {

/// λ·h below this keeps semi-implicit Euler accurate (see the header).
constexpr double kMaxRateTimesStep = 0.2;

double quantize(double value, double quantum) { return std::round(value / quantum) * quantum; }

}  // namespace

int sea_plant_substeps(const SeaPlantConfig& config, double dt_s) noexcept {
  const double B = config.motor_inertia_kg_m2;
  const double natural_rad_per_s = std::sqrt(config.stiffness_Nm_per_rad / (2 * B));
  const double friction_rate_per_s =
      (config.viscous_friction_Nm_s_per_rad + config.coulomb_friction_Nm / config.friction_smoothing_rad_per_s) / B;
  const double needed = std::max(natural_rad_per_s, friction_rate_per_s) * dt_s / kMaxRateTimesStep;
  if (!(needed <= kSeaPlantMaxSubsteps)) return kSeaPlantMaxSubsteps + 1;
  return std::max(1, static_cast<int>(std::floor(needed)) + 1);
}

Status validate_sea_plant_config(const SeaPlantConfig& config, double loop_rate_Hz) {
  for (const Status& status : {
           must_be_positive("loop.rate_Hz", loop_rate_Hz),
           must_be_positive("sea.stiffness_Nm_per_rad", config.stiffness_Nm_per_rad),
           must_be_positive("sea.motor_inertia_kg_m2", config.motor_inertia_kg_m2),
           must_be_positive("sea.link_inertia_kg_m2", config.link_inertia_kg_m2),
           must_not_be_negative("drive.viscous_friction_Nm_s_per_rad", config.viscous_friction_Nm_s_per_rad),
           must_not_be_negative("drive.coulomb_friction_Nm", config.coulomb_friction_Nm),
           must_be_positive("drive.friction_smoothing_rad_per_s", config.friction_smoothing_rad_per_s),
           must_be_positive("sea.deflection_resolution_rad", config.deflection_resolution_rad),
           must_be_positive("drive.encoder_resolution_rad", config.motor_encoder_resolution_rad),
       })
    if (!status.ok()) return status;
  const int substeps = sea_plant_substeps(config, 1 / loop_rate_Hz);
  if (substeps > kSeaPlantMaxSubsteps)
    return Status::Error("sea.motor_inertia_kg_m2: the plant would need more than " +
                         number_text(kSeaPlantMaxSubsteps) + " sub-steps per period at loop.rate_Hz = " +
                         number_text(loop_rate_Hz) + " (SEA or friction too fast for its inertia)");
  return Status::Ok();
}

double sea_friction_Nm(const SeaPlantConfig& config, double motor_rate_rad_per_s) noexcept {
  return config.viscous_friction_Nm_s_per_rad * motor_rate_rad_per_s +
         config.coulomb_friction_Nm * std::tanh(motor_rate_rad_per_s / config.friction_smoothing_rad_per_s);
}

void SeaPlant::reset(double link_angle_rad) noexcept {
  link_ = {link_angle_rad, 0, 0};
  motor_angle_rad_ = link_angle_rad;
  motor_rate_rad_per_s_ = 0;
}

void SeaPlant::step(double motor_torque_Nm, const LinkMotion& link, double dt_s) noexcept {
  const double torque_Nm = std::isfinite(motor_torque_Nm) ? motor_torque_Nm : 0.0;
  if (dt_s != substeps_dt_s_) {
    substeps_ = std::min(sea_plant_substeps(config_, dt_s), kSeaPlantMaxSubsteps);
    substep_s_ = dt_s / substeps_;
    substeps_dt_s_ = dt_s;
  }
  const int n = substeps_;
  const double h = substep_s_;
  const double kj = config_.stiffness_Nm_per_rad;
  const double B = config_.motor_inertia_kg_m2;
  for (int i = 1; i <= n; ++i) {
    const double s = (i - 1) * h;  // the link where this sub-step starts
    const double q = link.angle_rad + link.rate_rad_per_s * s + 0.5 * link.accel_rad_per_s2 * s * s;
    const double joint_Nm = kj * std::sin((motor_angle_rad_ - q) / 2);
    const double accel = (torque_Nm - joint_Nm - sea_friction_Nm(config_, motor_rate_rad_per_s_)) / B;
    motor_rate_rad_per_s_ += accel * h;
    motor_angle_rad_ += motor_rate_rad_per_s_ * h;
  }
  link_.angle_rad = link.angle_rad + link.rate_rad_per_s * dt_s + 0.5 * link.accel_rad_per_s2 * dt_s * dt_s;
  link_.rate_rad_per_s = link.rate_rad_per_s + link.accel_rad_per_s2 * dt_s;
  link_.accel_rad_per_s2 = link.accel_rad_per_s2;
}

double SeaPlant::joint_torque_Nm() const noexcept {
  return config_.stiffness_Nm_per_rad * std::sin(deflection_rad() / 2);
}

double SeaPlant::interaction_torque_Nm() const noexcept {
  return config_.link_inertia_kg_m2 * link_.accel_rad_per_s2 - joint_torque_Nm();
}

double SeaPlant::deflection_encoder_rad() const noexcept {
  return quantize(deflection_rad(), config_.deflection_resolution_rad);
}

double SeaPlant::motor_encoder_rad() const noexcept {
  return quantize(motor_angle_rad_, config_.motor_encoder_resolution_rad);
}

}  // namespace exo
