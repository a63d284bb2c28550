#include "scripts/bench/flexos_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace exo::bench {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180;

}  // namespace

FlexosKernel::FlexosKernel(const Profile& profile, const Scenario& scenario)
    : dt_s_(1.0 / profile.value("loop.rate_Hz")),
      omega_rad_per_s_(2 * std::numbers::pi / scenario.period_s),
      mean_deg_(scenario.mean_deg),
      amplitude_deg_(scenario.amplitude_deg),
      angle_noise_deg_(profile.value("imu.angle_noise_deg")),
      rate_noise_dps_(profile.value("imu.rate_noise_dps")),
      tau_max_g_Nm_(profile.value("gravity.tau_max_g_Nm")),
      velocity_gain_Nm_s_per_deg_(profile.value("gravity.velocity_gain_Nm_s_per_deg")),
      velocity_term_max_Nm_(profile.value("gravity.velocity_term_max_Nm")),
      kp_(profile.value("sea.kp")),
      stiffness_Nm_per_rad_(profile.value("sea.stiffness_Nm_per_rad")),
      motor_inertia_kg_m2_(profile.value("sea.motor_inertia_kg_m2")),
      viscous_Nm_s_per_rad_(profile.value("drive.viscous_friction_Nm_s_per_rad")),
      torque_constant_Nm_per_A_(profile.value("drive.torque_constant_Nm_per_A")),
      current_cap_A_(profile.value("safety.current_cap_A")),
      noise_state_(scenario.seed * 0x9E3779B97F4A7C15ull + 1) {
  arm_[1].phase_rad = std::numbers::pi / 2;
  for (ArmState& arm : arm_) arm.motor_rad = (mean_deg_ + amplitude_deg_ * std::sin(arm.phase_rad)) * kRadPerDeg;
}

double FlexosKernel::noise() noexcept {
  noise_state_ ^= noise_state_ << 13;
  noise_state_ ^= noise_state_ >> 7;
  noise_state_ ^= noise_state_ << 17;
  return 2 * (static_cast<double>(noise_state_ >> 11) * 0x1.0p-53) - 1;
}

double FlexosKernel::run(uint64_t steps) noexcept {
  double torque_sum_Nm = 0;
  const double rate_amplitude_dps = amplitude_deg_ * omega_rad_per_s_;
  for (uint64_t s = 0; s < steps; ++s, ++tick_) {
    const double t_s = static_cast<double>(tick_) * dt_s_;
    // The back IMU: the subject stands upright, φ is its noise.
    const double phi_deg = angle_noise_deg_ * noise();
    for (ArmState& arm : arm_) {
      // Plant: the subject's angle and rate, read by the arm IMU.
      const double phase_rad = omega_rad_per_s_ * t_s + arm.phase_rad;
      const double q_true_deg = mean_deg_ + amplitude_deg_ * std::sin(phase_rad);
      const double q_deg = q_true_deg + angle_noise_deg_ * noise();
      const double omega_dps = rate_amplitude_dps * std::cos(phase_rad) + rate_noise_dps_ * noise();
      // Controller: gravity compensation plus the velocity feed-forward.
      const double feed_forward_Nm = std::clamp(velocity_gain_Nm_s_per_deg_ * omega_dps, -velocity_term_max_Nm_,
                                                velocity_term_max_Nm_);
      const double tau_des_Nm = tau_max_g_Nm_ * std::sin((q_deg - phi_deg) * kRadPerDeg) + feed_forward_Nm;
      // The spring torque, a proportional torque loop, the current clamp.
      const double spring_Nm = stiffness_Nm_per_rad_ * (arm.motor_rad - q_true_deg * kRadPerDeg);
      const double wanted_Nm = tau_des_Nm + kp_ * (tau_des_Nm - spring_Nm);
      const double current_A = std::clamp(wanted_Nm / torque_constant_Nm_per_A_, -current_cap_A_, current_cap_A_);
      const double motor_Nm = current_A * torque_constant_Nm_per_A_;
      // Plant: the motor against the spring and its friction, semi-implicit Euler.
      const double accel_rad_per_s2 =
          (motor_Nm - spring_Nm - viscous_Nm_s_per_rad_ * arm.motor_rad_per_s) / motor_inertia_kg_m2_;
      arm.motor_rad_per_s += accel_rad_per_s2 * dt_s_;
      arm.motor_rad += arm.motor_rad_per_s * dt_s_;
      torque_sum_Nm += motor_Nm;
    }
  }
  return torque_sum_Nm;
}

}  // namespace exo::bench
