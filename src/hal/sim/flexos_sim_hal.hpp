#pragma once
/// \file
/// The simulated Flexos hardware: per arm a subject (prescribed shoulder flexion q),
/// the SEA driven by the motor torque command and moved stiffly by q, and an arm
/// IMU; a simulated trunk inclination and the back IMU. Deterministic: the same seed,
/// profile and command sequence give the same readings bit for bit. No allocation
/// after configure().
///
/// Time: tick n (the number of write() calls so far) is t = n / loop.rate_Hz. read()
/// returns the readings at the present tick (computed once per tick); write() advances
/// each SEA by one period, the link following q(t) with q̇ and q̈ from the second-order
/// one-sided differences of q(t), q(t + dt), q(t + 2·dt) (so the link lands exactly
/// on q(t + dt)), with 0 N·m while the command's motor_enabled is false. q is held
/// within [subject.angle_min_deg, subject.angle_max_deg]. The IMUs read the true
/// angle and its rate (the same differences) plus their mounting offsets.
///
/// Ground truth in each frame (not a sensor): per arm the subject's shoulder effort
/// (effort_model.hpp) at the true q (the arm's inclination against gravity, what the
/// arm IMU measures), with q̈ from q(t), q(t + h), q(t + 2h), h =
/// `subject.accel_step_s`, the elbow and load of the subject's trajectory, and τ_exo =
/// the SEA's true joint torque τj at the start of the tick; and the load each arm
/// carries.
#include <array>
#include <atomic>
#include <cstdint>

#include "src/core/arm.hpp"
#include "src/hal/hal.hpp"
#include "src/hal/sim/effort_model.hpp"
#include "src/hal/sim/flexos_sim_config.hpp"
#include "src/hal/sim/imu_sim.hpp"
#include "src/hal/sim/sea_plant.hpp"
#include "src/hal/sim/subject_sim.hpp"

namespace exo {

class FlexosSimHal final : public Hal {
 public:
  /// `seed` drives the IMU noise (one derived stream per IMU: 0 back, 1 left arm,
  /// 2 right arm). Not real-time.
  explicit FlexosSimHal(uint64_t seed);
  /// Bound parameters point into the backend: it stays where it was configured.
  FlexosSimHal(const FlexosSimHal&) = delete;
  FlexosSimHal& operator=(const FlexosSimHal&) = delete;

  /// Reads and validates the config (see flexos_sim_config_from_profile); on success
  /// registers its keys in `params` (owner kHalOwner) and restarts at tick 0: the
  /// subject upright (trunk 0 deg), standing still with both arms at
  /// subject.angle_min_deg (down), SEAs at rest, IMU noise on and reseeded. On error
  /// nothing changes. Call once per ParamTable. Not real-time.
  Status configure(const Profile& profile, ParamTable* params) override;

  /// Checks that a profile would configure the simulator, touching nothing.
  /// Not real-time.
  static Status check_profile(const Profile& profile);

  /// Real-time safe.
  void read(SensorFrame* frame) noexcept override;
  /// Real-time safe.
  void write(const ActuatorCommand& command) noexcept override;
  /// kSimHold, kSimSine, kSimTrace, kSimLoad for the arms in the mask (as the H-PULSE
  /// simulator), a kSimTrace whose trace has a trunk_deg column also driving the
  /// trunk; kSimTrunk (a = trunk inclination, deg, blended like the arms);
  /// kSimWorn (flag) says whether the subject wears the exoskeleton (the SEA torque
  /// enters the effort only then); kSimNoise turns the three IMUs' noise on or off.
  /// Other kinds are ignored. Real-time safe.
  void apply(const LoopCommand& command) noexcept override;
  /// Hands the live constants to the models; no state changes. Real-time safe.
  void param_changed(int param_index) noexcept override;
  bool is_simulated() const noexcept override { return true; }
  /// Thread-safe (an atomic flag). See Hal.
  void emergency_stop() noexcept override { emergency_stop_.store(true, std::memory_order_release); }
  /// Real-time safe.
  void release_emergency_stop() noexcept override { emergency_stop_.store(false, std::memory_order_release); }

  uint64_t tick() const noexcept { return tick_; }
  double time_s() const noexcept { return static_cast<double>(tick_) * dt_s_; }
  /// The true shoulder flexion of an arm now, deg. Real-time safe.
  double true_angle_deg(Arm arm) const noexcept;
  /// The true trunk inclination now, deg. Real-time safe.
  double true_trunk_deg() const noexcept;
  /// An arm's simulated SEA. Real-time safe.
  const SeaPlant& plant(Arm arm) const noexcept { return plant_[static_cast<size_t>(index(arm))]; }

 private:
  /// Angle (deg), rate (deg/s) and acceleration (deg/s²) at t_s from q(t), q(t + dt),
  /// q(t + 2·dt).
  struct Motion {
    double angle_deg = 0, rate_dps = 0, accel_dps2 = 0;
  };
  Motion arm_motion(size_t i, double t_s) const noexcept;
  Motion trunk_motion(double t_s) const noexcept;
  Motion differences(double q0, double q1, double q2) const noexcept;
  double arm_angle_deg(size_t i, double t_s) const noexcept;
  void push_config() noexcept;
  double effort_Nm(size_t i, double t_s, double shoulder_deg) noexcept;

  uint64_t seed_;
  FlexosSimConfig config_;
  std::array<ShoulderEffort, kArmCount> effort_{};
  ParamFollower follower_;  ///< the device's arm model keys, when it binds them
  double dt_s_ = 0;
  uint64_t tick_ = 0;
  bool frame_fresh_ = false;
  bool worn_ = true;  ///< false (NO EXO): the exoskeleton's torque does not reach the arm
  SensorFrame frame_;
  std::atomic<bool> emergency_stop_{false};  ///< set by emergency_stop() from any thread
  std::array<SubjectSim, kArmCount> subject_{};
  SubjectSim trunk_;
  std::array<SeaPlant, kArmCount> plant_{};
  std::array<ImuSim, kArmCount> arm_imu_{};
  ImuSim back_imu_;
};

}  // namespace exo
