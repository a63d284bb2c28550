#pragma once
/// \file
/// Planar sagittal model of the human arm (Flexos paper, Section II-D, Tables II and
/// III, as settled by docs/seed-digest.md §2): upper arm, forearm and hand as rigid
/// links hinged at the shoulder, elbow and a straight wrist, segment masses and
/// lengths as fractions of body weight and stature, an external load held at the
/// hand's centre of mass. It gives the gravity torque the shoulder flexors supply to
/// hold a posture, and the share of it an assistive torque relieves.
#include <string>

#include "src/core/status.hpp"

namespace exo {

/// Model constants (all from the profile, keys `arm.*`); fractions are dimensionless.
struct ArmModelConfig {
  double arm_mass_fraction = 0;        ///< upper-arm mass / body mass (`arm.upper_mass_fraction`)
  double forearm_mass_fraction = 0;    ///< forearm mass / body mass (`arm.forearm_mass_fraction`)
  double hand_mass_fraction = 0;       ///< hand mass / body mass (`arm.hand_mass_fraction`)
  double arm_length_fraction = 0;      ///< upper-arm length / stature (`arm.upper_length_fraction`)
  double forearm_length_fraction = 0;  ///< forearm length / stature (`arm.forearm_length_fraction`)
  double hand_length_fraction = 0;     ///< hand length / stature (`arm.hand_length_fraction`)
  /// Upper-arm centre of mass from the shoulder / upper-arm length (`arm.upper_com_fraction`).
  double arm_com_fraction = 0;
  /// Forearm centre of mass from the elbow / forearm length (`arm.forearm_com_fraction`).
  double forearm_com_fraction = 0;
  /// Hand centre of mass from the wrist / hand length (`arm.hand_com_fraction`).
  double hand_com_fraction = 0;
  double load_mass_fraction = 0;  ///< default external load / body mass (`arm.load_mass_fraction`)
  double gravity_m_per_s2 = 0;    ///< gravitational acceleration, m/s² (`arm.gravity_m_per_s2`)

  /// Checks that every fraction lies in (0, 1] and that gravity is positive; the
  /// message names the offending `arm.*` key. Not real-time.
  Status validate() const;
};

/// The person the model is scaled to.
struct Anthropometry {
  double mass_kg = 0;   ///< body mass, kg
  double height_m = 0;  ///< stature, m

  /// Checks that mass and stature are positive; the message names `mass_kg` or
  /// `height_m`. Not real-time.
  Status validate() const;
};

/// Gravity torque at the shoulder, N·m: Σ m·g·x over upper arm, forearm, hand and
/// load, x being the horizontal distance of each centre of mass from the shoulder
/// (positive forward); the load (kg) acts at the hand's centre of mass.
/// `shoulder_deg` is shoulder flexion from the arm hanging down (0) through
/// horizontal forward (90) to overhead (180); `elbow_deg` is elbow flexion relative
/// to the upper arm (0 = straight). Positive = the torque the shoulder flexors must
/// supply to hold the posture (≥ 0 for shoulder 0..180 deg with a straight elbow).
/// Angles are reduced in degrees, so multiples of 90 deg give exact 0 and ±1 for
/// their sines. Real-time safe.
double shoulder_gravity_torque_Nm(const ArmModelConfig& config, const Anthropometry& anthro,
                                  double shoulder_deg, double elbow_deg, double load_kg) noexcept;

/// Moment of inertia of the arm and its load about the shoulder's flexion axis,
/// kg·m², for rotation of the whole arm at a fixed elbow angle. Project assumption:
/// upper arm and forearm are thin uniform rods, m·L²/12 about their own centres of
/// mass (at the `arm.*_com_fraction` points), moved to the shoulder by the parallel-
/// axis theorem (+ m·d², d the centre's distance from the shoulder); the hand and the
/// load are point masses at the hand's centre of mass. `elbow_deg` is elbow flexion
/// (0 = straight: the largest inertia). Real-time safe.
double shoulder_inertia_kg_m2(const ArmModelConfig& config, const Anthropometry& anthro, double elbow_deg,
                              double load_kg) noexcept;

/// Biological torque of one posture and the share an assistive torque relieves.
struct ArmTorqueReport {
  double bio_Nm = 0;                  ///< τbio: arm alone, N·m
  double bio_load_Nm = 0;             ///< τbio+load: arm holding the load, N·m
  double load_kg = 0;                 ///< the load used, kg
  double assist_Nm = 0;               ///< τassist, N·m
  double assist_pct_of_bio = 0;       ///< 100·τassist/τbio, % (0 when τbio is 0)
  double assist_pct_of_bio_load = 0;  ///< 100·τassist/τbio+load, % (0 when τbio+load is 0)
};

/// The report of one posture. A negative `load_kg` selects the paper's default load,
/// load_mass_fraction · mass_kg. A percentage whose torque is exactly 0 (the arm
/// hanging down) is reported as 0 % instead of a division by zero; a negative torque
/// gives a negative percentage. Real-time safe.
ArmTorqueReport arm_torque_report(const ArmModelConfig& config, const Anthropometry& anthro,
                                  double shoulder_deg, double elbow_deg, double load_kg,
                                  double assist_Nm) noexcept;

/// A short table, two decimals, numbers right-aligned under their column headings,
/// one '\n'-terminated line each:
///
///                         torque_Nm  assist_pct
///     arm                     11.11       45.01
///     arm + 3.75 kg load      35.33       14.15
///     assistance               5.00
///
/// Not real-time.
std::string format_arm_torque_report(const ArmTorqueReport& report);

/// One JSON line without a trailing newline:
/// {"type":"arm_torque","v":1,"bio_Nm":..,"bio_load_Nm":..,"load_kg":..,"assist_Nm":..,
///  "assist_pct_bio":..,"assist_pct_bio_load":..}; numbers in shortest round-trip form,
/// NaN and ±Inf written as null. Not real-time.
std::string arm_torque_report_json(const ArmTorqueReport& report);

}  // namespace exo
