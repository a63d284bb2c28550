// Fault injection in the simulated hardware, tick by tick: what each injected class
// does to the frame, the plant or the command before its onset, during and after it.
// Most tests run two simulators with the same seed and scenario side by side, one of
// them with the injection, and compare their frames.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <functional>
#include <initializer_list>
#include <numbers>
#include <string>

#include "src/core/wall_clock.hpp"
#include "src/hal/sim/flexos_sim_hal.hpp"
#include "src/hal/sim/sim_fault.hpp"
#include "src/hal/sim/sim_fault_injector.hpp"
#include "src/hal/sim/sim_hal.hpp"
#include "tests/devices/flexos_shipped_profile.hpp"
#include "tests/hal/sim/shipped_profile.hpp"

namespace exo {
namespace {

using C = SimFaultClass;

constexpr double kRateHz = 1000;  // loop.rate_Hz of both shipped profiles
constexpr int kOnsetTick = 100;   // every window below: onset 0.1 s after tick 0 ...
constexpr int kEndTick = 150;     // ... for 0.05 s
constexpr int kLastTick = 220;

/// A kSimFault command: onset `after_s` from now, for `for_s`, on `arms` (or the back IMU).
LoopCommand fault(C cls, double after_s = kOnsetTick / kRateHz, double for_s = (kEndTick - kOnsetTick) / kRateHz,
                  double magnitude = NAN, ArmMask arms = ArmMask::only(Arm::kLeft), bool trunk = false) {
  LoopCommand c;
  c.kind = CommandKind::kSimFault;
  c.level = static_cast<int>(cls);
  c.arms = arms;
  c.flag = trunk;
  c.a = after_s;
  c.b = for_s;
  c.c = magnitude;
  return c;
}

LoopCommand remove_faults() {
  LoopCommand c;
  c.kind = CommandKind::kSimFault;
  c.level = -1;
  return c;
}

LoopCommand sim(CommandKind kind, double a = 0, double b = 0, double c = 0, bool flag = false) {
  LoopCommand command;
  command.kind = kind;
  command.a = a;
  command.b = b;
  command.c = c;
  command.flag = flag;
  return command;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool in_window(int tick) { return tick >= kOnsetTick && tick < kEndTick; }

/// Both H-PULSE arms' spindles moving toward `target_mm`.
ActuatorCommand spindles_to(double target_mm, bool enabled = true, bool quick_stop = false) {
  ActuatorCommand c;
  for (ArmActuation& arm : c.arm) {
    arm.spindle_target_mm = target_mm;
    arm.spindle_enabled = enabled;
    arm.spindle_quick_stop = quick_stop;
  }
  return c;
}

/// Both Flexos motors enabled at `torque_Nm`.
ActuatorCommand motors_at(double torque_Nm, bool enabled = true) {
  ActuatorCommand c;
  for (ArmActuation& arm : c.arm) {
    arm.motor_torque_Nm = torque_Nm;
    arm.motor_enabled = enabled;
  }
  return c;
}

/// One simulator, configured with a shipped profile.
template <class Hal>
struct Rig {
  explicit Rig(const Profile& profile, uint64_t seed = 11) : hal(seed) {
    const Status status = hal.configure(profile, &params);
    EXPECT_TRUE(status.ok()) << status.message();
  }
  /// Reads this tick's frame, then writes `command`.
  SensorFrame step(const ActuatorCommand& command) {
    SensorFrame frame;
    hal.read(&frame);
    hal.write(command);
    return frame;
  }
  Hal hal;
  ParamTable params;
};

using HpulseRig = Rig<SimHal>;
using FlexosRig = Rig<FlexosSimHal>;

/// Two simulators with the same seed and scenario; only `faulty` gets injections.
template <class Hal>
struct Twin {
  Twin(const Profile& profile, std::initializer_list<LoopCommand> scenario) : faulty(profile), reference(profile) {
    for (const LoopCommand& command : scenario) {
      faulty.hal.apply(command);
      reference.hal.apply(command);
    }
  }
  Rig<Hal> faulty, reference;
};

/// The H-PULSE scenario: both arms on a sine, the spindles moving up (noise on).
Twin<SimHal> hpulse_twin() { return Twin<SimHal>(shipped_hpulse_profile(), {sim(CommandKind::kSimSine, 60, 40, 1.0)}); }

/// The Flexos scenario: both arms on a sine, the trunk bending, 1 N·m on both motors.
Twin<FlexosSimHal> flexos_twin() {
  return Twin<FlexosSimHal>(shipped_flexos_profile(),
                            {sim(CommandKind::kSimSine, 60, 40, 1.0), sim(CommandKind::kSimTrunk, 40)});
}

// ---------------------------------------------------------------- H-PULSE, per class

struct HpulseCase {
  const char* name;
  LoopCommand injection;
  /// Checks the left arm of the faulty frame during the window (`held`: the faulty
  /// frame of the tick before the onset).
  std::function<void(const ArmSensors& faulty, const ArmSensors& reference, const ArmSensors& held)> during;
  /// The offset spindle_mm keeps after the window, mm.
  double spindle_offset_after_mm = 0;
};

TEST(SimHalFaults, EachArmFaultActsOnTheTargetedArmDuringItsWindowOnly) {
  const HpulseCase cases[] = {
      {"imu_nan", fault(C::kImuNan),
       [](const ArmSensors& f, const ArmSensors& r, const ArmSensors&) {
         EXPECT_TRUE(std::isnan(f.theta_deg));
         EXPECT_EQ(f.angle_rx_t_s, r.angle_rx_t_s);
       }},
      {"imu_jump", fault(C::kImuJump),
       [](const ArmSensors& f, const ArmSensors& r, const ArmSensors&) {
         EXPECT_EQ(f.theta_deg, r.theta_deg + 30.0);  // the class default
         EXPECT_EQ(f.angle_rx_t_s, r.angle_rx_t_s);
       }},
      {"imu_jump with a magnitude", fault(C::kImuJump, 0.1, 0.05, -7.5),
       [](const ArmSensors& f, const ArmSensors& r, const ArmSensors&) { EXPECT_EQ(f.theta_deg, r.theta_deg - 7.5); }},
      {"imu_stale", fault(C::kImuStale),
       [](const ArmSensors& f, const ArmSensors& r, const ArmSensors& held) {
         EXPECT_EQ(f.theta_deg, held.theta_deg);
         EXPECT_EQ(f.angle_rx_t_s, held.angle_rx_t_s);
         EXPECT_GT(r.angle_rx_t_s, held.angle_rx_t_s);
       }},
      {"spindle_sensor_lost", fault(C::kSpindleSensorLost),
       [](const ArmSensors& f, const ArmSensors& r, const ArmSensors&) {
         EXPECT_FALSE(f.spindle_sensor_ok);
         EXPECT_TRUE(std::isnan(f.spindle_mm));
         EXPECT_EQ(f.home_switch, r.home_switch);  // the switch reads the true position
       },
       1.5},
  };
  for (const HpulseCase& c : cases) {
    SCOPED_TRACE(c.name);
    Twin<SimHal> twin = hpulse_twin();
    twin.faulty.hal.apply(c.injection);
    SensorFrame held;
    for (int tick = 0; tick < kLastTick; ++tick) {
      SCOPED_TRACE("tick " + std::to_string(tick));
      const SensorFrame f = twin.faulty.step(spindles_to(5.0));
      const SensorFrame r = twin.reference.step(spindles_to(5.0));
      const ArmSensors &fl = f.arm[0], &rl = r.arm[0];
      EXPECT_EQ(twin.faulty.hal.active_fault_count(), in_window(tick + 1) ? 1 : 0);  // now at tick + 1
      // The right arm is never touched; the left one only in the window.
      EXPECT_TRUE(same_bits(f.arm[1].theta_deg, r.arm[1].theta_deg));
      EXPECT_TRUE(same_bits(f.arm[1].spindle_mm, r.arm[1].spindle_mm));
      EXPECT_TRUE(f.arm[1].spindle_sensor_ok);
      EXPECT_EQ(r.arm[0].angle_rx_t_s, r.t_s);
      if (in_window(tick)) {
        c.during(fl, rl, held.arm[0]);
      } else {
        EXPECT_TRUE(same_bits(fl.theta_deg, rl.theta_deg));
        EXPECT_EQ(fl.angle_rx_t_s, r.t_s);
        EXPECT_TRUE(fl.spindle_sensor_ok);
        const double offset_mm = tick >= kEndTick ? c.spindle_offset_after_mm : 0.0;
        EXPECT_NEAR(fl.spindle_mm, rl.spindle_mm + offset_mm, 1e-12);
      }
      EXPECT_EQ(f.missed_cycles, 0u);
      held = f;
    }
  }
}

TEST(SimHalFaults, TheLostSpindleSensorsOffsetStaysUntilTheDeviceHomes) {
  HpulseRig rig(shipped_hpulse_profile());
  rig.hal.apply(fault(C::kSpindleSensorLost, 0, 0.01, 2.0));
  SensorFrame frame;
  // The servo runs on its encoder: 3 mm there is 1 mm of true travel.
  for (int tick = 0; tick < 3000; ++tick) frame = rig.step(spindles_to(3.0));
  EXPECT_GT(rig.hal.true_spindle_mm(Arm::kLeft), 0.5);
  EXPECT_NEAR(frame.arm[0].spindle_mm, rig.hal.true_spindle_mm(Arm::kLeft) + 2.0, 0.01);
  EXPECT_EQ(rig.hal.faults().held_count(), 0) << "an ended injection leaves the table";
  // Homing drives to the home switch, which reads the true position.
  for (int tick = 0; tick < 30000 && !frame.arm[0].home_switch; ++tick) frame = rig.step(spindles_to(0.0));
  EXPECT_TRUE(frame.arm[0].home_switch);
  EXPECT_NEAR(frame.arm[0].spindle_mm, 2.0, 0.06);
  // There the drive zeroes its encoder: the lost counts are gone.
  ActuatorCommand zero = spindles_to(0.0);
  for (ArmActuation& arm : zero.arm) {
    arm.spindle_enabled = false;
    arm.spindle_set_zero = true;
  }
  frame = rig.step(zero);
  frame = rig.step(spindles_to(1.0));
  EXPECT_NEAR(frame.arm[0].spindle_mm, rig.hal.true_spindle_mm(Arm::kLeft), 0.06);
  EXPECT_LT(frame.arm[0].spindle_mm, 0.06);
}

TEST(SimHalFaults, ASpindleStallHoldsTheSpindleStillWhileTheOtherMoves) {
  HpulseRig rig(shipped_hpulse_profile());
  rig.hal.apply(fault(C::kSpindleStall));
  double stalled_at_mm = 0;
  for (int tick = 0; tick < kLastTick; ++tick) {
    SCOPED_TRACE("tick " + std::to_string(tick));
    const double left_mm = rig.hal.true_spindle_mm(Arm::kLeft), right_mm = rig.hal.true_spindle_mm(Arm::kRight);
    rig.step(spindles_to(5.0));
    EXPECT_GT(rig.hal.true_spindle_mm(Arm::kRight), right_mm);
    if (tick == kOnsetTick) stalled_at_mm = left_mm;
    if (in_window(tick)) {
      EXPECT_EQ(rig.hal.true_spindle_mm(Arm::kLeft), stalled_at_mm);
      EXPECT_EQ(rig.hal.true_spindle_mm_per_s(Arm::kLeft), 0.0);
    } else {
      EXPECT_GT(rig.hal.true_spindle_mm(Arm::kLeft), left_mm);
    }
  }
  EXPECT_GT(stalled_at_mm, 0.0);
}

TEST(SimHalFaults, AnEndstopBlocksTheSpindleAndClosesTheEndSwitchThereUntilItEnds) {
  const Profile profile = shipped_hpulse_profile();
  const double band_mm = profile.value("spindle.switch_band_mm");
  const double block_mm = 0.2;
  HpulseRig rig(profile);
  rig.hal.apply(fault(C::kSpindleEndstop, 0.1, 2.0, block_mm));  // ticks 100 .. 2099
  bool closed_seen = false;
  for (int tick = 0; tick < 3000; ++tick) {
    SCOPED_TRACE("tick " + std::to_string(tick));
    const double read_at_mm = rig.hal.true_spindle_mm(Arm::kLeft);
    const SensorFrame frame = rig.step(spindles_to(5.0));
    if (tick >= 100 && tick < 2100) {
      ASSERT_LE(rig.hal.true_spindle_mm(Arm::kLeft), block_mm);
      EXPECT_EQ(frame.arm[0].end_switch, read_at_mm >= block_mm - band_mm);
      closed_seen = closed_seen || frame.arm[0].end_switch;
    } else {
      EXPECT_FALSE(frame.arm[0].end_switch);
    }
    EXPECT_FALSE(frame.arm[1].end_switch);
  }
  EXPECT_TRUE(closed_seen);
  EXPECT_GT(rig.hal.true_spindle_mm(Arm::kLeft), block_mm + band_mm) << "the block is gone";
  EXPECT_GT(rig.hal.true_spindle_mm(Arm::kRight), block_mm + band_mm);
}

// ---------------------------------------------------------------- Flexos, per class

struct ImuView {
  double angle_deg, rate_dps, rx_t_s;
};

ImuView imu_view(const SensorFrame& frame, SimFaultTarget target) {
  if (target == SimFaultTarget::kTrunk) return {frame.trunk_deg, frame.trunk_rate_dps, frame.trunk_rx_t_s};
  const ArmSensors& arm = frame.arm[static_cast<size_t>(target)];
  return {arm.imu_q_deg, arm.imu_rate_dps, arm.angle_rx_t_s};
}

void expect_same_imu(const ImuView& a, const ImuView& b) {
  EXPECT_TRUE(same_bits(a.angle_deg, b.angle_deg));
  EXPECT_TRUE(same_bits(a.rate_dps, b.rate_dps));
  EXPECT_EQ(a.rx_t_s, b.rx_t_s);
}

void expect_same_drive(const ArmSensors& a, const ArmSensors& b) {
  EXPECT_TRUE(same_bits(a.motor_rad, b.motor_rad));
  EXPECT_TRUE(same_bits(a.deflection_rad, b.deflection_rad));
  EXPECT_TRUE(same_bits(a.current_A, b.current_A));
  EXPECT_EQ(a.drive_rx_t_s, b.drive_rx_t_s);
}

TEST(FlexosSimHalFaults, EachImuFaultActsOnTheTargetedImuDuringItsWindowOnly) {
  const double range_dps = shipped_flexos_profile().value("imu.rate_range_dps");
  const struct {
    C cls;
    std::function<void(const ImuView& faulty, const ImuView& reference, const ImuView& held)> during;
  } cases[] = {
      {C::kImuNan,
       [](const ImuView& f, const ImuView& r, const ImuView&) {
         EXPECT_TRUE(std::isnan(f.angle_deg));
         EXPECT_TRUE(std::isnan(f.rate_dps));
         EXPECT_EQ(f.rx_t_s, r.rx_t_s);
       }},
      {C::kImuFrozen,
       [](const ImuView& f, const ImuView& r, const ImuView& held) {
         EXPECT_EQ(f.angle_deg, held.angle_deg);
         EXPECT_EQ(f.rate_dps, held.rate_dps);
         EXPECT_EQ(f.rx_t_s, r.rx_t_s);
       }},
      {C::kImuJump,
       [](const ImuView& f, const ImuView& r, const ImuView&) {
         EXPECT_EQ(f.angle_deg, r.angle_deg + 30.0);
         EXPECT_EQ(f.rate_dps, r.rate_dps);
         EXPECT_EQ(f.rx_t_s, r.rx_t_s);
       }},
      {C::kImuStale,
       [](const ImuView& f, const ImuView&, const ImuView& held) {
         EXPECT_EQ(f.angle_deg, held.angle_deg);
         EXPECT_EQ(f.rate_dps, held.rate_dps);
         EXPECT_EQ(f.rx_t_s, held.rx_t_s);
       }},
      {C::kImuSaturation,
       [range_dps](const ImuView& f, const ImuView& r, const ImuView&) {
         EXPECT_EQ(f.angle_deg, r.angle_deg);
         EXPECT_EQ(f.rate_dps, range_dps);
         EXPECT_EQ(f.rx_t_s, r.rx_t_s);
       }},
  };
  const SimFaultTarget all_imus[] = {SimFaultTarget::kLeft, SimFaultTarget::kRight, SimFaultTarget::kTrunk};
  for (const auto& c : cases) {
    for (const SimFaultTarget target : {SimFaultTarget::kLeft, SimFaultTarget::kTrunk}) {
      const bool trunk = target == SimFaultTarget::kTrunk;
      SCOPED_TRACE(std::string(sim_fault_info(c.cls).name) + (trunk ? " on the back IMU" : " on the left arm IMU"));
      Twin<FlexosSimHal> twin = flexos_twin();
      twin.faulty.hal.apply(fault(c.cls, 0.1, 0.05, NAN, ArmMask::only(Arm::kLeft), trunk));
      ASSERT_EQ(twin.faulty.hal.faults().held_count(), 1);
      SensorFrame held;
      int new_samples_in_window = 0, changes_in_window = 0;
      for (int tick = 0; tick < kLastTick; ++tick) {
        SCOPED_TRACE("tick " + std::to_string(tick));
        const SensorFrame f = twin.faulty.step(motors_at(1.0));
        const SensorFrame r = twin.reference.step(motors_at(1.0));
        for (const SimFaultTarget imu : all_imus) {
          if (imu == target && in_window(tick)) {
            c.during(imu_view(f, imu), imu_view(r, imu), imu_view(held, imu));
            if (imu_view(r, imu).rx_t_s == r.t_s) ++new_samples_in_window;
            if (imu_view(r, imu).angle_deg != imu_view(held, imu).angle_deg) ++changes_in_window;
          } else {
            expect_same_imu(imu_view(f, imu), imu_view(r, imu));
          }
        }
        for (size_t arm = 0; arm < 2; ++arm) expect_same_drive(f.arm[arm], r.arm[arm]);
        held = f;
      }
      EXPECT_EQ(new_samples_in_window, 5) << "the 100 Hz IMU delivered during the 50 ms window";
      EXPECT_GT(changes_in_window, 0) << "the true reading moved, so a held value shows";
    }
  }
}

TEST(FlexosSimHalFaults, EachDriveReadingFaultActsOnTheTargetedArmDuringItsWindowOnly) {
  const Profile profile = shipped_flexos_profile();
  const double range_rad = profile.value("safety.encoder_range_rad");
  const struct {
    C cls;
    double magnitude;
    std::function<void(const ArmSensors& faulty, const ArmSensors& reference, const ArmSensors& held)> during;
  } cases[] = {
      {C::kEncoderWrap, NAN,
       [range_rad](const ArmSensors& f, const ArmSensors& r, const ArmSensors&) {
         EXPECT_EQ(f.motor_rad, r.motor_rad + range_rad);  // one turn, the class default
         EXPECT_EQ(f.deflection_rad, r.deflection_rad);
       }},
      {C::kEncoderWrap, -2,
       [range_rad](const ArmSensors& f, const ArmSensors& r, const ArmSensors&) {
         EXPECT_EQ(f.motor_rad, r.motor_rad - 2 * range_rad);
       }},
      {C::kSeaStuck, NAN,
       [](const ArmSensors& f, const ArmSensors& r, const ArmSensors& held) {
         EXPECT_EQ(f.deflection_rad, held.deflection_rad);
         EXPECT_EQ(f.motor_rad, r.motor_rad);
       }},
      {C::kOvercurrent, NAN,
       [](const ArmSensors& f, const ArmSensors& r, const ArmSensors&) {
         EXPECT_EQ(f.current_A, r.current_A + 10.0);
         EXPECT_EQ(f.drive_rx_t_s, r.drive_rx_t_s);
       }},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(sim_fault_info(c.cls).name) + " " + std::to_string(c.magnitude));
    Twin<FlexosSimHal> twin = flexos_twin();
    twin.faulty.hal.apply(fault(c.cls, 0.1, 0.05, c.magnitude));
    SensorFrame held;
    int deflection_changes = 0;
    for (int tick = 0; tick < kLastTick; ++tick) {
      SCOPED_TRACE("tick " + std::to_string(tick));
      const SensorFrame f = twin.faulty.step(motors_at(1.0));
      const SensorFrame r = twin.reference.step(motors_at(1.0));
      if (in_window(tick)) {
        c.during(f.arm[0], r.arm[0], held.arm[0]);
        if (r.arm[0].deflection_rad != held.arm[0].deflection_rad) ++deflection_changes;
      } else {
        expect_same_drive(f.arm[0], r.arm[0]);
      }
      expect_same_drive(f.arm[1], r.arm[1]);
      for (const SimFaultTarget imu : {SimFaultTarget::kLeft, SimFaultTarget::kRight, SimFaultTarget::kTrunk})
        expect_same_imu(imu_view(f, imu), imu_view(r, imu));
      held = f;
    }
    EXPECT_GT(deflection_changes, 0);
  }
}

TEST(FlexosSimHalFaults, TamperChangesTheTargetedArmsTorqueCommandDuringItsWindowOnly) {
  const struct {
    C cls;
    double magnitude;
    double expected_Nm;  // from 2 N·m (NaN: NaN)
  } cases[] = {
      {C::kCmdNan, NAN, NAN},
      {C::kGainX10, NAN, 20.0},
      {C::kGainX10, 3.0, 6.0},
      {C::kSignFlip, NAN, -2.0},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(sim_fault_info(c.cls).name) + " " + std::to_string(c.magnitude));
    FlexosRig rig(shipped_flexos_profile());
    rig.hal.apply(fault(c.cls, 0.1, 0.05, c.magnitude, ArmMask::only(Arm::kRight)));
    for (int tick = 0; tick < kLastTick; ++tick) {
      SCOPED_TRACE("tick " + std::to_string(tick));
      SensorFrame frame;
      rig.hal.read(&frame);
      ActuatorCommand command = motors_at(2.0);
      rig.hal.tamper(&command);
      EXPECT_EQ(command.arm[0].motor_torque_Nm, 2.0);
      EXPECT_TRUE(command.arm[1].motor_enabled);
      if (in_window(tick)) {
        if (std::isnan(c.expected_Nm))
          EXPECT_TRUE(std::isnan(command.arm[1].motor_torque_Nm));
        else
          EXPECT_EQ(command.arm[1].motor_torque_Nm, c.expected_Nm);
      } else {
        EXPECT_EQ(command.arm[1].motor_torque_Nm, 2.0);
      }
      rig.hal.write(command);
    }
  }
}

TEST(FlexosSimHalFaults, ADriveTimeoutKeepsTheLastTorqueHoldsItsAnswerAndStillObeysSto) {
  const double kt = shipped_flexos_profile().value("drive.torque_constant_Nm_per_A");
  FlexosRig rig(shipped_flexos_profile());
  rig.hal.apply(fault(C::kDriveTimeout, 0.1, 0.05));
  SensorFrame held;
  for (int tick = 0; tick < kLastTick; ++tick) {
    SCOPED_TRACE("tick " + std::to_string(tick));
    // 2 N·m before the onset; from then on the device asks for -1 N·m, and for STO
    // (motor off) in the second half of the window.
    const bool sto = tick >= 130 && tick < kEndTick;
    const ActuatorCommand command = tick < kOnsetTick ? motors_at(2.0) : motors_at(-1.0, !sto);
    const SensorFrame frame = rig.step(command);
    const double left_Nm = rig.hal.applied_torque_Nm(Arm::kLeft);
    EXPECT_EQ(rig.hal.applied_torque_Nm(Arm::kRight), tick < kOnsetTick ? 2.0 : (sto ? 0.0 : -1.0));
    EXPECT_EQ(frame.arm[1].drive_rx_t_s, frame.t_s);
    if (in_window(tick)) {
      EXPECT_EQ(left_Nm, sto ? 0.0 : 2.0);
      EXPECT_EQ(frame.arm[0].drive_rx_t_s, held.arm[0].drive_rx_t_s);
      EXPECT_EQ(frame.arm[0].current_A, held.arm[0].current_A);
    } else {
      EXPECT_EQ(left_Nm, tick < kOnsetTick ? 2.0 : -1.0);
      EXPECT_EQ(frame.arm[0].drive_rx_t_s, frame.t_s);
      // The current of the previous period: 0 N·m after the STO at the window's end.
      const double previous_Nm = tick < kOnsetTick ? 2.0 : (tick == kEndTick ? 0.0 : -1.0);
      if (tick > 0) {
        EXPECT_EQ(frame.arm[0].current_A, previous_Nm / kt);
      }
    }
    held = frame;
  }
}

// ---------------------------------------------------------------- device-wide classes

TEST(SimFaults, AnOverrunBurstReportsItsMissedCyclesEveryTickOfItsWindowOnBothSimulators) {
  const struct {
    double magnitude;
    uint32_t expected;
  } cases[] = {{NAN, 2}, {3.4, 3}, {5.6, 6}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.magnitude);
    HpulseRig hpulse(shipped_hpulse_profile());
    FlexosRig flexos(shipped_flexos_profile());
    hpulse.hal.apply(fault(C::kOverrunBurst, 0.1, 0.05, c.magnitude, ArmMask::both()));
    flexos.hal.apply(fault(C::kOverrunBurst, 0.1, 0.05, c.magnitude, ArmMask::both()));
    EXPECT_EQ(hpulse.hal.faults().held_count(), 1) << "one device-wide injection, whatever the arms";
    for (int tick = 0; tick < kLastTick; ++tick) {
      SCOPED_TRACE("tick " + std::to_string(tick));
      const uint32_t expected = in_window(tick) ? c.expected : 0u;
      EXPECT_EQ(hpulse.step(spindles_to(0)).missed_cycles, expected);
      EXPECT_EQ(flexos.step(motors_at(0)).missed_cycles, expected);
    }
  }
}

