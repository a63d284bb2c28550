#pragma once
/// \file
/// What the control loop writes to a hardware backend each cycle.
#include <array>

#include "src/core/arm.hpp"

namespace exo {

/// One arm's actuator command.
struct ArmActuation {
  /// Spindle drive target position (spring pre-tension), mm. The backend's low-level
  /// layer position-controls the servomotor to it.
  double spindle_target_mm = 0.0;
  /// False: the spindle is idle (stops where it is and holds).
  bool spindle_enabled = false;
  /// H-PULSE HOLD: stop the spindle at once (the drive's quick stop, at
  /// `spindle.quick_stop_mm_per_s2`) and keep the present pre-tension. Overrides
  /// spindle_enabled.
  bool spindle_quick_stop = false;
  /// H-PULSE homing: the drive sets its position encoder to 0 mm where the spindle is
  /// now (on its home switch), as servo drives do when they home.
  bool spindle_set_zero = false;
  /// Flexos: motor torque command (after the final clamp), N·m.
  double motor_torque_Nm = 0.0;
  /// Flexos: false = safe torque off (zero current, drive disabled).
  bool motor_enabled = false;
};

/// All actuators of one control cycle.
struct ActuatorCommand {
  std::array<ArmActuation, kArmCount> arm{};
};

}  // namespace exo
