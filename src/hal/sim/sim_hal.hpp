#pragma once
/// \file
/// The simulated H-PULSE hardware: per arm a subject (prescribed shoulder angle), a
/// joint angle sensor and a spindle drive. Deterministic: the same seed, profile and
/// command sequence give the same readings bit for bit. No allocation after
/// configure().
///
/// Time: tick n (the number of write() calls so far) is t = n / loop.rate_Hz. read()
/// returns the readings at the present tick (computed once per tick, so reading twice
/// gives the same frame); write() moves every spindle by one period and starts the
/// next tick. A kSim* command applied before read() is seen by that tick's reading.
///
/// Ground truth in each frame (not a sensor): per arm the subject's shoulder effort
/// (effort_model.hpp) at the true angle, with q̈ from q(t), q(t + h), q(t + 2h),
/// h = `subject.accel_step_s`, the elbow and load of the subject's trajectory, and
/// τ_exo = the spring torque at the true angle and the true spindle position (the
/// device's spring model, src/model/spring_torque.hpp); and the load each arm carries.
///
/// Diagnostics in each frame: the angle sensor delivers a reading every tick
/// (angle_rx_t_s = t); the spindle's home and end switches (spindle_sim.hpp); no
/// missed cycles; emergency_stopped = the emergency flag. While the flag is set (and
/// whenever a command asks for spindle_quick_stop) write() quick-stops the spindle
/// whatever the command says.
///
/// Injected faults (kSimFault, sim_fault_injector.hpp), per targeted arm: imu_nan
/// (theta_deg NaN), imu_jump (theta_deg + magnitude), imu_stale (theta_deg and
/// angle_rx_t_s keep the last reading before it), spindle_stall (the spindle does not
/// move), spindle_endstop (a block at magnitude mm: spindle_sim.hpp),
/// spindle_sensor_lost (spindle_sensor_ok false, spindle_mm NaN; when it ends the
/// encoder reads magnitude mm more than the true position, for good: homing on the
/// home switch, which reads the true position, re-zeroes it); device-wide:
/// overrun_burst (missed_cycles = round(magnitude) each tick), loop_hang (the first
/// read() at or after its onset busy-waits its duration of wall time), clock_step
/// (wall_clock.hpp). The sensor noise draws the same numbers with or without faults.
#include <array>
#include <atomic>
#include <cstdint>

#include "src/core/arm.hpp"
#include "src/hal/hal.hpp"
#include "src/hal/sim/effort_model.hpp"
#include "src/hal/sim/angle_sensor_sim.hpp"
#include "src/hal/sim/sim_config.hpp"
#include "src/hal/sim/sim_fault_injector.hpp"
#include "src/hal/sim/spindle_sim.hpp"
#include "src/hal/sim/subject_sim.hpp"

namespace exo {

class SimHal final : public Hal {
 public:
  /// `seed` drives the sensor noise (one derived stream per arm). Not real-time.
  explicit SimHal(uint64_t seed);
  /// Bound parameters point into the backend: it stays where it was configured.
  SimHal(const SimHal&) = delete;
  SimHal& operator=(const SimHal&) = delete;

  /// Reads and validates the simulator's config (see sim_config_from_profile); on
  /// success registers its keys in `params` (owner kHalOwner) and restarts at tick 0:
  /// arms at rest at subject.angle_min_deg (arms down), spindles at 0 mm, sensor noise
  /// on, noise streams reseeded. On error nothing changes. Call once per ParamTable.
  /// Not real-time.
  Status configure(const Profile& profile, ParamTable* params) override;

  /// Checks that a profile would configure the simulator, touching nothing (the
  /// console's check before `set` and `profile load`). Not real-time.
  static Status check_profile(const Profile& profile);