TEST(SimFaults, AClockStepStepsTheRealtimeOffsetAtItsOnsetAndBackAtItsEndAndNotTheFrames) {
  ASSERT_EQ(realtime_offset_ns(), 0);
  Twin<SimHal> twin = hpulse_twin();
  twin.faulty.hal.apply(fault(C::kClockStep, 0.1, 0.05));
  for (int tick = 0; tick < kLastTick; ++tick) {
    SCOPED_TRACE("tick " + std::to_string(tick));
    const SensorFrame f = twin.faulty.step(spindles_to(3));
    const SensorFrame r = twin.reference.step(spindles_to(3));
    EXPECT_EQ(realtime_offset_ns(), in_window(tick) ? 3600'000'000'000 : 0);
    EXPECT_EQ(f.t_s, r.t_s);
    EXPECT_TRUE(same_bits(f.arm[0].theta_deg, r.arm[0].theta_deg));
  }
  FlexosRig flexos(shipped_flexos_profile());
  flexos.hal.apply(fault(C::kClockStep, 0, 0.01, -2.5));
  flexos.step({});
  EXPECT_EQ(realtime_offset_ns(), -2'500'000'000);
  timespec raw{};
  clock_gettime(CLOCK_REALTIME, &raw);
  const int64_t raw_before_ns = raw.tv_sec * 1'000'000'000LL + raw.tv_nsec;
  const int64_t stepped_ns = realtime_now_ns();
  clock_gettime(CLOCK_REALTIME, &raw);
  const int64_t raw_after_ns = raw.tv_sec * 1'000'000'000LL + raw.tv_nsec;
  EXPECT_GE(stepped_ns, raw_before_ns - 2'500'000'000);
  EXPECT_LE(stepped_ns, raw_after_ns - 2'500'000'000);
  for (int tick = 0; tick < 10; ++tick) flexos.step({});
  EXPECT_EQ(realtime_offset_ns(), 0);
}

TEST(SimFaults, AClockStepInForceIsSteppedBackOnRemovalReconfigurationAndDestruction) {
  {
    HpulseRig rig(shipped_hpulse_profile());
    rig.hal.apply(fault(C::kClockStep, 0, INFINITY, 10));
    rig.step({});
    EXPECT_EQ(realtime_offset_ns(), 10'000'000'000);
    rig.hal.apply(remove_faults());
    rig.step({});
    EXPECT_EQ(realtime_offset_ns(), 0);
    rig.hal.apply(fault(C::kClockStep, 0, INFINITY, 10));
    rig.step({});
    ParamTable other;
    ASSERT_TRUE(rig.hal.configure(shipped_hpulse_profile(), &other).ok());
    EXPECT_EQ(realtime_offset_ns(), 0);
    rig.hal.apply(fault(C::kClockStep, 0, INFINITY, 10));
    rig.step({});
    EXPECT_EQ(realtime_offset_ns(), 10'000'000'000);
  }
  EXPECT_EQ(realtime_offset_ns(), 0);
}

constexpr double kHangS = 0.02;

TEST(SimFaults, ALoopHangBlocksTheReadOfItsOnsetTickOnceForItsDurationOnBothSimulators) {
  auto check = [](auto& rig) {
    rig.hal.apply(fault(C::kLoopHang, 0.002, kHangS, NAN, ArmMask::both()));
    for (int tick = 0; tick < 2; ++tick) rig.step({});
    const SimFaultInjection& injection = rig.hal.faults().held(0);
    EXPECT_EQ(injection.onset_tick, 2u);
    EXPECT_FALSE(injection.hung);
    const auto before = std::chrono::steady_clock::now();
    SensorFrame frame;
    rig.hal.read(&frame);
    // A lower bound only: the busy-wait cannot return before its deadline.
    EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count(), kHangS);
    EXPECT_TRUE(rig.hal.faults().held(0).hung);
    EXPECT_EQ(frame.t_s, 0.002) << "simulated time does not move during the hang";
    rig.hal.write({});
    ASSERT_EQ(rig.hal.faults().held_count(), 1) << "its window lasts 20 ticks";
    EXPECT_TRUE(rig.hal.faults().held(0).hung) << "the next reads of the window do not wait again";
  };
  {
    SCOPED_TRACE("hpulse");
    HpulseRig rig(shipped_hpulse_profile());
    check(rig);
  }
  {
    SCOPED_TRACE("flexos");
    FlexosRig rig(shipped_flexos_profile());
    check(rig);
  }
}

// ---------------------------------------------------------------- the table

TEST(SimFaults, RemovalDropsPendingInjectionsAndEndsActiveOnesAtOnce) {
  Twin<FlexosSimHal> twin = flexos_twin();
  twin.faulty.hal.apply(fault(C::kImuNan, 0, INFINITY));
  twin.faulty.hal.apply(fault(C::kOvercurrent, 0, INFINITY, 5, ArmMask::both()));
  twin.faulty.hal.apply(fault(C::kImuJump, 0.5, 1.0, NAN, ArmMask::only(Arm::kLeft), true));
  for (int tick = 0; tick < 50; ++tick) {
    twin.faulty.step(motors_at(1));
    twin.reference.step(motors_at(1));
  }
  EXPECT_EQ(twin.faulty.hal.active_fault_count(), 3);
  EXPECT_EQ(twin.faulty.hal.faults().held_count(), 4);
  twin.faulty.hal.apply(remove_faults());
  EXPECT_EQ(twin.faulty.hal.active_fault_count(), 0);
  for (int tick = 0; tick < 1000; ++tick) {
    SCOPED_TRACE("tick " + std::to_string(tick));
    const SensorFrame f = twin.faulty.step(motors_at(1));
    const SensorFrame r = twin.reference.step(motors_at(1));
    for (size_t arm = 0; arm < 2; ++arm) expect_same_drive(f.arm[arm], r.arm[arm]);
    for (const SimFaultTarget imu : {SimFaultTarget::kLeft, SimFaultTarget::kRight, SimFaultTarget::kTrunk})
      expect_same_imu(imu_view(f, imu), imu_view(r, imu));
  }
  EXPECT_EQ(twin.faulty.hal.faults().held_count(), 0);
}

TEST(SimFaults, EachSimulatorRefusesTheOtherDevicesClassesAndTheBackImuWhereItHasNone) {
  for (size_t i = 0; i < kSimFaults.size(); ++i) {
    const auto cls = static_cast<C>(i);
    SCOPED_TRACE(std::string(kSimFaults[i].name));
    HpulseRig hpulse(shipped_hpulse_profile());
    FlexosRig flexos(shipped_flexos_profile());
    hpulse.hal.apply(fault(cls, 0, 1));
    flexos.hal.apply(fault(cls, 0, 1));
    EXPECT_EQ(hpulse.hal.faults().held_count(), sim_fault_applies(cls, "hpulse") ? 1 : 0);
    EXPECT_EQ(hpulse.hal.faults().refused_count(), sim_fault_applies(cls, "hpulse") ? 0u : 1u);
    EXPECT_EQ(flexos.hal.faults().held_count(), sim_fault_applies(cls, "flexos") ? 1 : 0);
    EXPECT_EQ(flexos.hal.faults().refused_count(), sim_fault_applies(cls, "flexos") ? 0u : 1u);
    // The back IMU: only the Flexos IMU classes.
    hpulse.hal.apply(fault(cls, 0, 1, NAN, ArmMask::only(Arm::kLeft), true));
    flexos.hal.apply(fault(cls, 0, 1, NAN, ArmMask::only(Arm::kLeft), true));
    const bool device_wide = sim_fault_is_device_wide(cls);
    EXPECT_EQ(hpulse.hal.faults().held_count(),
              (sim_fault_applies(cls, "hpulse") ? 1 : 0) + (device_wide ? 1 : 0));
    EXPECT_EQ(flexos.hal.faults().held_count(),
              (sim_fault_applies(cls, "flexos") ? 1 : 0) +
                  (sim_fault_applies(cls, "flexos") && (device_wide || sim_fault_is_imu(cls)) ? 1 : 0));
  }
  // A refused class leaves the frames alone.
  Twin<SimHal> twin = hpulse_twin();
  twin.faulty.hal.apply(fault(C::kSeaStuck, 0, INFINITY));
  twin.faulty.hal.apply(fault(C::kImuFrozen, 0, INFINITY));
  for (int tick = 0; tick < 100; ++tick) {
    const SensorFrame f = twin.faulty.step(spindles_to(2));
    const SensorFrame r = twin.reference.step(spindles_to(2));
    ASSERT_TRUE(same_bits(f.arm[0].theta_deg, r.arm[0].theta_deg));
  }
}

TEST(SimFaults, BadCommandsAreRefusedAndTheTableHoldsAtMostItsCapacity) {
  const struct {
    const char* name;
    LoopCommand command;
  } refused[] = {
      {"negative onset", fault(C::kImuNan, -0.1, 1)},
      {"NaN onset", fault(C::kImuNan, NAN, 1)},
      {"zero duration", fault(C::kImuNan, 0, 0)},
      {"NaN duration", fault(C::kImuNan, 0, NAN)},
      {"endless hang", fault(C::kLoopHang, 0, INFINITY)},
      {"no arm", fault(C::kImuNan, 0, 1, NAN, ArmMask{false, false})},
      {"class out of range", [] {
         LoopCommand c = fault(C::kImuNan);
         c.level = static_cast<int>(C::kCount);
         return c;
       }()},
      {"clock step beyond the offset's range", fault(C::kClockStep, 0, 1, 1e12)},
  };
  for (const auto& c : refused) {
    SCOPED_TRACE(c.name);
    FlexosRig rig(shipped_flexos_profile());
    rig.hal.apply(c.command);
    EXPECT_EQ(rig.hal.faults().held_count(), 0);
    EXPECT_EQ(rig.hal.faults().refused_count(), 1u);
  }
  FlexosRig rig(shipped_flexos_profile());
  for (int i = 0; i < SimFaultInjector::kCapacity / 2; ++i) rig.hal.apply(fault(C::kImuJump, 0, 1, i, ArmMask::both()));
  EXPECT_EQ(rig.hal.faults().held_count(), SimFaultInjector::kCapacity);
  rig.hal.apply(fault(C::kImuNan, 0, 1));
  EXPECT_EQ(rig.hal.faults().held_count(), SimFaultInjector::kCapacity);
  EXPECT_EQ(rig.hal.faults().refused_count(), 1u);
  // Ended injections make room.
  for (int tick = 0; tick <= 1000; ++tick) rig.step({});
  EXPECT_EQ(rig.hal.faults().held_count(), 0);
  rig.hal.apply(fault(C::kImuNan, 0, 1));
  EXPECT_EQ(rig.hal.faults().held_count(), 1);
}

TEST(SimFaults, AnInjectionsWindowIsInWholeTicksFromTheTickItWasApplied) {
  FlexosRig rig(shipped_flexos_profile());
  for (int tick = 0; tick < 37; ++tick) rig.step({});
  rig.hal.apply(fault(C::kOvercurrent, 0.0104, 0.0026, 1.0, ArmMask::both()));
  const SimFaultInjection& injection = rig.hal.faults().held(0);
  EXPECT_EQ(injection.onset_tick, 47u);
  EXPECT_EQ(injection.end_tick, 50u);
  EXPECT_EQ(injection.spec.onset_s, 0.047);
  EXPECT_EQ(injection.spec.target, SimFaultTarget::kLeft);
  EXPECT_EQ(rig.hal.faults().held(1).spec.target, SimFaultTarget::kRight);
  EXPECT_EQ(rig.hal.faults().held(1).spec.magnitude, 1.0);
  for (int tick = 37; tick < 60; ++tick) {
    SCOPED_TRACE("tick " + std::to_string(tick));
    EXPECT_EQ(rig.hal.active_fault_count(), tick >= 47 && tick < 50 ? 2 : 0);
    rig.step({});
  }
  // A duration shorter than a tick still lasts one.
  rig.hal.apply(fault(C::kOvercurrent, 0, 1e-6));
  EXPECT_EQ(rig.hal.active_fault_count(), 1);
  rig.step({});
  EXPECT_EQ(rig.hal.active_fault_count(), 0);
}

}  // namespace
}  // namespace exo
