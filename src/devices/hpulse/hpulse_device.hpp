#pragma once
/// \file
/// The H-PULSE device: per arm, the kinematics-based adaptive algorithm on the
/// shoulder angle, and the spindle target that sets the spring pre-tension.
///
/// Modes (per device, both arms):
/// - off: the spindles are idle (disabled, they stop and hold where they are). The
///   algorithm keeps running and its window records still appear, so a researcher
///   can watch it without the springs moving; the commanded level stays as it was.
/// - fixed: each arm's spindle goes to its fixed level. Entering fixed keeps each
///   arm's present commanded level as its fixed level; kSetLevel changes it.
/// - adaptive: each arm's commanded level becomes its algorithm's level when a window
///   closes (until then it keeps the level it had).
///
/// Timing: every decimation() ticks (tick % n == 0) the latest angle goes through the
/// central difference (dt = 1 / algo.fs_Hz, one sample delay) and the aligned pair
/// into the arm's algorithm. With the shipped profile the first window closes at tick
/// 6000 (the pair of sample 599 is complete when sample 600 arrives).
///
/// A reading flagged invalid leaves the last valid angle and spindle position in
/// place (the algorithm keeps sampling the held angle) and reports the level as −1
/// (unknown) until a valid reading arrives.
///
/// Enable: the spindles move only while enabled (kEnable) and in fixed or adaptive
/// mode; disabled after configure. Position: when the position sensor gives no
/// reading, or the supervisor reports the position uncertain (position_lost), that
/// arm requires homing: its level reads −1 and its spindle does not move in fixed or
/// adaptive mode until `home` (kHome, accepted while disabled) has driven it onto its
/// home end, where — its switch closed and the reading still for
/// `spindle.home_settle_s` — the drive's encoder is set to 0 (spindle_set_zero). A homing run drives both arms and ends when
/// each found its switch, or its sensor failed meanwhile, or at a disable (the
/// operator's, or the loop's when a fault latches): the arms not homed stay required.
#include <array>
#include <cstdint>

#include "src/algo/adaptive_algorithm.hpp"
#include "src/core/arm.hpp"
#include "src/devices/device.hpp"
#include "src/devices/hpulse/hpulse_config.hpp"

namespace exo {

class HpulseDevice final : public Device {
 public:
  HpulseDevice() = default;
  /// Bound parameters point into the device: it stays where it was configured.
  HpulseDevice(const HpulseDevice&) = delete;
  HpulseDevice& operator=(const HpulseDevice&) = delete;

  const char* name() const noexcept override { return "hpulse"; }

  /// Reads and validates the H-PULSE config (see hpulse_config_from_profile); on
  /// success registers its keys in `params` (owner kDeviceOwner, targets inside this
  /// device) and resets the state: mode off, levels at algo.level_min, empty windows.
  /// On error nothing is registered and the device is unchanged. The caller then
  /// binds `params` once the backend registered its keys too (refusing unknown keys);
  /// if that bind fails, the device must be discarded. Call once per ParamTable.
  /// Not real-time.
  Status configure(const Profile& profile, ParamTable* params) override;

  /// Checks that a profile would configure an H-PULSE device, without touching any
  /// device: the console calls it before `set` (on a copy of the running profile with
  /// the new value) and before `profile load`. Not real-time.
  static Status check_profile(const Profile& profile);

  /// Real-time safe.
  ActuatorCommand update(const SensorFrame& in, uint64_t tick, double dt_s,
                         RecordSink& records) noexcept override;
  /// kSetMode; kSetLevel (arms in the mask, fixed mode only: the console refuses it
  /// otherwise; the level is clamped to the level range as a last guard). Other kinds
  /// are ignored. Pushes no record. Real-time safe.
  void apply(const LoopCommand& command) noexcept override;
  /// After a live `algo.*` change both algorithms take the new constants and their
  /// current windows restart (the samples gathered so far are dropped; the window
  /// index continues). `spring.*` changes take effect at the next fill(). Real-time safe.
  void param_changed(int param_index) noexcept override;
  /// Mode and, per arm, the latest angle, algorithm-rate velocity, commanded level,
  /// reached level (nearest to the measured spindle position), spindle position and
  /// spring torque. Leaves tick and t_s to the caller. Real-time safe.
  void fill(Sample* sample) const noexcept override;

  const HpulseConfig& config() const noexcept { return config_; }
  Mode mode() const noexcept { return mode_; }
  bool enabled() const noexcept override { return enabled_; }
  bool homing() const noexcept override { return homing_; }
  void position_lost(Arm arm) noexcept override;
  bool homing_required(Arm arm) const noexcept override;

 private:
  struct ArmState {
    AdaptiveAlgorithm algorithm{AdaptiveConfig{}};
    CentralDifference difference{0.0};
    double theta_deg = 0;      ///< latest valid measured angle, deg
    double theta_dot_dps = 0;  ///< latest algorithm-rate velocity, deg/s
    double spring_mm = 0;      ///< latest valid measured spindle position, mm
    bool reading_valid = false;
    int level_cmd = 0;
    bool homed = true;         ///< false: position unknown until `home`
    bool set_zero = false;     ///< the home switch was reached: zero the encoder now
    double settle_mm = 0;      ///< homing: the reading while settling on the switch, mm
    uint64_t settle_ticks = 0; ///< homing: ticks the reading has stayed at settle_mm
    bool seeking_home = false; ///< this arm moves toward its home switch
  };

  void sample_algorithm(Arm arm, uint64_t tick, RecordSink& records) noexcept;
  ArmActuation actuation(ArmState& state) const noexcept;
  void update_homing(ArmState& state, const ArmSensors& sensors) noexcept;

  HpulseConfig config_;
  HpulseParamIndices indices_;
  uint64_t decimation_ = 1;
  Mode mode_ = Mode::kOff;
  bool enabled_ = false;
  bool homing_ = false;
  std::array<ArmState, kArmCount> arm_;
};

}  // namespace exo
