#pragma once
/// \file
/// The injections of one simulator (`sim fault`, sim_fault.hpp): a fixed table of at
/// most kCapacity, in the simulator's ticks. No allocation, no locks; the simulator
/// asks which injections act at its present tick and applies them to its readings,
/// drives or timing itself.
///
/// A kSimFault command at tick n (LoopCommand::level = the class, −1: remove every
/// injection) adds one injection per targeted arm (`arms`), one for the back IMU
/// (`flag`, Flexos IMU classes only), or one for the whole simulator (overrun_burst,
/// loop_hang, clock_step). It acts from its onset tick n + round(a · rate) for
/// max(1, round(b · rate)) ticks (b = +inf: until removed); its magnitude is c, or
/// the class default when c is NaN. Refused (counted, nothing changes): a class of
/// the other device, an empty target, a negative or non-finite onset, a duration not
/// above 0 (an infinite one for loop_hang), a clock_step that does not fit the
/// offset's range, or a table without room for every target of the command.
///
/// An injection leaves the table when it ends (its end tick comes, or `remove`):
/// advance() hands it to the simulator for its lasting effects (spindle_sensor_lost).
/// Removal drops the injections that have not begun and ends the others at once.
/// clock_step steps the process's realtime offset (src/core/wall_clock.hpp) at its
/// onset and back at its end; reset() and the destructor step back whatever is in
/// force.
#include <array>
#include <cstdint>
#include <string_view>

#include "src/devices/device_command.hpp"
#include "src/hal/sim/sim_fault.hpp"

namespace exo {

/// True for the classes that act on an IMU or angle sensor (and may target the back IMU).
constexpr bool sim_fault_is_imu(SimFaultClass cls) {
  return cls == SimFaultClass::kImuNan || cls == SimFaultClass::kImuFrozen || cls == SimFaultClass::kImuJump ||
         cls == SimFaultClass::kImuStale || cls == SimFaultClass::kImuSaturation;
}

/// True for the classes that act on the whole simulator, not on one arm.
constexpr bool sim_fault_is_device_wide(SimFaultClass cls) {
  return cls == SimFaultClass::kOverrunBurst || cls == SimFaultClass::kLoopHang || cls == SimFaultClass::kClockStep;
}

/// One injection the injector holds.
struct SimFaultInjection {
  /// The class, the target (kLeft for a device-wide class), the onset (the onset
  /// tick's time, s), the duration as commanded (s) and the magnitude (resolved).
  SimFaultSpec spec;
  uint64_t onset_tick = 0;  ///< the first tick it acts at
  uint64_t end_tick = 0;    ///< the first tick it no longer acts at (kSimFaultNever: until removed)
  bool started = false;     ///< advance() processed its onset
  bool hung = false;        ///< loop_hang: its wait was taken (take_hang_s)
};

/// End tick of an injection that lasts until removed.
inline constexpr uint64_t kSimFaultNever = UINT64_MAX;

class SimFaultInjector {
 public:
  static constexpr int kCapacity = 32;

  SimFaultInjector() = default;
  /// Steps back the realtime offset of a clock_step in force.
  ~SimFaultInjector();
  SimFaultInjector(const SimFaultInjector&) = delete;
  SimFaultInjector& operator=(const SimFaultInjector&) = delete;

  /// The device ("hpulse" or "flexos"; the view must outlive the injector, e.g. a
  /// literal) and the tick rate (Hz); removes every injection (reset()). Real-time safe.
  void configure(std::string_view device, double rate_Hz) noexcept;
  /// Removes every injection without lasting effects (a clock_step in force steps
  /// back) and zeroes the refusal count. Real-time safe.
  void reset() noexcept;
  /// Applies a kSimFault command at `tick` (see the file comment); false when
  /// refused. Real-time safe.
  bool apply(const LoopCommand& command, uint64_t tick) noexcept;
  /// Processes the onsets and ends due by `tick` (idempotent within a tick): each
  /// injection that ends is handed to on_end(const SimFaultInjection&) and leaves the
  /// table. Real-time safe when on_end is.
  template <class OnEnd>
  void advance(uint64_t tick, OnEnd&& on_end) noexcept;

