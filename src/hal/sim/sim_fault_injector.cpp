#include "src/hal/sim/sim_fault_injector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "src/core/wall_clock.hpp"

namespace exo {
namespace {

constexpr double kNsPerS = 1e9;
/// Tick counts are kept below this (2^62), so an onset plus a duration never wraps.
constexpr double kMaxTicks = 4.611686018427387904e18;

int64_t clock_step_ns(const SimFaultInjection& injection) noexcept {
  return static_cast<int64_t>(std::llround(injection.spec.magnitude * kNsPerS));
}

/// A clock_step magnitude, s, whose step fits the int64 ns offset.
bool clock_step_fits(double magnitude_s) noexcept {
  return std::fabs(magnitude_s) * kNsPerS < static_cast<double>(std::numeric_limits<int64_t>::max() / 2);
}

}  // namespace

SimFaultInjector::~SimFaultInjector() { reset(); }

void SimFaultInjector::configure(std::string_view device, double rate_Hz) noexcept {
  reset();
  device_ = device;
  rate_Hz_ = rate_Hz;
}

void SimFaultInjector::reset() noexcept {
  for (int i = 0; i < count_; ++i) {
    const SimFaultInjection& injection = slots_[static_cast<size_t>(i)];
    if (injection.started) finish(injection);
  }
  count_ = 0;
  refused_ = 0;
}

bool SimFaultInjector::refuse() noexcept {
  ++refused_;
  return false;
}

uint64_t SimFaultInjector::ticks(double duration_s) const noexcept {
  const double ticks = std::round(duration_s * rate_Hz_);
  return ticks < kMaxTicks ? static_cast<uint64_t>(ticks) : static_cast<uint64_t>(kMaxTicks);
}

bool SimFaultInjector::apply(const LoopCommand& command, uint64_t tick) noexcept {
  if (command.level == -1) {
    int kept = 0;
    for (int i = 0; i < count_; ++i) {
      SimFaultInjection& injection = slots_[static_cast<size_t>(i)];
      if (!injection.started) continue;  // never began: dropped
      injection.end_tick = std::min(injection.end_tick, tick);
      slots_[static_cast<size_t>(kept++)] = injection;
    }
    count_ = kept;
    return true;
  }
  if (command.level < 0 || command.level >= static_cast<int>(SimFaultClass::kCount)) return refuse();
  const auto cls = static_cast<SimFaultClass>(command.level);
  if (!sim_fault_applies(cls, device_)) return refuse();
  const double onset_s = command.a, duration_s = command.b;
  if (!(std::isfinite(onset_s) && onset_s >= 0) || !(duration_s > 0)) return refuse();
  if (cls == SimFaultClass::kLoopHang && !std::isfinite(duration_s)) return refuse();
  const double magnitude = std::isnan(command.c) ? sim_fault_info(cls).default_magnitude : command.c;
  if (cls == SimFaultClass::kClockStep && !clock_step_fits(magnitude)) return refuse();

  std::array<SimFaultTarget, 2> targets{};
  int target_count = 0;
  if (sim_fault_is_device_wide(cls)) {
    targets[target_count++] = SimFaultTarget::kLeft;
  } else if (command.flag) {
    if (!sim_fault_is_imu(cls) || device_ != "flexos") return refuse();
    targets[target_count++] = SimFaultTarget::kTrunk;
  } else {
    for (Arm arm : kArms)
      if (command.arms.has(arm)) targets[target_count++] = static_cast<SimFaultTarget>(index(arm));
  }
  if (target_count == 0 || count_ + target_count > kCapacity) return refuse();

  const uint64_t onset_tick = tick + ticks(onset_s);
  const uint64_t end_tick = std::isfinite(duration_s) ? onset_tick + std::max<uint64_t>(1, ticks(duration_s))
                                                      : kSimFaultNever;
  for (int i = 0; i < target_count; ++i) {
    SimFaultInjection& injection = slots_[static_cast<size_t>(count_++)];
    injection = SimFaultInjection{};
    injection.spec.cls = cls;
    injection.spec.target = targets[static_cast<size_t>(i)];
    injection.spec.onset_s = static_cast<double>(onset_tick) / rate_Hz_;
    injection.spec.duration_s = duration_s;
    injection.spec.magnitude = magnitude;
    injection.onset_tick = onset_tick;
    injection.end_tick = end_tick;
  }
  return true;
}

void SimFaultInjector::start(SimFaultInjection* injection) noexcept {
  injection->started = true;
  if (injection->spec.cls == SimFaultClass::kClockStep) step_realtime_ns(clock_step_ns(*injection));
}

void SimFaultInjector::finish(const SimFaultInjection& injection) noexcept {
  if (injection.spec.cls == SimFaultClass::kClockStep) step_realtime_ns(-clock_step_ns(injection));
}

const SimFaultInjection* SimFaultInjector::find_held(SimFaultClass cls, SimFaultTarget target,
                                                     uint64_t tick) const noexcept {
  const bool any_target = sim_fault_is_device_wide(cls);
  for (int i = 0; i < count_; ++i) {
    const SimFaultInjection& injection = slots_[static_cast<size_t>(i)];
    if (injection.spec.cls == cls && (any_target || injection.spec.target == target) &&
        injection.onset_tick <= tick && tick < injection.end_tick)
      return &injection;
  }
  return nullptr;
}

double SimFaultInjector::total_magnitude_held(SimFaultClass cls, SimFaultTarget target,
                                              uint64_t tick) const noexcept {
  const bool any_target = sim_fault_is_device_wide(cls);
  double total = 0;
  for (int i = 0; i < count_; ++i) {
    const SimFaultInjection& injection = slots_[static_cast<size_t>(i)];
    if (injection.spec.cls == cls && (any_target || injection.spec.target == target) &&
        injection.onset_tick <= tick && tick < injection.end_tick)
      total += injection.spec.magnitude;
  }
  return total;
}

uint32_t SimFaultInjector::missed_cycles_held(uint64_t tick) const noexcept {
  const double cycles = std::round(total_magnitude(SimFaultClass::kOverrunBurst, SimFaultTarget::kLeft, tick));
  if (!(cycles > 0)) return 0;
  constexpr double kMax = std::numeric_limits<uint32_t>::max();
  return cycles < kMax ? static_cast<uint32_t>(cycles) : std::numeric_limits<uint32_t>::max();
}

double SimFaultInjector::take_hang_s_held(uint64_t tick) noexcept {
  for (int i = 0; i < count_; ++i) {
    SimFaultInjection& injection = slots_[static_cast<size_t>(i)];
    if (injection.spec.cls == SimFaultClass::kLoopHang && !injection.hung && injection.onset_tick <= tick &&
        tick < injection.end_tick) {
      injection.hung = true;
      return injection.spec.duration_s;
    }
  }
  return 0;
}

int SimFaultInjector::active_count_held(uint64_t tick) const noexcept {
  int active = 0;
  for (int i = 0; i < count_; ++i) {
    const SimFaultInjection& injection = slots_[static_cast<size_t>(i)];
    if (injection.onset_tick <= tick && tick < injection.end_tick) ++active;
  }
  return active;
}

void busy_wait_wall_s(double wall_s) noexcept {
  using Clock = std::chrono::steady_clock;
  // At most a quarter of the clock's range, so the deadline cannot overflow.
  const double limit_s = std::chrono::duration<double>(Clock::duration::max()).count() / 4;
  if (!(wall_s > 0)) return;
  const auto wait = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::min(wall_s, limit_s)));
  const Clock::time_point deadline = Clock::now() + wait;
  while (Clock::now() < deadline) {
  }
}

}  // namespace exo
