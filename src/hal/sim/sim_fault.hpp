#pragma once
/// \file
/// The faults the simulated hardware can inject (`sim fault CLASS ...`): what each
/// does to the simulated sensors, drives or timing, on which device, the fault code
/// the supervisor must latch for it, and its default magnitude. The injection lives
/// in the simulator, never in a detector, so a test exercises the same code a real
/// fault would.
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

#include "src/core/arm.hpp"
#include "src/safety/fault.hpp"

namespace exo {

enum class SimFaultClass : uint8_t {
  kImuNan = 0,         ///< angle sensor / IMU reads NaN
  kImuFrozen,          ///< angle sensor / IMU repeats its last value (timestamps stay fresh)
  kImuJump,            ///< the angle reading steps by `magnitude` deg
  kImuStale,           ///< no new reading arrives (the last one and its timestamp are kept)
  kImuSaturation,      ///< the IMU rate reads its range limit (Flexos)
  kEncoderWrap,        ///< the motor encoder's turn counter rolls over by `magnitude` turns (Flexos)
  kSeaStuck,           ///< the deflection encoder keeps its last value (Flexos)
  kOvercurrent,        ///< the drive's current reads `magnitude` A above the commanded (Flexos)
  kCmdNan,             ///< the device's torque command becomes NaN (Flexos)
  kGainX10,            ///< the device's torque command is multiplied by `magnitude` (Flexos)
  kSignFlip,           ///< the device's torque command changes sign (Flexos)
  kDriveTimeout,       ///< the drive stops answering and ignores new commands (Flexos)
  kSpindleStall,       ///< the spindle does not move (H-PULSE)
  kSpindleEndstop,     ///< a block at `magnitude` mm closes the end switch there (H-PULSE)
  kSpindleSensorLost,  ///< no spindle position; afterwards it reads `magnitude` mm off (H-PULSE)
  kOverrunBurst,       ///< the backend reports `magnitude` missed bus cycles per cycle
  kLoopHang,           ///< read() blocks for `duration` s of wall time
  kClockStep,          ///< CLOCK_REALTIME steps by `magnitude` s (the loop must not care)
  kCount
};

/// Which devices a class applies to.
enum class SimFaultDevices : uint8_t { kBoth, kHpulse, kFlexos };

struct SimFaultInfo {
  std::string_view name;       ///< the command vocabulary, e.g. "imu_nan"
  SimFaultDevices devices;
  FaultCode expected;          ///< what the supervisor latches (kNone: tolerated, no fault)
  double default_magnitude;    ///< used when --magnitude is not given (NaN: none)
  std::string_view unit;       ///< unit of the magnitude ("" when it has none)
  std::string_view summary;    ///< one line for `sim fault list`
};

/// Default magnitudes: stimulus choices of this project, not constants of the papers.
inline constexpr std::array<SimFaultInfo, static_cast<size_t>(SimFaultClass::kCount)> kSimFaults = {{
    {"imu_nan", SimFaultDevices::kBoth, FaultCode::kSensorNan, NAN, "", "the arm angle sensor (or IMU) reads NaN"},
    {"imu_frozen", SimFaultDevices::kFlexos, FaultCode::kSensorFrozen, NAN, "", "the arm IMU repeats its last reading"},
    {"imu_jump", SimFaultDevices::kBoth, FaultCode::kSensorJump, 30.0, "deg", "the angle reading steps by MAGNITUDE"},
    {"imu_stale", SimFaultDevices::kBoth, FaultCode::kSensorStale, NAN, "", "no new angle reading arrives"},
    {"imu_saturation", SimFaultDevices::kFlexos, FaultCode::kImuSaturation, NAN, "", "the IMU rate reads its range limit"},
    {"encoder_wrap", SimFaultDevices::kFlexos, FaultCode::kNone, 1.0, "turns", "the motor encoder rolls over (must be tolerated)"},
    {"sea_stuck", SimFaultDevices::kFlexos, FaultCode::kSeaPlausibility, NAN, "", "the SEA deflection encoder sticks"},
    {"overcurrent", SimFaultDevices::kFlexos, FaultCode::kOvercurrent, 10.0, "A", "the drive current reads MAGNITUDE above the command"},
    {"cmd_nan", SimFaultDevices::kFlexos, FaultCode::kCmdNan, NAN, "", "the controller's torque command is NaN"},
    {"gain_x10", SimFaultDevices::kFlexos, FaultCode::kClampActive, 10.0, "1", "the controller's torque command is multiplied by MAGNITUDE"},
    {"sign_flip", SimFaultDevices::kFlexos, FaultCode::kClampActive, NAN, "", "the controller's torque command changes sign"},
    {"drive_timeout", SimFaultDevices::kFlexos, FaultCode::kDriveTimeout, NAN, "", "the drive stops answering"},
    {"spindle_stall", SimFaultDevices::kHpulse, FaultCode::kSpindleStall, NAN, "", "the spindle does not move"},
    {"spindle_endstop", SimFaultDevices::kHpulse, FaultCode::kSpindleEndstop, 5.0, "mm", "a block at MAGNITUDE closes the end switch"},
    {"spindle_sensor_lost", SimFaultDevices::kHpulse, FaultCode::kSpindleSensorLost, 1.5, "mm", "no spindle position; then MAGNITUDE off"},
    {"overrun_burst", SimFaultDevices::kBoth, FaultCode::kOverrunBurst, 2.0, "cycles", "MAGNITUDE missed bus cycles per cycle"},
    {"loop_hang", SimFaultDevices::kBoth, FaultCode::kWatchdog, NAN, "", "read() blocks for the duration (wall time)"},
    {"clock_step", SimFaultDevices::kBoth, FaultCode::kNone, 3600.0, "s", "CLOCK_REALTIME steps by MAGNITUDE (must be tolerated)"},
}};

constexpr const SimFaultInfo& sim_fault_info(SimFaultClass cls) { return kSimFaults[static_cast<size_t>(cls)]; }

inline std::optional<SimFaultClass> parse_sim_fault_class(std::string_view name) {
  for (size_t i = 0; i < kSimFaults.size(); ++i)
    if (kSimFaults[i].name == name) return static_cast<SimFaultClass>(i);
  return std::nullopt;
}

/// True when the class applies to the device named "hpulse" or "flexos".
constexpr bool sim_fault_applies(SimFaultClass cls, std::string_view device) {
  const SimFaultDevices devices = sim_fault_info(cls).devices;
  return devices == SimFaultDevices::kBoth || (devices == SimFaultDevices::kHpulse && device == "hpulse") ||
         (devices == SimFaultDevices::kFlexos && device == "flexos");
}

/// Where an injection acts: one arm, or (Flexos IMU classes only) the back IMU.
enum class SimFaultTarget : uint8_t { kLeft = 0, kRight = 1, kTrunk = 2 };

/// One injection, as the simulator keeps it.
struct SimFaultSpec {
  SimFaultClass cls = SimFaultClass::kImuNan;
  SimFaultTarget target = SimFaultTarget::kLeft;
  double onset_s = 0;        ///< simulator time it starts, s
  double duration_s = INFINITY;  ///< how long it lasts, s (+inf: until removed)
  double magnitude = NAN;    ///< class unit; NaN: the class default
};

}  // namespace exo
