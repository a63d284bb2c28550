#include "src/hal/sim/spindle_sim.hpp"

#include <algorithm>
#include <cmath>

namespace exo {

void SpindleSim::reset(double position_mm) noexcept {
  position_mm_ = std::clamp(position_mm, 0.0, config_.range_mm);
  velocity_mm_per_s_ = 0;
  set_block(NAN);
}

void SpindleSim::step(double target_mm, bool enabled, double dt_s) noexcept {
  double desired_mm_per_s = 0;
  if (enabled && std::isfinite(target_mm)) {
    const double error_mm = std::clamp(target_mm, 0.0, config_.range_mm) - position_mm_;
    desired_mm_per_s = std::clamp(config_.position_gain_1_per_s * error_mm, -config_.speed_mm_per_s,
                                  config_.speed_mm_per_s);
  }
  move(desired_mm_per_s, config_.accel_mm_per_s2 * dt_s, dt_s);
}

void SpindleSim::quick_stop(double dt_s) noexcept { move(0.0, config_.quick_stop_mm_per_s2 * dt_s, dt_s); }

void SpindleSim::stall() noexcept { velocity_mm_per_s_ = 0; }

void SpindleSim::set_block(double block_mm) noexcept {
  block_mm_ = block_mm;
  block_side_ = std::isnan(block_mm) ? 0 : (position_mm_ <= block_mm ? 1 : -1);
}

void SpindleSim::move(double desired_mm_per_s, double max_change_mm_per_s, double dt_s) noexcept {
  velocity_mm_per_s_ += std::clamp(desired_mm_per_s - velocity_mm_per_s_, -max_change_mm_per_s, max_change_mm_per_s);
  position_mm_ += velocity_mm_per_s_ * dt_s;
  if (position_mm_ < 0) {
    position_mm_ = 0;
    velocity_mm_per_s_ = std::max(velocity_mm_per_s_, 0.0);
  } else if (position_mm_ > config_.range_mm) {
    position_mm_ = config_.range_mm;
    velocity_mm_per_s_ = std::min(velocity_mm_per_s_, 0.0);
  }
  if (block_side_ > 0 && position_mm_ > block_mm_) {
    position_mm_ = block_mm_;
    velocity_mm_per_s_ = std::min(velocity_mm_per_s_, 0.0);
  } else if (block_side_ < 0 && position_mm_ < block_mm_) {
    position_mm_ = block_mm_;
    velocity_mm_per_s_ = std::max(velocity_mm_per_s_, 0.0);
  }
}

double SpindleSim::encoder_mm() const noexcept {
  return std::round(position_mm_ / config_.encoder_resolution_mm) * config_.encoder_resolution_mm;
}

bool SpindleSim::home_switch() const noexcept { return position_mm_ <= config_.switch_band_mm; }

bool SpindleSim::end_switch() const noexcept {
  if (position_mm_ >= config_.range_mm - config_.switch_band_mm) return true;
  return block_side_ != 0 && std::fabs(position_mm_ - block_mm_) <= config_.switch_band_mm;
}

}  // namespace exo
