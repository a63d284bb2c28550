#include "src/devices/hpulse/hpulse_device.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "src/model/spring_torque.hpp"

namespace exo {

Status HpulseDevice::configure(const Profile& profile, ParamTable* params) {
  Result<HpulseConfig> next = hpulse_config_from_profile(profile);
  if (!next.ok()) return next.status();
  config_ = std::move(next.value());
  indices_ = register_hpulse_params(&config_, params, kDeviceOwner);
  decimation_ = static_cast<uint64_t>(config_.decimation());
  mode_ = Mode::kOff;
  enabled_ = false;
  homing_ = false;
  const int level = config_.levels().clamp(static_cast<int>(config_.algo.level_min));
  for (ArmState& state : arm_) {
    state = ArmState{};
    state.algorithm = AdaptiveAlgorithm(config_.algo);
    state.difference.set_dt(1.0 / config_.algo.fs_Hz);
    state.level_cmd = level;
  }
  return Status::Ok();
}

Status HpulseDevice::check_profile(const Profile& profile) {
  return hpulse_config_from_profile(profile).status();
}

ActuatorCommand HpulseDevice::update(const SensorFrame& in, uint64_t tick, double /*dt_s*/,
                                     RecordSink& records) noexcept {
  const bool sample_now = tick % decimation_ == 0;
  ActuatorCommand command;
  for (Arm arm : kArms) {
    const size_t i = static_cast<size_t>(index(arm));
    ArmState& state = arm_[i];
    const ArmSensors& sensors = in.arm[i];
    const bool spindle_ok = sensors.spindle_sensor_ok && std::isfinite(sensors.spindle_mm);
    state.reading_valid = sensors.valid && spindle_ok;
    if (sensors.valid) state.theta_deg = sensors.theta_deg;
    if (sensors.valid && spindle_ok) state.spring_mm = sensors.spindle_mm;
    if (!spindle_ok) {
      state.homed = false;
      state.seeking_home = false;
    }
    if (state.seeking_home) update_homing(state, sensors);
    if (sample_now) sample_algorithm(arm, tick, records);
    command.arm[i] = actuation(state);
  }
  if (homing_) {
    bool seeking = false;
    for (const ArmState& state : arm_) seeking = seeking || state.seeking_home;
    homing_ = seeking;
  }
  return command;
}

void HpulseDevice::update_homing(ArmState& state, const ArmSensors& sensors) noexcept {
  if (!sensors.home_switch || sensors.spindle_mm != state.settle_mm) {
    state.settle_mm = sensors.spindle_mm;
    state.settle_ticks = 0;
    return;
  }
  const double settle_ticks = std::max(1.0, std::round(config_.home_settle_s * config_.loop_rate_Hz));
  if (++state.settle_ticks < static_cast<uint64_t>(settle_ticks)) return;
  state.spring_mm = 0;
  state.homed = true;
  state.seeking_home = false;
  state.set_zero = true;
}

void HpulseDevice::position_lost(Arm arm) noexcept {
  ArmState& state = arm_[static_cast<size_t>(index(arm))];
  state.homed = false;
  state.seeking_home = false;
}

bool HpulseDevice::homing_required(Arm arm) const noexcept { return !arm_[static_cast<size_t>(index(arm))].homed; }

void HpulseDevice::sample_algorithm(Arm arm, uint64_t tick, RecordSink& records) noexcept {
  ArmState& state = arm_[static_cast<size_t>(index(arm))];
  double theta_deg = 0;
  double rate_dps = 0;
  if (!state.difference.push(state.theta_deg, &theta_deg, &rate_dps)) return;
  state.theta_dot_dps = rate_dps;
  WindowResult result;
  if (!state.algorithm.push(theta_deg, rate_dps, &result)) return;
  Record record;
  record.kind = RecordKind::kWindow;
  record.window.tick = tick;
  record.window.t_s = static_cast<double>(tick) / config_.loop_rate_Hz;
  record.window.arm = arm;
  record.window.result = result;
  records.push(record);
  if (mode_ == Mode::kAdaptive) state.level_cmd = result.level;
}

ArmActuation HpulseDevice::actuation(ArmState& state) const noexcept {
  ArmActuation out;
  out.spindle_target_mm = state.spring_mm;
  if (state.set_zero) {
    out.spindle_set_zero = true;  // once, where the switch closed: the spindle stops there
    state.set_zero = false;
    return out;
  }
  if (state.seeking_home) {
    // Past the home end: the servo runs onto the switch at its speed limit.
    out.spindle_target_mm = state.spring_mm - config_.spring.range_mm;
    out.spindle_enabled = true;
    return out;
  }
  if (!enabled_ || mode_ == Mode::kOff || !state.homed) return out;
  out.spindle_target_mm = config_.levels().position_mm(state.level_cmd);
  out.spindle_enabled = true;
  return out;
}

void HpulseDevice::apply(const LoopCommand& command) noexcept {
  switch (command.kind) {
    case CommandKind::kSetMode:
      mode_ = command.mode;
      break;
    case CommandKind::kEnable:
      enabled_ = command.flag && !homing_;
      if (!command.flag) {
        // A disable (the operator's, or the loop's after a fault) ends a homing run:
        // the arms not homed yet stay required.
        homing_ = false;
        for (ArmState& state : arm_) state.seeking_home = false;
      }
      break;
    case CommandKind::kHome:
      if (enabled_) break;
      for (ArmState& state : arm_) {
        state.seeking_home = true;
        state.settle_ticks = 0;
      }
      homing_ = true;
      break;
    case CommandKind::kSetLevel: {
      if (mode_ != Mode::kFixed) break;
      const int level = config_.levels().clamp(command.level);
      for (Arm arm : kArms)
        if (command.arms.has(arm)) arm_[static_cast<size_t>(index(arm))].level_cmd = level;
      break;
    }
    default:
      break;
  }
}

void HpulseDevice::param_changed(int param_index) noexcept {
  if (param_index < indices_.algo_begin || param_index >= indices_.algo_end) return;
  for (ArmState& state : arm_) state.algorithm.reconfigure(config_.algo);
}

void HpulseDevice::fill(Sample* sample) const noexcept {
  sample->mode = mode_;
  const SpindleLevels levels = config_.levels();
  for (Arm arm : kArms) {
    const size_t i = static_cast<size_t>(index(arm));
    const ArmState& state = arm_[i];
    ArmSample& out = sample->arm[i];
    out.theta_deg = state.theta_deg;
    out.theta_dot_dps = state.theta_dot_dps;
    out.level_cmd = state.level_cmd;
    out.level = state.reading_valid && state.homed ? levels.nearest(state.spring_mm) : -1;
    out.spring_mm = state.spring_mm;
    out.tau_Nm = spring_torque_Nm(config_.spring, state.theta_deg, state.spring_mm);
  }
}

}  // namespace exo
