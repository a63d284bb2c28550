#include "src/devices/hpulse/hpulse_config.hpp"

#include "src/core/number_text.hpp"
#include "src/devices/adaptive_params.hpp"

#include <charconv>
#include <climits>
#include <cmath>
#include <string>

#include "src/devices/device.hpp"

namespace exo {
namespace {

/// Tolerance of the whole-ratio checks (decimation, spindle steps).
constexpr double kWholeTolerance = 1e-9;

bool is_whole(double value) { return std::fabs(value - std::round(value)) <= kWholeTolerance; }

Status read_spring_shape(const Profile& profile, SpringConfig* spring) {
  const std::string where = "tables.spring.shape";
  const ProfileTable* table = profile.find_table("spring.shape");
  if (table == nullptr) return Status::Error(where + ": missing");
  if (table->x_unit != "deg")
    return Status::Error(where + ".x_unit: expected \"deg\", got \"" + table->x_unit + "\"");
  if (table->y_unit != "1")
    return Status::Error(where + ".y_unit: expected \"1\", got \"" + table->y_unit + "\"");
  spring->shape_x_deg = table->x;
  spring->shape_y = table->y;
  return Status::Ok();
}

Status validate_levels(const HpulseConfig& config) {
  if (!(config.loop_rate_Hz > 0))
    return Status::Error("loop.rate_Hz: must be positive (got " + number_text(config.loop_rate_Hz) + ")");
  const double ratio = config.loop_rate_Hz / config.algo.fs_Hz;
  if (!is_whole(ratio) || std::round(ratio) < 1)
    return Status::Error("algo.fs_Hz: loop.rate_Hz / algo.fs_Hz must be a whole number of ticks (" +
                         number_text(config.loop_rate_Hz) + " / " + number_text(config.algo.fs_Hz) + " = " +
                         number_text(ratio) + ")");
  if (!(config.mm_per_level > 0))
    return Status::Error("spindle.mm_per_level: must be positive (got " + number_text(config.mm_per_level) + ")");
  if (!(config.spring.range_mm > 0))
    return Status::Error("spindle.range_mm: must be positive (got " + number_text(config.spring.range_mm) + ")");
  const double steps = config.spring.range_mm / config.mm_per_level;
  if (!is_whole(steps))
    return Status::Error("spindle.mm_per_level: spindle.range_mm / spindle.mm_per_level must be a whole "
                         "number of level steps (" + number_text(config.spring.range_mm) + " / " +
                         number_text(config.mm_per_level) + " = " + number_text(steps) + ")");
  const double level_steps = config.algo.level_max - config.algo.level_min;
  if (std::round(steps) != level_steps)
    return Status::Error("algo.level_max: levels " + number_text(config.algo.level_min) + ".." +
                         number_text(config.algo.level_max) + " need " + number_text(level_steps) +
                         " spindle steps, but spindle.range_mm / spindle.mm_per_level = " + number_text(steps));
  return Status::Ok();
}

Status validate_spring(const HpulseConfig& config) {
  const SpringConfig& spring = config.spring;
  if (!(spring.peak_torque_min_Nm >= 0))
    return Status::Error("spring.peak_torque_min_Nm: must not be negative (got " +
                         number_text(spring.peak_torque_min_Nm) + ")");
  if (!(spring.peak_torque_max_Nm >= spring.peak_torque_min_Nm))
    return Status::Error("spring.peak_torque_max_Nm: must not be below spring.peak_torque_min_Nm (" +
                         number_text(spring.peak_torque_max_Nm) + " < " + number_text(spring.peak_torque_min_Nm) + ")");
  if (!(config.box_weight_torque_Nm >= 0 && config.box_weight_torque_Nm < spring.peak_torque_min_Nm))
    return Status::Error("spring.box_weight_torque_Nm: must lie in [0, spring.peak_torque_min_Nm), so that "
                         "level 0 still assists the arm (got " + number_text(config.box_weight_torque_Nm) + ")");
  if (spring.shape_x_deg.size() < 2 || spring.shape_x_deg.size() != spring.shape_y.size())
    return Status::Error("tables.spring.shape: needs x and y columns of equal length, at least 2 points");
  for (size_t i = 0; i < spring.shape_y.size(); ++i)
    if (!(spring.shape_y[i] >= 0 && spring.shape_y[i] <= 1))
      return Status::Error("tables.spring.shape.y[" + std::to_string(i) + "]: " + number_text(spring.shape_y[i]) +
                           " is outside [0, 1] (the shape is normalised)");
  return Status::Ok();
}

}  // namespace

int HpulseConfig::decimation() const noexcept {
  const double ratio = std::round(loop_rate_Hz / algo.fs_Hz);
  return ratio >= 1 && ratio <= INT_MAX ? static_cast<int>(ratio) : 1;
}

HpulseParamIndices register_hpulse_params(HpulseConfig* config, ParamTable* table, int owner) {
  constexpr bool kLive = true;
  constexpr bool kFixed = false;
  AdaptiveConfig& algo = config->algo;
  table->add("loop.rate_Hz", "Hz", kFixed, &config->loop_rate_Hz, owner);
  HpulseParamIndices indices;
  indices.algo_begin = static_cast<int>(table->bindings().size());
  register_adaptive_params(&algo, table, owner);
  indices.algo_end = static_cast<int>(table->bindings().size());
  table->add("spindle.range_mm", "mm", kFixed, &config->spring.range_mm, owner);
  table->add("spindle.mm_per_level", "mm", kFixed, &config->mm_per_level, owner);
  table->add("spindle.home_settle_s", "s", kFixed, &config->home_settle_s, owner);
  table->add("spring.peak_torque_min_Nm", "N·m", kLive, &config->spring.peak_torque_min_Nm, owner);
  table->add("spring.peak_torque_max_Nm", "N·m", kLive, &config->spring.peak_torque_max_Nm, owner);
  table->add("spring.box_weight_torque_Nm", "N·m", kLive, &config->box_weight_torque_Nm, owner);
  table->add_table("spring.shape");
  return indices;
}

Status validate_hpulse_config(const HpulseConfig& config) {
  if (Status s = config.algo.validate(); !s) return s;
  if (Status s = validate_levels(config); !s) return s;
  return validate_spring(config);
}

Result<HpulseConfig> hpulse_config_from_profile(const Profile& profile) {
  Result<HpulseConfig> bound = bind_config<HpulseConfig>(
      profile, "hpulse", [](HpulseConfig* config, ParamTable* table) { register_hpulse_params(config, table, kDeviceOwner); });
  if (!bound.ok()) return bound.status();
  HpulseConfig& config = bound.value();
  if (Status s = read_spring_shape(profile, &config.spring); !s) return s.prefixed(profile.source);
  if (Status s = validate_hpulse_config(config); !s) return s.prefixed(profile.source);
  return config;
}

}  // namespace exo
