#include "src/hal/sim/sim_hal.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "src/core/rng.hpp"
#include "src/devices/device.hpp"
#include "src/hal/sim/effort_model.hpp"

namespace exo {
namespace {

/// value + offset, leaving the value's bits alone when there is no offset.
double offset_by(double value, double offset) noexcept { return offset == 0 ? value : value + offset; }

}  // namespace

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
  frame_ = SensorFrame{};
  faults_.configure("hpulse", config_.loop_rate_Hz);
  encoder_offset_mm_.fill(0.0);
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

void SimHal::begin_tick() noexcept {
  faults_.advance(tick_, [this](const SimFaultInjection& ended) noexcept {
    if (ended.spec.cls == SimFaultClass::kSpindleSensorLost)
      encoder_offset_mm_[static_cast<size_t>(ended.spec.target)] += ended.spec.magnitude;
  });
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
    const SimFaultInjection* block =
        faults_.find(SimFaultClass::kSpindleEndstop, static_cast<SimFaultTarget>(i), tick_);
    const double block_mm = block != nullptr ? block->spec.magnitude : std::numeric_limits<double>::quiet_NaN();
    const double present_mm = spindle_[i].block_mm();
    if (!(block_mm == present_mm || (std::isnan(block_mm) && std::isnan(present_mm)))) spindle_[i].set_block(block_mm);
  }
}

void SimHal::read(SensorFrame* frame) noexcept {
  if (!frame_fresh_) {
    begin_tick();
    busy_wait_wall_s(faults_.take_hang_s(tick_));
    if (follower_.refresh())
      for (ShoulderEffort& effort : effort_) effort.invalidate();
    const double t_s = time_s();
    frame_.t_s = t_s;
    for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
      ArmSensors& arm = frame_.arm[i];
      const auto target = static_cast<SimFaultTarget>(i);
      const double angle_deg = subject_[i].sampled_angle_deg(t_s);
      const double reading_deg = sensor_[i].measure(angle_deg);
      if (!fault_active(SimFaultClass::kImuStale, i)) {
        arm.theta_deg = fault_active(SimFaultClass::kImuNan, i)
                            ? std::numeric_limits<double>::quiet_NaN()
                            : offset_by(reading_deg, faults_.total_magnitude(SimFaultClass::kImuJump, target, tick_));
        arm.angle_rx_t_s = t_s;
      }
      const bool sensor_lost = fault_active(SimFaultClass::kSpindleSensorLost, i);
      arm.spindle_sensor_ok = !sensor_lost;
      arm.spindle_mm = sensor_lost ? std::numeric_limits<double>::quiet_NaN()
                                   : offset_by(spindle_[i].encoder_mm(), encoder_offset_mm_[i]);
      arm.home_switch = spindle_[i].home_switch();
      arm.end_switch = spindle_[i].end_switch();
      arm.valid = true;
      frame_.effort_Nm[i] = effort_Nm(i, t_s, angle_deg);
      frame_.load_kg[i] = subject_[i].load_kg(t_s);
    }
    frame_.missed_cycles = faults_.missed_cycles(tick_);
    frame_.emergency_stopped = emergency_stop_.load(std::memory_order_acquire);
    frame_fresh_ = true;
  }
  *frame = frame_;
}

void SimHal::write(const ActuatorCommand& command) noexcept {
  begin_tick();
  const bool emergency = emergency_stop_.load(std::memory_order_acquire);
  for (size_t i = 0; i < static_cast<size_t>(kArmCount); ++i) {
    const ArmActuation& actuation = command.arm[i];
    // Homing: the drive zeroes its encoder where the spindle is (the lost counts go).
    if (actuation.spindle_set_zero) encoder_offset_mm_[i] = -spindle_[i].encoder_mm();
    if (fault_active(SimFaultClass::kSpindleStall, i))
      spindle_[i].stall();
    else if (emergency || actuation.spindle_quick_stop)
      spindle_[i].quick_stop(dt_s_);
    else
      // The servo's position loop runs on its own encoder (lost counts included).
      spindle_[i].step(actuation.spindle_target_mm - encoder_offset_mm_[i], actuation.spindle_enabled, dt_s_);
  }
  ++tick_;
  frame_fresh_ = false;
}

void SimHal::apply(const LoopCommand& command) noexcept {
  if (command.kind == CommandKind::kSimFault) {
    faults_.apply(command, tick_);
    return;
  }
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
