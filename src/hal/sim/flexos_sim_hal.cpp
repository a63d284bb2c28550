#include "src/hal/sim/flexos_sim_hal.hpp"

#include <algorithm>
#include <numbers>
#include <utility>

#include "src/core/rng.hpp"
#include "src/devices/device.hpp"
#include "src/hal/sim/effort_model.hpp"

namespace exo {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

}  // namespace

FlexosSimHal::FlexosSimHal(uint64_t seed) : seed_(seed) {}

Status FlexosSimHal::configure(const Profile& profile, ParamTable* params) {
  Result<FlexosSimConfig> next = flexos_sim_config_from_profile(profile);
  if (!next.ok()) return next.status();
  config_ = std::move(next.value());
  register_flexos_sim_params(&config_, params, kHalOwner);
  follower_.clear();
  config_.effort.bind_or_follow(params, &follower_, kHalOwner);
  dt_s_ = 1.0 / config_.loop_rate_Hz;
  tick_ = 0;
  frame_fresh_ = false;
  worn_ = true;
  frame_ = SensorFrame{};
  push_config();
  for (ShoulderEffort& effort : effort_) effort.invalidate();
  trunk_.reset(0.0);
  back_imu_.configure(config_.trunk_imu());
  back_imu_.reseed(Rng::derive(seed_, 0));
  back_imu_.set_noise(true);
  back_imu_.reset(0.0, 0.0, 0.0);
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
    subject_[i].reset(config_.angle_min_deg);
    plant_[i].reset(config_.angle_min_deg * kRadPerDeg);
    arm_imu_[i].configure(config_.arm_imu());
    arm_imu_[i].reseed(Rng::derive(seed_, i + 1));
    arm_imu_[i].set_noise(true);
    arm_imu_[i].reset(0.0, config_.angle_min_deg, 0.0);
  }
  return Status::Ok();
}

Status FlexosSimHal::check_profile(const Profile& profile) {
  return flexos_sim_config_from_profile(profile).status();
}

void FlexosSimHal::push_config() noexcept {
  trunk_.set_transition(config_.transition_s);
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
    subject_[i].set_transition(config_.transition_s);
    plant_[i].set_config(config_.plant);
  }
}

double FlexosSimHal::arm_angle_deg(size_t i, double t_s) const noexcept {
  return std::clamp(subject_[i].angle_deg(t_s), config_.angle_min_deg, config_.angle_max_deg);
}

FlexosSimHal::Motion FlexosSimHal::differences(double q0, double q1, double q2) const noexcept {
  Motion motion;
  motion.angle_deg = q0;
  motion.rate_dps = (-3.0 * q0 + 4.0 * q1 - q2) / (2.0 * dt_s_);
  motion.accel_dps2 = (q0 - 2.0 * q1 + q2) / (dt_s_ * dt_s_);
  return motion;
}

FlexosSimHal::Motion FlexosSimHal::arm_motion(size_t i, double t_s) const noexcept {
  return differences(arm_angle_deg(i, t_s), arm_angle_deg(i, t_s + dt_s_), arm_angle_deg(i, t_s + 2.0 * dt_s_));
}

FlexosSimHal::Motion FlexosSimHal::trunk_motion(double t_s) const noexcept {
  return differences(trunk_.angle_deg(t_s), trunk_.angle_deg(t_s + dt_s_), trunk_.angle_deg(t_s + 2.0 * dt_s_));
}

double FlexosSimHal::effort_Nm(size_t i, double t_s, double shoulder_deg) noexcept {
  const double h_s = config_.accel_step_s;
  ArmEffortState state;
  state.shoulder_deg = shoulder_deg;
  state.elbow_deg = subject_[i].elbow_deg(t_s);
  state.accel_rad_per_s2 = forward_second_difference_rad_per_s2(
      state.shoulder_deg, arm_angle_deg(i, t_s + h_s), arm_angle_deg(i, t_s + 2.0 * h_s), h_s);
  state.load_kg = subject_[i].load_kg(t_s);
  state.exo_torque_Nm = worn_ ? plant_[i].joint_torque_Nm() : 0.0;
  return effort_[i].effort_Nm(config_.effort.arm, config_.effort.subject, state);
}

void FlexosSimHal::read(SensorFrame* frame) noexcept {
  if (!frame_fresh_) {
    if (follower_.refresh())
      for (ShoulderEffort& effort : effort_) effort.invalidate();
    const double t_s = time_s();
    frame_.t_s = t_s;
    const Motion trunk = trunk_motion(t_s);
    back_imu_.step(t_s, trunk.angle_deg, trunk.rate_dps);
    frame_.trunk_deg = back_imu_.angle_deg();
    frame_.trunk_rate_dps = back_imu_.rate_dps();
    for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
      const Motion arm = arm_motion(i, t_s);
      arm_imu_[i].step(t_s, arm.angle_deg, arm.rate_dps);
      ArmSensors& sensors = frame_.arm[i];
      sensors.imu_q_deg = arm_imu_[i].angle_deg();
      sensors.imu_rate_dps = arm_imu_[i].rate_dps();
      sensors.motor_rad = plant_[i].motor_encoder_rad();
      sensors.deflection_rad = plant_[i].deflection_encoder_rad();
      sensors.valid = true;
      frame_.effort_Nm[i] = effort_Nm(i, t_s, arm.angle_deg);
      frame_.load_kg[i] = subject_[i].load_kg(t_s);
    }
    frame_fresh_ = true;
  }
  *frame = frame_;
}

void FlexosSimHal::write(const ActuatorCommand& command) noexcept {
  const double t_s = time_s();
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
    const Motion arm = arm_motion(i, t_s);
    const LinkMotion link{arm.angle_deg * kRadPerDeg, arm.rate_dps * kRadPerDeg, arm.accel_dps2 * kRadPerDeg};
    const ArmActuation& actuation = command.arm[i];
    plant_[i].step(actuation.motor_enabled ? actuation.motor_torque_Nm : 0.0, link, dt_s_);
  }
  ++tick_;
  frame_fresh_ = false;
}

void FlexosSimHal::apply(const LoopCommand& command) noexcept {
  const double t_s = time_s();
  if (command.kind == CommandKind::kSimWorn) {
    worn_ = command.flag;
    return;
  }
  if (command.kind == CommandKind::kSimNoise) {
    back_imu_.set_noise(command.flag);
    for (ImuSim& imu : arm_imu_) imu.set_noise(command.flag);
    return;
  }
  apply_trunk_command(command, t_s, &trunk_);
  apply_subject_command(command, t_s, &subject_);
}

void FlexosSimHal::param_changed(int /*param_index*/) noexcept {
  push_config();
  for (ShoulderEffort& effort : effort_) effort.invalidate();
}

double FlexosSimHal::true_angle_deg(Arm arm) const noexcept {
  return arm_angle_deg(static_cast<size_t>(index(arm)), time_s());
}

double FlexosSimHal::true_trunk_deg() const noexcept { return trunk_.angle_deg(time_s()); }

}  // namespace exo
