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
///
/// Diagnostics in each frame: angle_rx_t_s (trunk_rx_t_s) = the tick at which the arm
/// (back) IMU's present output came out; current_A = the torque the plant applied in
/// the last period / KT (`drive.torque_constant_Nm_per_A`; 0 with the motor off);
/// drive_rx_t_s = t (the drive answers every tick); no missed cycles;
/// emergency_stopped = the emergency flag. While the flag is set write() applies
/// 0 N·m (motor off) whatever the command says.
///
/// Injected faults (kSimFault, sim_fault_injector.hpp), per targeted arm (the IMU
/// classes also on the back IMU: trunk_deg, trunk_rate_dps, trunk_rx_t_s): imu_nan
/// (imu_q_deg, imu_rate_dps NaN), imu_frozen (the values held, the rx time advancing
/// at the IMU's rate), imu_jump (imu_q_deg + magnitude), imu_stale (values and rx time
/// held), imu_saturation (imu_rate_dps = +imu.rate_range_dps), encoder_wrap
/// (motor_rad + magnitude · `safety.encoder_range_rad` during the fault: a roll-over
/// and back), sea_stuck (deflection_rad held), overcurrent (current_A + magnitude),
/// cmd_nan, gain_x10, sign_flip (tamper(): the command's motor_torque_Nm NaN, times
/// the magnitude, negated), drive_timeout (current_A and drive_rx_t_s held; the
/// plant keeps the last torque the drive received before it and ignores new ones,
/// but motor_enabled false, the STO line, or the emergency flag still cut it to
/// 0 N·m); device-wide: overrun_burst, loop_hang, clock_step as in the H-PULSE
/// simulator. The IMU noise draws the same numbers with or without faults.
#include <array>
#include <atomic>
#include <cstdint>

#include "src/core/arm.hpp"
#include "src/hal/hal.hpp"
#include "src/hal/sim/effort_model.hpp"
#include "src/hal/sim/flexos_sim_config.hpp"
#include "src/hal/sim/imu_sim.hpp"
#include "src/hal/sim/sea_plant.hpp"
#include "src/hal/sim/sim_fault_injector.hpp"
#include "src/hal/sim/subject_sim.hpp"
#include "src/hal/sim/exact_memo.hpp"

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
  /// enters the effort only then); kSimNoise turns the three IMUs' noise on or off;
  /// kSimFault adds or removes injections (sim_fault_injector.hpp; H-PULSE classes
  /// are refused). Other kinds are ignored. Real-time safe.
  void apply(const LoopCommand& command) noexcept override;
  /// Hands the live constants to the models; no state changes. Real-time safe.
  void param_changed(int param_index) noexcept override;
  bool is_simulated() const noexcept override { return true; }
  /// Thread-safe (an atomic flag). See Hal.
  void emergency_stop() noexcept override { emergency_stop_.store(true, std::memory_order_release); }
  /// Real-time safe.
  void release_emergency_stop() noexcept override { emergency_stop_.store(false, std::memory_order_release); }
  /// Applies the injected cmd_nan, gain_x10 (the first acting on the arm) and
  /// sign_flip acting at the present tick to the targeted arms' motor_torque_Nm;
  /// leaves the command alone without them. Real-time safe.
  void tamper(ActuatorCommand* command) noexcept override;

  uint64_t tick() const noexcept { return tick_; }
  double time_s() const noexcept { return static_cast<double>(tick_) * dt_s_; }
  /// The true shoulder flexion of an arm now, deg. Real-time safe.
  double true_angle_deg(Arm arm) const noexcept;
  /// The true trunk inclination now, deg. Real-time safe.
  double true_trunk_deg() const noexcept;
  /// An arm's simulated SEA. Real-time safe.
  const SeaPlant& plant(Arm arm) const noexcept { return plant_[static_cast<size_t>(index(arm))]; }
  /// The motor torque an arm's plant applied in the last period, N·m. Real-time safe.
  double applied_torque_Nm(Arm arm) const noexcept { return applied_Nm_[static_cast<size_t>(index(arm))]; }
  /// The injections (read-only: tests, the soak campaign). Real-time safe.
  const SimFaultInjector& faults() const noexcept { return faults_; }
  /// Injections acting at the present tick. Real-time safe.
  int active_fault_count() const noexcept { return faults_.active_count(tick_); }

 private:
  /// Angle (deg), rate (deg/s) and acceleration (deg/s²) at t_s from q(t), q(t + dt),
  /// q(t + 2·dt).
  struct Motion {
    double angle_deg = 0, rate_dps = 0, accel_dps2 = 0;
  };
  Motion arm_motion(size_t i, double t_s) noexcept;
  Motion trunk_motion(double t_s) const noexcept;
  Motion differences(double q0, double q1, double q2) const noexcept;
  double arm_angle_deg(size_t i, double t_s) const noexcept;
  /// arm_angle_deg through the arm's memo (see angle_memo_).
  double memo_angle_deg(size_t i, double t_s) noexcept;
  /// Forgets the memos (the trajectories or their clamp changed).
  void clear_angle_memos() noexcept;
  void push_config() noexcept;
  double effort_Nm(size_t i, double t_s, double shoulder_deg) noexcept;
  bool fault_active(SimFaultClass cls, SimFaultTarget target) const noexcept {
    return faults_.active(cls, target, tick_);
  }
  /// One IMU's angle, rate and rx time in the frame, with its injected faults.
  void imu_reading(SimFaultTarget target, const ImuSim& imu, double output_t_s, double* angle_deg,
                   double* rate_dps, double* rx_t_s) const noexcept;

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
  /// arm_angle_deg(i, t) by t, per arm: cleared whenever a subject or the config
  /// changes (configure, push_config, apply).
  std::array<ExactMemo, kArmCount> angle_memo_{};
  SubjectSim trunk_;
  std::array<SeaPlant, kArmCount> plant_{};
  std::array<ImuSim, kArmCount> arm_imu_{};
  ImuSim back_imu_;
  double back_imu_output_t_s_ = 0;                    ///< when the back IMU's present output came out, s
  std::array<double, kArmCount> arm_imu_output_t_s_{};  ///< the same for the arm IMUs, s
  std::array<double, kArmCount> drive_setpoint_Nm_{};   ///< the torque each drive last received, N·m
  std::array<double, kArmCount> applied_Nm_{};          ///< the torque each plant applied last period, N·m
  std::array<double, kArmCount> drive_current_A_{};     ///< each drive's last reported current (no fault added), A
  SimFaultInjector faults_;
};

}  // namespace exo
