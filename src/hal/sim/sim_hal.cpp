#include "src/hal/sim/sim_hal.hpp"

#include <utility>

#include "src/core/rng.hpp"
#include "src/devices/device.hpp"
#include "src/hal/sim/effort_model.hpp"

namespace exo {

SimHal::SimHal(uint64_t seed) : seed_(seed) {}

Status SimHal::configure(const Profile& profile, ParamTable* params) {
  Result<SimConfig> next = sim_config_from_profile(profile);
  if (!next.ok()) return next.status();
  config_ = std::move(next.value());
  register_sim_params(&config_, params, kHalOwner);
  follower_.clear();
  config_.effort.bind_or_follow(params, &follower_, kHalOwner);
  constexpr bool kLive = true;
  follower_.bind_or_follow(params, "spring.peak_torque_min_Nm", "N·m", kLive, &config_.spring.peak_torque_min_Nm,
                           kHalOwner);
  follower_.bind_or_follow(params, "spring.peak_torque_max_Nm", "N·m", kLive, &config_.spring.peak_torque_max_Nm,
                           kHalOwner);
  dt_s_ = 1.0 / config_.loop_rate_Hz;
  tick_ = 0;
  frame_fresh_ = false;
  worn_ = true;
  push_config();
  for (ShoulderEffort& effort : effort_) effort.invalidate();
  for (Arm arm : kArms) {
    const size_t i = static_cast<size_t>(index(arm));
    subject_[i].reset(config_.angle_min_deg);
    sensor_[i].reseed(Rng::derive(seed_, i));
    sensor_[i].set_noise(true);
    spindle_[i].reset(0.0);
  }
  return Status::Ok();
}

Status SimHal::check_profile(const Profile& profile) { return sim_config_from_profile(profile).status(); }

void SimHal::push_config() noexcept {
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
    subject_[i].set_transition(config_.transition_s);
    sensor_[i].set_config(config_.sensor());
    spindle_[i].set_config(config_.spindle);
  }
}

double SimHal::effort_Nm(size_t i, double t_s, double shoulder_deg) noexcept {
  const SubjectSim& subject = subject_[i];
  const double h_s = config_.accel_step_s;
  ArmEffortState state;
  state.shoulder_deg = shoulder_deg;
  state.elbow_deg = subject.elbow_deg(t_s);
  state.accel_rad_per_s2 = subject_[i].accel_rad_per_s2(t_s, h_s);
  state.load_kg = subject.load_kg(t_s);
  state.exo_torque_Nm = worn_ ? spring_torque_Nm(config_.spring, state.shoulder_deg, spindle_[i].position_mm()) : 0.0;
  return effort_[i].effort_Nm(config_.effort.arm, config_.effort.subject, state);
}

void SimHal::read(SensorFrame* frame) noexcept {
  if (!frame_fresh_) {
    if (follower_.refresh())
      for (ShoulderEffort& effort : effort_) effort.invalidate();
    const double t_s = time_s();
    frame_.t_s = t_s;
    for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
      ArmSensors& arm = frame_.arm[i];
      const double angle_deg = subject_[i].angle_deg(t_s);
      arm.theta_deg = sensor_[i].measure(angle_deg);
      arm.spindle_mm = spindle_[i].encoder_mm();
      arm.valid = true;
      frame_.effort_Nm[i] = effort_Nm(i, t_s, angle_deg);
      frame_.load_kg[i] = subject_[i].load_kg(t_s);
    }
    frame_fresh_ = true;
  }
  *frame = frame_;
}

void SimHal::write(const ActuatorCommand& command) noexcept {
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i)
    spindle_[i].step(command.arm[i].spindle_target_mm, command.arm[i].spindle_enabled, dt_s_);
  ++tick_;
  frame_fresh_ = false;
}

void SimHal::apply(const LoopCommand& command) noexcept {
  if (command.kind == CommandKind::kSimWorn) {
    worn_ = command.flag;
    return;
  }
  if (command.kind == CommandKind::kSimNoise) {
    for (AngleSensorSim& sensor : sensor_) sensor.set_noise(command.flag);
    return;
  }
  apply_subject_command(command, time_s(), &subject_);
}

void SimHal::param_changed(int /*param_index*/) noexcept {
  push_config();
  for (ShoulderEffort& effort : effort_) effort.invalidate();
}

double SimHal::true_angle_deg(Arm arm) const noexcept {
  return subject_[static_cast<size_t>(index(arm))].angle_deg(time_s());
}

}  // namespace exo
