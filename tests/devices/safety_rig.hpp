#pragma once
// A supervised control loop in --fast with the real device and simulator, as the
// program composes it: commands are queued at the rig's timeline, the test runs it
// forward and reads every record the loop produced (samples at every tick).
#include <gtest/gtest.h>
#include <sched.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "runtime/control_loop.hpp"
#include "runtime/rig_config.hpp"
#include "src/devices/flexos/flexos_device.hpp"
#include "src/devices/hpulse/hpulse_device.hpp"
#include "src/hal/sim/flexos_sim_hal.hpp"
#include "src/hal/sim/sim_fault.hpp"
#include "src/hal/sim/sim_hal.hpp"
#include "tests/devices/flexos_shipped_profile.hpp"
#include "tests/devices/shipped_profile.hpp"

namespace exo::testing {

class SafetyRig {
 public:
  explicit SafetyRig(const std::string& device, uint64_t seed = 7)
      : profile_(device == "flexos" ? shipped_flexos_profile() : shipped_hpulse_profile()) {
    if (device == "flexos") {
      device_ = std::make_unique<FlexosDevice>();
      hal_ = std::make_unique<FlexosSimHal>(seed);
    } else {
      device_ = std::make_unique<HpulseDevice>();
      hal_ = std::make_unique<SimHal>(seed);
    }
    const Status configured = configure_rig(profile_, device_.get(), hal_.get(), &params_, &runtime_);
    EXPECT_TRUE(configured.ok()) << configured.message();
    rate_Hz_ = profile_.value("loop.rate_Hz");
    LoopOptions options;
    options.rate_Hz = rate_Hz_;
    options.simulated_clock = true;
    options.command_capacity = 256;
    options.ring_capacity = 4096;
    options.want_fifo = false;
    options.want_mlock = false;
    options.safety = runtime_.safety;
    loop_ = std::make_unique<ControlLoop>(*device_, *hal_, params_, options);
    loop_->want_samples(true);
    loop_->start();
  }
  ~SafetyRig() { loop_->stop(); }

  const SafetyConfig& safety() const { return runtime_.safety; }
  const Profile& profile() const { return profile_; }
  double rate_Hz() const { return rate_Hz_; }
  uint64_t now_tick() const { return timeline_; }
  uint64_t ticks(double seconds) const { return static_cast<uint64_t>(std::llround(seconds * rate_Hz_)); }

  /// Queues a command at the timeline.
  void send(LoopCommand command) {
    command.apply_tick = timeline_;
    EXPECT_TRUE(loop_->enqueue(command));
  }
  void send(CommandKind kind, bool flag = false, double value = 0) {
    LoopCommand command;
    command.kind = kind;
    command.flag = flag;
    command.value = value;
    send(command);
  }
  void mode(Mode mode) {
    LoopCommand command;
    command.kind = CommandKind::kSetMode;
    command.mode = mode;
    send(command);
  }
  void level(int level) {
    LoopCommand command;
    command.kind = CommandKind::kSetLevel;
    command.level = level;
    send(command);
  }
  void hold(double angle_deg) {
    LoopCommand command;
    command.kind = CommandKind::kSimHold;
    command.a = angle_deg;
    send(command);
  }
  void sine(double mean_deg, double amplitude_deg, double period_s) {
    LoopCommand command;
    command.kind = CommandKind::kSimSine;
    command.a = mean_deg;
    command.b = amplitude_deg;
    command.c = period_s;
    send(command);
  }
  /// Injects a fault now (after 0 s) for `duration_s` on `arms` (trunk: the back IMU).
  void inject(SimFaultClass cls, ArmMask arms, double duration_s, double magnitude = NAN, bool trunk = false) {
    LoopCommand command;
    command.kind = CommandKind::kSimFault;
    command.level = static_cast<int>(cls);
    command.arms = arms;
    command.flag = trunk;
    command.a = 0;
    command.b = duration_s;
    command.c = magnitude;
    send(command);
  }

  /// Runs the loop up to timeline + seconds, collecting its records.
  void run(double seconds) {
    timeline_ += ticks(seconds);
    loop_->set_horizon(timeline_);
    while (loop_->completed() < timeline_ && loop_->running()) {
      drain();
      sched_yield();
    }
    drain();
  }

  /// Flexos: calibrates standing still, then enables with the arms held at 90 deg
  /// in fixed mode at `level` and lets the assistance ramp in.
  void assist_flexos(int level_index) {
    send(CommandKind::kCalibrateImu, false, 1.0);
    run(1.5);
    send(CommandKind::kEnable, true);
    mode(Mode::kFixed);
    this->level(level_index);
    hold(90);
    run(3.0);
  }
  /// H-PULSE: enabled, fixed at `level` (the spindle starts to move).
  void assist_hpulse(int level_index) {
    send(CommandKind::kEnable, true);
    mode(Mode::kFixed);
    this->level(level_index);
    hold(90);
    run(0.5);
  }

  const std::vector<Sample>& samples() const { return samples_; }
  const std::vector<FaultRecord>& faults() const { return faults_; }
  const std::vector<EventRecord>& events() const { return events_; }
  LoopStatus status() const { return loop_->status(); }
  ControlLoop& loop() { return *loop_; }

  /// The sample of a tick (samples are consecutive from tick 0).
  const Sample& at(uint64_t tick) const { return samples_.at(static_cast<size_t>(tick)); }

 private:
  void drain() {
    Record record;
    while (loop_->ring().try_pop(&record)) {
      if (record.kind == RecordKind::kSample) samples_.push_back(record.sample);
      if (record.kind == RecordKind::kFault) faults_.push_back(record.fault);
      if (record.kind == RecordKind::kEvent) events_.push_back(record.event);
    }
  }

  Profile profile_;
  std::unique_ptr<Device> device_;
  std::unique_ptr<Hal> hal_;
  ParamTable params_;
  RuntimeParams runtime_;
  double rate_Hz_ = 0;
  std::unique_ptr<ControlLoop> loop_;
  uint64_t timeline_ = 0;
  std::vector<Sample> samples_;
  std::vector<FaultRecord> faults_;
  std::vector<EventRecord> events_;
};

}  // namespace exo::testing
