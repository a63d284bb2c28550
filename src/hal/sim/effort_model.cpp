#include "src/hal/sim/effort_model.hpp"

#include <numbers>

namespace exo {

double shoulder_effort_Nm(const ArmModelConfig& config, const Anthropometry& anthro,
                          const ArmEffortState& state) noexcept {
  const double gravity_Nm =
      shoulder_gravity_torque_Nm(config, anthro, state.shoulder_deg, state.elbow_deg, state.load_kg);
  const double inertia_Nm =
      shoulder_inertia_kg_m2(config, anthro, state.elbow_deg, state.load_kg) * state.accel_rad_per_s2;
  return gravity_Nm + inertia_Nm - state.exo_torque_Nm;
}

double ShoulderEffort::effort_Nm(const ArmModelConfig& config, const Anthropometry& anthro,
                                 const ArmEffortState& state) noexcept {
  if (!cached_ || state.elbow_deg != elbow_deg_ || state.load_kg != load_kg_) {
    inertia_kg_m2_ = shoulder_inertia_kg_m2(config, anthro, state.elbow_deg, state.load_kg);
    elbow_deg_ = state.elbow_deg;
    load_kg_ = state.load_kg;
    cached_ = true;
  }
  const double gravity_Nm =
      shoulder_gravity_torque_Nm(config, anthro, state.shoulder_deg, state.elbow_deg, state.load_kg);
  return gravity_Nm + inertia_kg_m2_ * state.accel_rad_per_s2 - state.exo_torque_Nm;
}

double forward_second_difference_rad_per_s2(double q0_deg, double q1_deg, double q2_deg, double h_s) noexcept {
  if (!(h_s > 0)) return 0.0;
  constexpr double kRadPerDeg = std::numbers::pi / 180.0;
  return (q0_deg - 2.0 * q1_deg + q2_deg) / (h_s * h_s) * kRadPerDeg;
}

}  // namespace exo
