#pragma once
/// \file
/// The hardware abstraction: one implementation per backend (the simulator today).
#include "src/config/param_table.hpp"
#include "src/config/profile.hpp"
#include "src/core/actuator_command.hpp"
#include "src/core/sensor_frame.hpp"
#include "src/core/status.hpp"
#include "src/devices/device_command.hpp"

namespace exo {

class Hal {
 public:
  virtual ~Hal() = default;
  /// Reads the backend's constants from the profile, registering them in `params`
  /// (owner = kHalOwner). Not real-time.
  virtual Status configure(const Profile& profile, ParamTable* params) = 0;
  /// Fills the frame with the readings of this cycle. Real-time safe.
  virtual void read(SensorFrame* frame) noexcept = 0;
  /// Sends the cycle's actuator command; a simulator also advances its physics by
  /// one period here. Real-time safe.
  virtual void write(const ActuatorCommand& command) noexcept = 0;
  /// Applies a kSim* command; a real backend ignores them (the console refuses
  /// `sim` when is_simulated() is false). Real-time safe.
  virtual void apply(const LoopCommand& command) noexcept = 0;
  /// Called after a live parameter of this backend changed. Real-time safe.
  virtual void param_changed(int param_index) noexcept = 0;
  virtual bool is_simulated() const noexcept = 0;

  /// Cuts the actuators from outside the loop (the watchdog thread): Flexos STO, the
  /// spindle's quick stop. Every later write() is overridden until
  /// release_emergency_stop(), and every frame reports emergency_stopped. Thread-safe
  /// and lock-free (an atomic flag); callable from any thread.
  virtual void emergency_stop() noexcept = 0;
  /// Lets write() drive the actuators again (the loop, on `clear`). Real-time safe.
  virtual void release_emergency_stop() noexcept = 0;
  /// Simulator only: applies the injected controller faults (cmd_nan, gain_x10,
  /// sign_flip) to the device's command before the supervisor sees it; a real backend
  /// leaves the command alone. Real-time safe.
  virtual void tamper(ActuatorCommand* /*command*/) noexcept {}
};

}  // namespace exo
