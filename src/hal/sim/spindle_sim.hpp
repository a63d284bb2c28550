#pragma once
/// \file
/// Simulated spindle drive + servomotor of one H-PULSE box, position-controlled on
/// its incremental encoder by the low-level layer.
///
/// Each step: desired velocity = clamp(gain · (target − position), ±speed); the
/// velocity moves toward it by at most accel · dt; position += velocity · dt, kept in
/// [0, range] (the velocity stops at an end). Disabled, the desired velocity is 0:
/// the spindle decelerates to rest at the acceleration limit and holds. With
/// gain · speed ≤ accel and gain · dt ≤ 1 (validate_sim_config) it never passes a
/// target it approaches. A quick stop decelerates to rest at the quick-stop rate
/// instead and holds.
///
/// Switches: the home switch is closed within switch_band of 0 mm, the end switch
/// within switch_band of the range, or of a block (an obstacle the spindle cannot
/// pass, the simulator's `spindle_endstop` fault).
namespace exo {

/// Spindle constants (`spindle.*`).
struct SpindleSimConfig {
  double range_mm = 0;               ///< travel, mm (`spindle.range_mm`)
  double speed_mm_per_s = 0;         ///< speed limit, mm/s
  double accel_mm_per_s2 = 0;        ///< acceleration limit, mm/s²
  double position_gain_1_per_s = 0;  ///< position loop gain, 1/s
  double encoder_resolution_mm = 0;  ///< encoder quantum, mm
  double quick_stop_mm_per_s2 = 0;   ///< deceleration of a quick stop (HOLD), mm/s² (`spindle.quick_stop_mm_per_s2`)
  double switch_band_mm = 0;         ///< the home/end switches close within this of their end, mm (`spindle.switch_band_mm`)
};

class SpindleSim {
 public:
  /// Replaces the constants, keeping position, velocity and block. Real-time safe.
  void set_config(const SpindleSimConfig& config) noexcept { config_ = config; }
  /// At rest at `position_mm`, no block. Real-time safe.
  void reset(double position_mm) noexcept;
  /// Advances by dt_s toward target_mm (clamped to the travel); a non-finite target
  /// counts as disabled. Real-time safe.
  void step(double target_mm, bool enabled, double dt_s) noexcept;
  /// Advances by dt_s in a quick stop: the velocity goes to 0 at
  /// quick_stop_mm_per_s2, then the spindle holds. Real-time safe.
  void quick_stop(double dt_s) noexcept;
  /// One period stalled (the spindle jammed): velocity 0, the position unchanged.
  /// Real-time safe.
  void stall() noexcept;
  /// Puts a block at block_mm that the spindle cannot pass from the side it is on now
  /// (NaN: no block). Real-time safe.
  void set_block(double block_mm) noexcept;

  double position_mm() const noexcept { return position_mm_; }
  double velocity_mm_per_s() const noexcept { return velocity_mm_per_s_; }
  /// The block's position, mm (NaN: none).
  double block_mm() const noexcept { return block_mm_; }
  /// The encoder's reading: the position rounded to the encoder quantum. Real-time safe.
  double encoder_mm() const noexcept;
  /// Position ≤ switch_band. Real-time safe.
  bool home_switch() const noexcept;
  /// Position ≥ range − switch_band, or within switch_band of the block. Real-time safe.
  bool end_switch() const noexcept;

 private:
  /// Velocity toward desired by at most max_change_mm_per_s, then the position, kept
  /// within the travel and on its side of the block.
  void move(double desired_mm_per_s, double max_change_mm_per_s, double dt_s) noexcept;

  SpindleSimConfig config_;
  double position_mm_ = 0;
  double velocity_mm_per_s_ = 0;
  double block_mm_ = __builtin_nan("");
  int block_side_ = 0;  ///< +1: the block is above the spindle, −1: below, 0: no block
};

}  // namespace exo
