#pragma once
/// \file
/// The reference of the Flexos fast-mode figure: a minimal hand-written 2-arm Flexos
/// plant + controller, written plainly. Per step: the trunk tilt φ read by a noisy
/// back IMU (the subject upright); per arm the subject's angle q on a sine and its
/// rate, read by a noisy arm IMU (uniform noise); the gravity compensation τdes =
/// τmax_g·sin(q − φ) plus the clamped velocity feed-forward K_imu·ω; a proportional
/// torque loop on the spring torque; the motor command through a current clamp; a
/// series-elastic plant: the motor (inertia, viscous friction) against the spring
/// torque k·(θm − q), one semi-implicit Euler step per period, the link following q.
/// Its constants come from the same profile as the device's.
#include <array>
#include <cstdint>

#include "scripts/bench/hpulse_rig.hpp"
#include "src/config/profile.hpp"

namespace exo::bench {

class FlexosKernel {
 public:
  FlexosKernel(const Profile& profile, const Scenario& scenario);

  /// Runs `steps` steps (both arms each) and returns the sum of the motor torques, N·m.
  double run(uint64_t steps) noexcept;

 private:
  struct ArmState {
    double phase_rad = 0;
    double motor_rad = 0;          ///< θm, rad
    double motor_rad_per_s = 0;    ///< θ̇m, rad/s
  };

  /// Uniform in [-1, 1) (xorshift64).
  double noise() noexcept;

  double dt_s_;
  double omega_rad_per_s_;
  double mean_deg_, amplitude_deg_;
  double angle_noise_deg_, rate_noise_dps_;
  double tau_max_g_Nm_;
  double velocity_gain_Nm_s_per_deg_, velocity_term_max_Nm_;
  double kp_;
  double stiffness_Nm_per_rad_, motor_inertia_kg_m2_, viscous_Nm_s_per_rad_;
  double torque_constant_Nm_per_A_, current_cap_A_;
  std::array<ArmState, 2> arm_{};
  uint64_t tick_ = 0;
  uint64_t noise_state_;
};

}  // namespace exo::bench