  // The queries below answer at once, inline, while nothing is held (the common case:
  // the simulators ask them several times per tick).

  /// The first injection of `cls` on `target` acting at `tick` (the target is not
  /// compared for a device-wide class), or nullptr. Real-time safe.
  const SimFaultInjection* find(SimFaultClass cls, SimFaultTarget target, uint64_t tick) const noexcept {
    return count_ == 0 ? nullptr : find_held(cls, target, tick);
  }
  bool active(SimFaultClass cls, SimFaultTarget target, uint64_t tick) const noexcept {
    return find(cls, target, tick) != nullptr;
  }
  /// The sum of the magnitudes of the injections of `cls` on `target` acting at
  /// `tick` (0 when none). Real-time safe.
  double total_magnitude(SimFaultClass cls, SimFaultTarget target, uint64_t tick) const noexcept {
    return count_ == 0 ? 0.0 : total_magnitude_held(cls, target, tick);
  }
  /// overrun_burst: the bus cycles missed at `tick`, round(the total magnitude), at
  /// least 0. Real-time safe.
  uint32_t missed_cycles(uint64_t tick) const noexcept { return count_ == 0 ? 0 : missed_cycles_held(tick); }
  /// loop_hang: the wall time to block for now, s, of the first injection acting at
  /// `tick` whose wait was not taken yet (marked taken); 0 when none. Real-time safe.
  double take_hang_s(uint64_t tick) noexcept { return count_ == 0 ? 0.0 : take_hang_s_held(tick); }

  /// Injections acting at `tick`. Real-time safe.
  int active_count(uint64_t tick) const noexcept { return count_ == 0 ? 0 : active_count_held(tick); }
  /// Injections held (waiting for their onset or acting). Real-time safe.
  int held_count() const noexcept { return count_; }
  /// The held injections, oldest first (held_count() of them). Real-time safe.
  const SimFaultInjection& held(int i) const noexcept { return slots_[static_cast<size_t>(i)]; }
  /// Commands refused since reset(). Real-time safe.
  uint64_t refused_count() const noexcept { return refused_; }

 private:
  // The queries above over the held injections.
  const SimFaultInjection* find_held(SimFaultClass cls, SimFaultTarget target, uint64_t tick) const noexcept;
  double total_magnitude_held(SimFaultClass cls, SimFaultTarget target, uint64_t tick) const noexcept;
  uint32_t missed_cycles_held(uint64_t tick) const noexcept;
  double take_hang_s_held(uint64_t tick) noexcept;
  int active_count_held(uint64_t tick) const noexcept;

  bool refuse() noexcept;
  void start(SimFaultInjection* injection) noexcept;
  void finish(const SimFaultInjection& injection) noexcept;
  uint64_t ticks(double duration_s) const noexcept;

  std::string_view device_ = "hpulse";
  double rate_Hz_ = 1;
  std::array<SimFaultInjection, kCapacity> slots_{};
  int count_ = 0;
  uint64_t refused_ = 0;
};

template <class OnEnd>
void SimFaultInjector::advance(uint64_t tick, OnEnd&& on_end) noexcept {
  int kept = 0;
  for (int i = 0; i < count_; ++i) {
    SimFaultInjection& injection = slots_[static_cast<size_t>(i)];
    if (!injection.started && injection.onset_tick <= tick) start(&injection);
    if (injection.started && injection.end_tick <= tick) {
      finish(injection);
      on_end(static_cast<const SimFaultInjection&>(injection));
      continue;
    }
    slots_[static_cast<size_t>(kept++)] = injection;
  }
  count_ = kept;
}

/// Busy-waits until `wall_s` of steady_clock time have passed (the loop_hang fault: a
/// real hang of the calling thread). Not real-time by intent.
void busy_wait_wall_s(double wall_s) noexcept;

}  // namespace exo