  /// Real-time safe.
  void read(SensorFrame* frame) noexcept override;
  /// Moves the spindles; spindle_set_zero sets that arm's encoder to read 0 mm at the
  /// present position (the drive's homing), dropping any offset of lost counts.
  /// Real-time safe.
  void write(const ActuatorCommand& command) noexcept override;
  /// kSimHold (a = angle), kSimSine (a = mean, b = amplitude, c = period) and
  /// kSimTrace (the arm's own columns, or the trace's only arm's columns for both
  /// arms; ignored for an arm the trace cannot drive; the trace must outlive its use)
  /// and kSimLoad (a = kg) for the arms in the mask, starting now; kSimWorn (flag)
  /// says whether the subject wears the exoskeleton (the spring torque enters the
  /// effort only then); kSimNoise turns both sensors' noise on or off. Other kinds
  /// (and a trace's trunk column: this simulator has no trunk) are ignored. kSimFault
  /// adds or removes injections (sim_fault_injector.hpp; Flexos classes and the back
  /// IMU are refused). Real-time safe.
  void apply(const LoopCommand& command) noexcept override;
  /// Hands the (possibly changed) live constants to the models; no state changes.
  /// Real-time safe.
  void param_changed(int param_index) noexcept override;
  bool is_simulated() const noexcept override { return true; }
  /// Thread-safe (an atomic flag). See Hal.
  void emergency_stop() noexcept override { emergency_stop_.store(true, std::memory_order_release); }
  /// Real-time safe.
  void release_emergency_stop() noexcept override { emergency_stop_.store(false, std::memory_order_release); }

  /// The present tick and its time, s. Real-time safe.
  uint64_t tick() const noexcept { return tick_; }
  double time_s() const noexcept { return static_cast<double>(tick_) / config_.loop_rate_Hz; }
  /// The true (noise-free) angle of an arm now, deg. Real-time safe.
  double true_angle_deg(Arm arm) const noexcept;
  /// The true spindle position of an arm now, mm. Real-time safe.
  double true_spindle_mm(Arm arm) const noexcept { return spindle_[static_cast<size_t>(index(arm))].position_mm(); }
  /// The true spindle velocity of an arm now, mm/s. Real-time safe.
  double true_spindle_mm_per_s(Arm arm) const noexcept {
    return spindle_[static_cast<size_t>(index(arm))].velocity_mm_per_s();
  }
  /// The injections (read-only: tests, the soak campaign). Real-time safe.
  const SimFaultInjector& faults() const noexcept { return faults_; }
  /// Injections acting at the present tick. Real-time safe.
  int active_fault_count() const noexcept { return faults_.active_count(tick_); }

 private:
  void push_config() noexcept;
  double effort_Nm(size_t i, double t_s, double shoulder_deg) noexcept;
  /// Processes the injections' onsets and ends due at the present tick and places the
  /// spindle blocks. Idempotent within a tick.
  void begin_tick() noexcept;
  bool fault_active(SimFaultClass cls, size_t arm) const noexcept {
    return faults_.active(cls, static_cast<SimFaultTarget>(arm), tick_);
  }

  uint64_t seed_;
  SimConfig config_;
  std::array<ShoulderEffort, kArmCount> effort_{};
  ParamFollower follower_;  ///< the device's arm model and spring keys, when it binds them
  double dt_s_ = 0;
  uint64_t tick_ = 0;
  bool frame_fresh_ = false;
  bool worn_ = true;  ///< false (NO EXO): the exoskeleton's torque does not reach the arm
  SensorFrame frame_;
  std::atomic<bool> emergency_stop_{false};  ///< set by emergency_stop() from any thread
  std::array<SubjectSim, kArmCount> subject_{};
  std::array<AngleSensorSim, kArmCount> sensor_{};
  std::array<SpindleSim, kArmCount> spindle_{};
  SimFaultInjector faults_;
  /// What each spindle encoder reads above the true position since a lost sensor, mm.
  std::array<double, kArmCount> encoder_offset_mm_{};
};

}  // namespace exo
