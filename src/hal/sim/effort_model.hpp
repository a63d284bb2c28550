#pragma once
/// \file
/// The simulated subject's shoulder effort: the torque the subject's own shoulder
/// supplies to follow the prescribed motion while the exoskeleton pushes,
///
///     effort = τ_gravity(q, elbow, load) + I(elbow, load)·q̈ − τ_exo,
///
/// τ_gravity and I from the arm model (src/model/arm_model.hpp: the gravity torque of
/// the arm and its load, and the whole arm's moment of inertia about the shoulder at
/// a fixed elbow), q̈ the shoulder's angular acceleration, τ_exo the torque the
/// exoskeleton applies to the arm in the flexion direction. Positive: flexor effort
/// (the shoulder lifts); negative: extensor effort (the exoskeleton pushes the arm up
/// harder than gravity and inertia need, the shoulder holds it down).
#include "src/model/arm_model.hpp"

namespace exo {

/// One arm's state for the effort.
struct ArmEffortState {
  double shoulder_deg = 0;        ///< shoulder flexion against gravity, deg (0 = arm down)
  double elbow_deg = 0;           ///< elbow flexion, deg (0 = straight)
  double accel_rad_per_s2 = 0;    ///< shoulder angular acceleration q̈, rad/s² (+ = flexing faster)
  double load_kg = 0;             ///< load held at the hand, kg
  double exo_torque_Nm = 0;       ///< exoskeleton torque on the arm, N·m (+ = lifts)
};

/// The effort above, N·m. Real-time safe.
double shoulder_effort_Nm(const ArmModelConfig& config, const Anthropometry& anthro,
                          const ArmEffortState& state) noexcept;

/// The effort of one arm with its moment of inertia cached: recomputed only when the
/// elbow angle or the load changes, or after invalidate() (a parameter changed).
class ShoulderEffort {
 public:
  /// The next effort recomputes the inertia. Real-time safe.
  void invalidate() noexcept { cached_ = false; }
  /// shoulder_effort_Nm, same value. Real-time safe.
  double effort_Nm(const ArmModelConfig& config, const Anthropometry& anthro, const ArmEffortState& state) noexcept;

 private:
  bool cached_ = false;
  double elbow_deg_ = 0;
  double load_kg_ = 0;
  double inertia_kg_m2_ = 0;
};

/// q̈ at t from q(t), q(t + h), q(t + 2h) (deg): (q0 − 2·q1 + q2) / h², in rad/s²
/// (a forward difference: it never reads before t; 0 when h is not positive).
/// Real-time safe.
double forward_second_difference_rad_per_s2(double q0_deg, double q1_deg, double q2_deg, double h_s) noexcept;

}  // namespace exo
