#include "src/hal/sim/flexos_sim_hal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "src/core/rng.hpp"
#include "src/devices/device.hpp"
#include "src/hal/sim/effort_model.hpp"

namespace exo {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// value + offset, leaving the value's bits alone when there is no offset.
double offset_by(double value, double offset) noexcept { return offset == 0 ? value : value + offset; }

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
  faults_.configure("flexos", config_.loop_rate_Hz);
  back_imu_output_t_s_ = 0;
  arm_imu_output_t_s_.fill(0.0);
  drive_setpoint_Nm_.fill(0.0);
  applied_Nm_.fill(0.0);
  drive_current_A_.fill(0.0);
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
  clear_angle_memos();
  return Status::Ok();
}

Status FlexosSimHal::check_profile(const Profile& profile) {
  return flexos_sim_config_from_profile(profile).status();
}

void FlexosSimHal::push_config() noexcept {
  clear_angle_memos();
  trunk_.set_transition(config_.transition_s);
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
    subject_[i].set_transition(config_.transition_s);
    plant_[i].set_config(config_.plant);
  }
}

double FlexosSimHal::arm_angle_deg(size_t i, double t_s) const noexcept {
  return std::clamp(subject_[i].angle_deg(t_s), config_.angle_min_deg, config_.angle_max_deg);
}

double FlexosSimHal::memo_angle_deg(size_t i, double t_s) noexcept {
  return angle_memo_[i].at(t_s, [this, i](double t) noexcept { return arm_angle_deg(i, t); });
}

void FlexosSimHal::clear_angle_memos() noexcept {
  for (ExactMemo& memo : angle_memo_) memo.clear();
}

FlexosSimHal::Motion FlexosSimHal::differences(double q0, double q1, double q2) const noexcept {
  Motion motion;
  motion.angle_deg = q0;
  motion.rate_dps = (-3.0 * q0 + 4.0 * q1 - q2) / (2.0 * dt_s_);
  motion.accel_dps2 = (q0 - 2.0 * q1 + q2) / (dt_s_ * dt_s_);
  return motion;
}

FlexosSimHal::Motion FlexosSimHal::arm_motion(size_t i, double t_s) noexcept {
  return differences(memo_angle_deg(i, t_s), memo_angle_deg(i, t_s + dt_s_), memo_angle_deg(i, t_s + 2.0 * dt_s_));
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
      state.shoulder_deg, memo_angle_deg(i, t_s + h_s), memo_angle_deg(i, t_s + 2.0 * h_s), h_s);
  state.load_kg = subject_[i].load_kg(t_s);
  state.exo_torque_Nm = worn_ ? plant_[i].joint_torque_Nm() : 0.0;
  return effort_[i].effort_Nm(config_.effort.arm, config_.effort.subject, state);
}

void FlexosSimHal::imu_reading(SimFaultTarget target, const ImuSim& imu, double output_t_s, double* angle_deg,
                               double* rate_dps, double* rx_t_s) const noexcept {
  if (fault_active(SimFaultClass::kImuStale, target)) return;  // no new reading: values and rx time held
  *rx_t_s = output_t_s;
  if (fault_active(SimFaultClass::kImuFrozen, target)) return;  // the values repeat
  if (fault_active(SimFaultClass::kImuNan, target)) {
    *angle_deg = *rate_dps = kNan;
    return;
  }
  *angle_deg = offset_by(imu.angle_deg(), faults_.total_magnitude(SimFaultClass::kImuJump, target, tick_));
  *rate_dps = fault_active(SimFaultClass::kImuSaturation, target) ? config_.imu.rate_range_dps : imu.rate_dps();
}

