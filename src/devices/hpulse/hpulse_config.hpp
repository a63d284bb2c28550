#pragma once
/// \file
/// The H-PULSE device's constants and the profile keys they come from.
///
/// Keys the device binds (owner kDeviceOwner): `loop.rate_Hz`, `algo.*`,
/// `spindle.range_mm`, `spindle.mm_per_level`, `spring.*`; it also reads the table
/// `spring.shape`. `loop.rate_Hz` and `spindle.range_mm` are shared with the hardware
/// backend, which reads them from the profile without binding them (a key is bound
/// once per ParamTable); both are not live, so the two copies never disagree.
#include "src/algo/adaptive_algorithm.hpp"
#include "src/config/param_table.hpp"
#include "src/config/profile.hpp"
#include "src/core/status.hpp"
#include "src/devices/hpulse/spindle_levels.hpp"
#include "src/model/spring_torque.hpp"

namespace exo {

struct HpulseConfig {
  double loop_rate_Hz = 0;          ///< control loop rate, Hz (`loop.rate_Hz`)
  AdaptiveConfig algo;              ///< the algorithm's constants (`algo.*`)
  double mm_per_level = 0;          ///< spindle travel per level, mm (`spindle.mm_per_level`)
  /// Homing: the switch closed and the reading still for this long zeroes it, s
  /// (`spindle.home_settle_s`).
  double home_settle_s = 0;
  /// `spindle.range_mm`, `spring.peak_torque_min_Nm`, `spring.peak_torque_max_Nm`,
  /// table `spring.shape`.
  SpringConfig spring;
  /// Part of the peak torque that carries the box's own weight, N·m
  /// (`spring.box_weight_torque_Nm`); validation keeps it below the level-0 peak.
  double box_weight_torque_Nm = 0;

  /// The level grid. Real-time safe.
  SpindleLevels levels() const noexcept { return {algo.level_min, algo.level_max, mm_per_level}; }
  /// Loop ticks per algorithm sample, round(loop_rate_Hz / algo.fs_Hz). Real-time safe.
  int decimation() const noexcept;
};

/// Where a config's `algo.*` bindings landed in a ParamTable: [algo_begin, algo_end).
struct HpulseParamIndices {
  int algo_begin = -1;
  int algo_end = -1;
};

/// Registers every scalar key of HpulseConfig in `table` with targets inside *config
/// (live: the algo thresholds and `spring.*`; not live: `loop.rate_Hz`,
/// `algo.fs_Hz`, `algo.window_s`, `algo.level_min`, `algo.level_max`,
/// `spindle.range_mm`, `spindle.mm_per_level`). *config must outlive the table's use.
/// Not real-time.
HpulseParamIndices register_hpulse_params(HpulseConfig* config, ParamTable* table, int owner);

/// Cross-key checks (AdaptiveConfig::validate, whole decimation ratio, one spindle
/// step per level, torque ordering, the shape table); the message starts with the
/// offending key (`algo.fs_Hz: ...`, `tables.spring.shape.y[3]: ...`). Not real-time.
Status validate_hpulse_config(const HpulseConfig& config);

/// Reads and validates a complete config from an "hpulse" profile. Keys of other
/// components are allowed here (ParamTable::bind with refuse_unknown = false); the
/// runtime's own bind refuses keys that nothing binds. Messages start with the
/// profile's source. Not real-time.
Result<HpulseConfig> hpulse_config_from_profile(const Profile& profile);

}  // namespace exo
