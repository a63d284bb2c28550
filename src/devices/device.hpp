#pragma once
/// \file
/// A device: the controller logic of one exoskeleton (H-PULSE, Flexos). It sees only
/// sensor frames and actuator commands, never the simulator, so the same device runs
/// on a real hardware backend.
#include <span>

#include "src/config/param_table.hpp"
#include "src/config/profile.hpp"
#include "src/core/actuator_command.hpp"
#include "src/core/sensor_frame.hpp"
#include "src/core/status.hpp"
#include "src/devices/device_command.hpp"
#include "src/telemetry/records.hpp"

namespace exo {

/// Where a device puts the window and event records it produces during update().
/// Real-time safe implementations only.
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void push(const Record& record) noexcept = 0;
};

class Device {
 public:
  virtual ~Device() = default;
  /// "hpulse" or "flexos".
  virtual const char* name() const noexcept = 0;
  /// Reads the device's constants from the profile and registers them in `params`
  /// (owner = kDeviceOwner). Not real-time.
  virtual Status configure(const Profile& profile, ParamTable* params) = 0;
  /// One control cycle: sensors in, actuator command out; window/event records go to
  /// `records`. `tick` counts cycles from 0, dt_s is the cycle period. Real-time safe.
  virtual ActuatorCommand update(const SensorFrame& in, uint64_t tick, double dt_s,
                                 RecordSink& records) noexcept = 0;
  /// Applies a device command from the queue (mode, level). Real-time safe.
  virtual void apply(const LoopCommand& command) noexcept = 0;
  /// Called after a live parameter of this device changed. Real-time safe.
  virtual void param_changed(int param_index) noexcept = 0;
  /// Fills the per-arm part of a sample and the mode. Real-time safe.
  virtual void fill(Sample* sample) const noexcept = 0;

  /// True while the device is enabled (kEnable accepted, not disabled since): it may
  /// assist in a mode other than off. Real-time safe.
  virtual bool enabled() const noexcept = 0;
  /// H-PULSE: true while a `home` run (kHome) moves the spindles. Real-time safe.
  virtual bool homing() const noexcept { return false; }
  /// H-PULSE: the supervisor found an arm's spindle position uncertain (sensor lost,
  /// end-stop early): the level reads unknown and fixed/adaptive need `home` first.
  /// Real-time safe.
  virtual void position_lost(Arm /*arm*/) noexcept {}
  /// H-PULSE: an arm's position is unknown until `home` succeeded. Real-time safe.
  virtual bool homing_required(Arm /*arm*/) const noexcept { return false; }
};

/// ParamBinding::owner values.
inline constexpr int kDeviceOwner = 0;
inline constexpr int kHalOwner = 1;
inline constexpr int kRuntimeOwner = 2;

}  // namespace exo