void FlexosSimHal::read(SensorFrame* frame) noexcept {
  if (!frame_fresh_) {
    faults_.advance(tick_, [](const SimFaultInjection&) noexcept {});
    busy_wait_wall_s(faults_.take_hang_s(tick_));
    if (follower_.refresh())
      for (ShoulderEffort& effort : effort_) effort.invalidate();
    const double t_s = time_s();
    frame_.t_s = t_s;
    const Motion trunk = trunk_motion(t_s);
    if (back_imu_.step(t_s, trunk.angle_deg, trunk.rate_dps)) back_imu_output_t_s_ = t_s;
    imu_reading(SimFaultTarget::kTrunk, back_imu_, back_imu_output_t_s_, &frame_.trunk_deg, &frame_.trunk_rate_dps,
                &frame_.trunk_rx_t_s);
    for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
      const auto target = static_cast<SimFaultTarget>(i);
      const Motion arm = arm_motion(i, t_s);
      if (arm_imu_[i].step(t_s, arm.angle_deg, arm.rate_dps)) arm_imu_output_t_s_[i] = t_s;
      ArmSensors& sensors = frame_.arm[i];
      imu_reading(target, arm_imu_[i], arm_imu_output_t_s_[i], &sensors.imu_q_deg, &sensors.imu_rate_dps,
                  &sensors.angle_rx_t_s);
      sensors.motor_rad =
          offset_by(plant_[i].motor_encoder_rad(),
                    faults_.total_magnitude(SimFaultClass::kEncoderWrap, target, tick_) * config_.encoder_range_rad);
      if (!fault_active(SimFaultClass::kSeaStuck, target)) sensors.deflection_rad = plant_[i].deflection_encoder_rad();
      if (!fault_active(SimFaultClass::kDriveTimeout, target)) {
        drive_current_A_[i] = applied_Nm_[i] / config_.torque_constant_Nm_per_A;
        sensors.drive_rx_t_s = t_s;
      }
      sensors.current_A =
          offset_by(drive_current_A_[i], faults_.total_magnitude(SimFaultClass::kOvercurrent, target, tick_));
      sensors.valid = true;
      frame_.effort_Nm[i] = effort_Nm(i, t_s, arm.angle_deg);
      frame_.load_kg[i] = subject_[i].load_kg(t_s);
    }
    frame_.missed_cycles = faults_.missed_cycles(tick_);
    frame_.emergency_stopped = emergency_stop_.load(std::memory_order_acquire);
    frame_fresh_ = true;
  }
  *frame = frame_;
}

void FlexosSimHal::write(const ActuatorCommand& command) noexcept {
  faults_.advance(tick_, [](const SimFaultInjection&) noexcept {});
  const bool emergency = emergency_stop_.load(std::memory_order_acquire);
  const double t_s = time_s();
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
    const Motion arm = arm_motion(i, t_s);
    const LinkMotion link{arm.angle_deg * kRadPerDeg, arm.rate_dps * kRadPerDeg, arm.accel_dps2 * kRadPerDeg};
    const ArmActuation& actuation = command.arm[i];
    // A drive that stopped answering keeps its last setpoint; the STO line still acts.
    if (!fault_active(SimFaultClass::kDriveTimeout, static_cast<SimFaultTarget>(i)))
      drive_setpoint_Nm_[i] = emergency ? 0.0 : actuation.motor_torque_Nm;
    const double torque_Nm = actuation.motor_enabled && !emergency ? drive_setpoint_Nm_[i] : 0.0;
    plant_[i].step(torque_Nm, link, dt_s_);
    applied_Nm_[i] = std::isfinite(torque_Nm) ? torque_Nm : 0.0;
  }
  ++tick_;
  frame_fresh_ = false;
}

void FlexosSimHal::tamper(ActuatorCommand* command) noexcept {
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
    const auto target = static_cast<SimFaultTarget>(i);
    double& torque_Nm = command->arm[i].motor_torque_Nm;
    if (const SimFaultInjection* gain = faults_.find(SimFaultClass::kGainX10, target, tick_); gain != nullptr)
      torque_Nm *= gain->spec.magnitude;
    if (fault_active(SimFaultClass::kSignFlip, target)) torque_Nm = -torque_Nm;
    if (fault_active(SimFaultClass::kCmdNan, target)) torque_Nm = kNan;
  }
}

void FlexosSimHal::apply(const LoopCommand& command) noexcept {
  const double t_s = time_s();
  if (command.kind == CommandKind::kSimFault) {
    faults_.apply(command, tick_);
    return;
  }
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
  clear_angle_memos();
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
