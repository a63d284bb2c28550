#pragma once
/// \file
/// Simulated series-elastic actuator of one Flexos arm (Flexos paper, Sec. II-C,
/// Eq. 1-3; friction and encoders: simulator assumptions).
///
/// Motor side: B·θ̈ = τm − τj − friction(θ̇), friction(v) = c·v + F·tanh(v / v_s)
/// (viscous plus Coulomb, smoothed near zero velocity so it has no jump). Joint:
/// τj = kj·sin(γ/2), γ = θ − q. Link side: the subject's arm moves the link stiffly
/// along its prescribed trajectory q(t), whatever τj; the subject supplies the
/// interaction torque τext = M·q̈ − τj (link inertia M, gravity aside).
///
/// Integration: semi-implicit Euler (velocity first, then angle with the new
/// velocity) in n equal sub-steps h = dt / n of each loop period, the link following
/// q + q̇·s + ½·q̈·s² within the period. Semi-implicit Euler is stable for an
/// oscillator with ω·h < 2 and accurate (period error below 0.2 %) for ω·h < 0.2;
/// n is the smallest whole number with λ·h < 0.2, λ = max(ωs, (c + F / v_s) / B),
/// where ωs = sqrt(kj / (2B)) is the SEA's natural frequency at γ = 0 (its highest)
/// and (c + F / v_s) / B the friction's fastest rate (its slope at v = 0 over B).
#include <limits>

#include "src/core/status.hpp"

namespace exo {

/// Plant constants. kj and B are the controller's (`sea.stiffness_Nm_per_rad`,
/// `sea.motor_inertia_kg_m2`, read); the rest are the simulator's.
struct SeaPlantConfig {
  double stiffness_Nm_per_rad = 0;            ///< kj, N·m/rad (`sea.stiffness_Nm_per_rad`)
  double motor_inertia_kg_m2 = 0;             ///< B, kg·m² (`sea.motor_inertia_kg_m2`)
  double link_inertia_kg_m2 = 0;              ///< M, kg·m² (`sea.link_inertia_kg_m2`)
  double viscous_friction_Nm_s_per_rad = 0;   ///< c, N·m·s/rad (`drive.viscous_friction_Nm_s_per_rad`)
  double coulomb_friction_Nm = 0;             ///< F, N·m (`drive.coulomb_friction_Nm`)
  double friction_smoothing_rad_per_s = 0;    ///< v_s, rad/s (`drive.friction_smoothing_rad_per_s`)
  double deflection_resolution_rad = 0;       ///< SEA encoder quantum, rad (`sea.deflection_resolution_rad`)
  double motor_encoder_resolution_rad = 0;    ///< motor encoder quantum, rad (`drive.encoder_resolution_rad`)
};

/// Largest number of sub-steps per loop period the plant accepts.
inline constexpr int kSeaPlantMaxSubsteps = 64;

/// Sub-steps per period dt_s: the smallest n ≥ 1 with λ·dt_s / n < 0.2 (see the file
/// comment), or kSeaPlantMaxSubsteps + 1 when more would be needed. Real-time safe.
int sea_plant_substeps(const SeaPlantConfig& config, double dt_s) noexcept;

/// Positive kj, B, M, v_s and resolutions, non-negative friction, and at most
/// kSeaPlantMaxSubsteps sub-steps at the loop rate; the message starts with the
/// offending key. Not real-time.
Status validate_sea_plant_config(const SeaPlantConfig& config, double loop_rate_Hz);

/// friction(v) = c·v + F·tanh(v / v_s), N·m. Real-time safe.
double sea_friction_Nm(const SeaPlantConfig& config, double motor_rate_rad_per_s) noexcept;

/// The link's prescribed motion at the start of a period.
struct LinkMotion {
  double angle_rad = 0;          ///< q, rad
  double rate_rad_per_s = 0;     ///< q̇, rad/s
  double accel_rad_per_s2 = 0;   ///< q̈, rad/s²
};

class SeaPlant {
 public:
  /// Replaces the constants, keeping the state. Real-time safe.
  void set_config(const SeaPlantConfig& config) noexcept {
    config_ = config;
    substeps_dt_s_ = kNoPeriod;
  }
  /// Link and motor at rest at `link_angle_rad`, no deflection. Real-time safe.
  void reset(double link_angle_rad) noexcept;
  /// Advances by dt_s with the motor torque held at motor_torque_Nm (a non-finite
  /// torque counts as 0) and the link moving as `link` prescribes. Real-time safe.
  void step(double motor_torque_Nm, const LinkMotion& link, double dt_s) noexcept;

  double motor_angle_rad() const noexcept { return motor_angle_rad_; }
  double motor_rate_rad_per_s() const noexcept { return motor_rate_rad_per_s_; }
  double link_angle_rad() const noexcept { return link_.angle_rad; }
  /// γ = θ − q, rad.
  double deflection_rad() const noexcept { return motor_angle_rad_ - link_.angle_rad; }
  /// τj = kj·sin(γ/2), N·m. Real-time safe.
  double joint_torque_Nm() const noexcept;
  /// τext = M·q̈ − τj, N·m: what the subject's arm supplies at the link. Real-time safe.
  double interaction_torque_Nm() const noexcept;
  /// The SEA encoder's reading of γ (rounded to its quantum), rad. Real-time safe.
  double deflection_encoder_rad() const noexcept;
  /// The motor encoder's reading of θ (rounded to its quantum), rad. Real-time safe.
  double motor_encoder_rad() const noexcept;

 private:
  SeaPlantConfig config_;
  /// No period worked out yet (NaN: unequal to every period).
  static constexpr double kNoPeriod = std::numeric_limits<double>::quiet_NaN();
  /// The sub-steps of a period of substeps_dt_s_ and their length, s:
  /// sea_plant_substeps() once per config and period, not every step.
  double substeps_dt_s_ = kNoPeriod;
  int substeps_ = 1;
  double substep_s_ = 0;
  double motor_angle_rad_ = 0;
  double motor_rate_rad_per_s_ = 0;
  LinkMotion link_;
};

}  // namespace exo
