#pragma once
/// \file
/// A memo of a pure function of one double: its values by the exact bits of the
/// argument they were computed for. A hit returns the value the function gave for
/// the same argument, so nothing computed with it changes, bit for bit.
///
/// The simulators ask for the same values many times: the Flexos simulator evaluates
/// each arm's trajectory at t, t + dt and t + 2·dt for the rates, again in write()
/// for the plant, and at t + h and t + 2h for the effort's acceleration, and most of
/// these times come back as the very same double at a later tick (t + dt at tick n is
/// usually t at tick n + 1): about 1.7 of the 8 evaluations per tick are computed.
/// The H-PULSE simulator's closed-form acceleration takes the sine of the phase at
/// t + h, which is usually the phase of the angle h later.
///
/// Direct-mapped (a newer argument takes the slot of an older one with the same hash)
/// with kSlots slots; clear() when the function changes (a new trajectory, new
/// constants). No allocation.
#include <array>
#include <cstdint>
#include <cstring>

namespace exo {

class ExactMemo {
 public:
  /// Slots: enough that a value survives until it is asked again (up to 2h / dt =
  /// 100 ticks, a few new arguments per tick) with few collisions.
  static constexpr int kSlotBits = 9;
  static constexpr size_t kSlots = size_t{1} << kSlotBits;

  ExactMemo() noexcept { clear(); }

  /// Forgets every value. Real-time safe.
  void clear() noexcept { slots_.fill(Slot{kEmpty, 0.0}); }

  /// f(x): the memo's value when it holds one for exactly these bits, otherwise
  /// evaluate(x) (kept). Real-time safe when evaluate is.
  template <class Evaluate>
  double at(double x, Evaluate&& evaluate) noexcept {
    uint64_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    if (bits == kEmpty) return evaluate(x);
    Slot& slot = slots_[static_cast<size_t>((bits * kHashMultiplier) >> (64 - kSlotBits))];
    if (slot.bits != bits) slot = {bits, evaluate(x)};
    return slot.value;
  }

 private:
  /// The bits of a NaN no arithmetic produces (all ones): marks an empty slot.
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  /// Fibonacci hashing: 2^64 / golden ratio, odd.
  static constexpr uint64_t kHashMultiplier = 0x9E3779B97F4A7C15ull;

  struct Slot {
    uint64_t bits;
    double value;
  };
  std::array<Slot, kSlots> slots_;
};

}  // namespace exo
