#pragma once
/// \file
/// The safety vocabulary shared by the supervisor, the telemetry and the console:
/// runtime states, fault codes, the sensors they concern, the reaction each drives,
/// and the fixed-size record of a latched fault. See docs of the supervisor
/// (src/safety/supervisor.hpp) for what detects each code.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace exo {

/// The runtime's safety state (ros2_control-like lifecycle, moteus/ODrive latching):
/// disabled → enabled (assisting) → fault (latched) → `clear` → disabled → `enable`.
/// Nothing leaves disabled or fault by itself.
enum class SafetyState : uint8_t {
  kDisabled = 0,  ///< no assistance: Flexos STO, H-PULSE spindle holds; `enable` allowed
  kEnabled = 1,   ///< assisting (in a mode other than off)
  kStopping = 2,  ///< a commanded safe stop (SS1 ramp on Flexos) on its way to disabled
  kFault = 3,     ///< a fault latched: the safe state is held until `clear`
  kHoming = 4,    ///< H-PULSE: `home` runs (the spindle seeks its home switch)
};

/// What a fault makes the runtime do (IEC 61800-5-2 stop functions; H-PULSE HOLD).
enum class Reaction : uint8_t {
  kSto = 0,   ///< Flexos: zero current at once, drive disabled (stop category 0)
  kSs1 = 1,   ///< Flexos: both sides ramp to 0 N·m within `safety.ss1_ramp_s`, then STO
  kHold = 2,  ///< H-PULSE: spindle quick stop, the pre-tension kept
};

/// Which sensor or channel a fault concerns (the telemetry's `sensor` field).
enum class FaultSource : uint8_t {
  kNone = 0,     ///< not a sensor (a command, the loop, the operator)
  kAngle = 1,    ///< the arm's angle sensor (H-PULSE angle sensor, Flexos arm IMU)
  kTrunk = 2,    ///< Flexos back IMU
  kEncoder = 3,  ///< Flexos motor or deflection encoder
  kDrive = 4,    ///< Flexos motor drive (current, answers, torque path)
  kSpindle = 5,  ///< H-PULSE spindle drive and its position sensor
  kLoop = 6,     ///< the control loop's timing
};

/// Fault codes (the telemetry and console vocabulary: fault_code_name()).
enum class FaultCode : uint8_t {
  kNone = 0,
  kEstop,              ///< `estop` from the operator
  kSensorNan,          ///< a reading is NaN or infinite
  kSensorFrozen,       ///< an angle does not change while the encoders say the arm moves
  kSensorJump,         ///< an angle changed faster than `safety.max_rate_dps` allows
  kSensorStale,        ///< no fresh reading for `safety.stale_s`
  kImuSaturation,      ///< an IMU reading at its range limit
  kSeaPlausibility,    ///< SEA deflection torque disagrees with the motor current
  kOvercurrent,        ///< measured current above `safety.overcurrent_A`
  kCmdNan,             ///< the device's actuator command is NaN or infinite
  kClampActive,        ///< the final clamp stayed active for `safety.clamp_s`
  kDriveTimeout,       ///< the drive did not answer for `safety.drive_timeout_s`
  kSpindleStall,       ///< the spindle makes no progress toward its target
  kSpindleEndstop,     ///< an end switch closed before the position it belongs to
  kSpindleSensorLost,  ///< the spindle position sensor gives no reading (homing required)
  kOverrunBurst,       ///< too many overruns within `safety.overrun_window_s`
  kWatchdog,           ///< the loop stopped ticking and the watchdog cut the torque
  kCount
};

inline constexpr std::array<std::string_view, static_cast<size_t>(FaultCode::kCount)> kFaultCodeNames = {
    "none",          "estop",        "sensor_nan",      "sensor_frozen",   "sensor_jump",
    "sensor_stale",  "imu_saturation", "sea_plausibility", "overcurrent",  "cmd_nan",
    "clamp_active",  "drive_timeout", "spindle_stall",  "spindle_endstop", "spindle_sensor_lost",
    "overrun_burst", "watchdog"};

constexpr std::string_view fault_code_name(FaultCode code) {
  const auto i = static_cast<size_t>(code);
  return i < kFaultCodeNames.size() ? kFaultCodeNames[i] : "none";
}

inline std::optional<FaultCode> parse_fault_code(std::string_view name) {
  for (size_t i = 1; i < kFaultCodeNames.size(); ++i)
    if (kFaultCodeNames[i] == name) return static_cast<FaultCode>(i);
  return std::nullopt;
}

constexpr std::string_view fault_source_name(FaultSource source) {
  switch (source) {
    case FaultSource::kNone: return "none";
    case FaultSource::kAngle: return "angle";
    case FaultSource::kTrunk: return "trunk";
    case FaultSource::kEncoder: return "encoder";
    case FaultSource::kDrive: return "drive";
    case FaultSource::kSpindle: return "spindle";
    case FaultSource::kLoop: return "loop";
  }
  return "none";
}

constexpr std::string_view reaction_name(Reaction reaction) {
  switch (reaction) {
    case Reaction::kSto: return "sto";
    case Reaction::kSs1: return "ss1";
    case Reaction::kHold: return "hold";
  }
  return "sto";
}

constexpr std::string_view safety_state_name(SafetyState state) {
  switch (state) {
    case SafetyState::kDisabled: return "disabled";
    case SafetyState::kEnabled: return "enabled";
    case SafetyState::kStopping: return "stopping";
    case SafetyState::kFault: return "fault";
    case SafetyState::kHoming: return "homing";
  }
  return "disabled";
}

/// One latched fault (fixed-size: it travels through the telemetry ring).
struct FaultRecord {
  FaultCode code = FaultCode::kNone;
  FaultSource source = FaultSource::kNone;
  int arm = -1;              ///< 0 left, 1 right, -1 none (trunk, loop, operator)
  uint64_t tick = 0;         ///< tick at which it latched
  double t_s = 0;            ///< its time, s
  double value = 0;          ///< the offending value (unit by code; NaN for sensor_nan)
  Reaction reaction = Reaction::kSto;
};

/// Most faults the supervisor keeps latched at once (later distinct ones are counted
/// but not listed).
inline constexpr int kMaxLatchedFaults = 8;

/// What `status` and the prompt show of the supervisor.
struct SafetyStatus {
  SafetyState state = SafetyState::kDisabled;
  std::array<FaultRecord, kMaxLatchedFaults> faults{};
  int fault_count = 0;               ///< entries of `faults` in use
  uint64_t faults_total = 0;         ///< faults latched since the loop started
  uint64_t clamp_cycles = 0;         ///< cycles the final clamp limited a command
  std::array<bool, 2> homing_required{};  ///< H-PULSE, per arm: position unknown until `home`
};

}  // namespace exo
