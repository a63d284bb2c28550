// The simulated Flexos hardware on its own.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "src/devices/device.hpp"
#include "src/hal/sim/flexos_sim_hal.hpp"
#include "src/model/arm_model.hpp"
#include "src/model/arm_model_profile.hpp"
#include "tests/devices/flexos_shipped_profile.hpp"

namespace exo {
namespace {

struct Rig {
  explicit Rig(uint64_t seed = 5, const Profile& profile = shipped_flexos_profile()) : hal(seed) {
    const Status status = hal.configure(profile, &params);
    EXPECT_TRUE(status.ok()) << status.message();
  }
  /// Steps `ticks` periods with the same command; returns the last frame read.
  SensorFrame run(int ticks, const ActuatorCommand& command = {}) {
    SensorFrame frame;
    for (int i = 0; i < ticks; ++i) {
      hal.read(&frame);
      hal.write(command);
    }
    return frame;
  }
  FlexosSimHal hal;
  ParamTable params;
};

LoopCommand sim(CommandKind kind, double a = 0, bool flag = false) {
  LoopCommand c;
  c.kind = kind;
  c.a = a;
  c.flag = flag;
  return c;
}

TEST(FlexosSimHal, StartsUprightArmsDownAndStillWithTheMountingOffsetsInTheReadings) {
  const Profile profile = shipped_flexos_profile();
  Rig rig;
  rig.hal.apply(sim(CommandKind::kSimNoise, 0, false));
  const SensorFrame frame = rig.run(100);
  EXPECT_TRUE(rig.hal.is_simulated());
  EXPECT_EQ(frame.trunk_deg, profile.value("imu.trunk_mounting_offset_deg"));
  EXPECT_EQ(frame.trunk_rate_dps, profile.value("imu.rate_bias_dps"));
  for (const ArmSensors& arm : frame.arm) {
    EXPECT_EQ(arm.imu_q_deg, profile.value("subject.angle_min_deg") + profile.value("imu.arm_mounting_offset_deg"));
    EXPECT_EQ(arm.motor_rad, 0.0);
    EXPECT_EQ(arm.deflection_rad, 0.0);
    EXPECT_TRUE(arm.valid);
  }
}

TEST(FlexosSimHal, TrunkCommandBendsTheSubjectWithTheBlend) {
  const Profile profile = shipped_flexos_profile();
  Rig rig;
  rig.hal.apply(sim(CommandKind::kSimNoise, 0, false));
  rig.hal.apply(sim(CommandKind::kSimTrunk, 70));
  const double transition_s = profile.value("subject.transition_s");
  rig.run(static_cast<int>(transition_s * 500));
  EXPECT_NEAR(rig.hal.true_trunk_deg(), 35.0, 0.5);  // smoothstep midpoint
  const SensorFrame frame = rig.run(static_cast<int>(transition_s * 1000));
  EXPECT_EQ(rig.hal.true_trunk_deg(), 70.0);
  EXPECT_NEAR(frame.trunk_deg, 70.0 + profile.value("imu.trunk_mounting_offset_deg"), 1e-9);
}

TEST(FlexosSimHal, AnArmHoldMovesTheLinkAndTheArmImuOnly) {
  Rig rig;
  rig.hal.apply(sim(CommandKind::kSimNoise, 0, false));
  LoopCommand hold = sim(CommandKind::kSimHold, 90);
  hold.arms = ArmMask::only(Arm::kRight);
  rig.hal.apply(hold);
  const SensorFrame frame = rig.run(2000);
  EXPECT_EQ(rig.hal.true_angle_deg(Arm::kRight), 90.0);
  EXPECT_EQ(rig.hal.true_angle_deg(Arm::kLeft), 0.0);
  EXPECT_NEAR(rig.hal.plant(Arm::kRight).link_angle_rad(), std::numbers::pi / 2, 1e-9);
  EXPECT_NEAR(frame.arm[1].imu_q_deg, 96.0, 1e-9);
  EXPECT_NEAR(frame.arm[0].imu_q_deg, 6.0, 1e-9);
  // Unpowered, the motor was dragged along: only friction keeps the spring loaded.
  EXPECT_LT(std::fabs(rig.hal.plant(Arm::kRight).joint_torque_Nm()), 0.2);
}

TEST(FlexosSimHal, TheMotorTorqueActsOnlyWhileTheMotorIsEnabled) {
  for (const bool enabled : {true, false}) {
    SCOPED_TRACE(enabled ? "enabled" : "disabled");
    Rig rig;
    ActuatorCommand command;
    for (ArmActuation& arm : command.arm) {
      arm.motor_torque_Nm = 1.0;
      arm.motor_enabled = enabled;
    }
    rig.run(3000, command);
    const double joint_Nm = rig.hal.plant(Arm::kLeft).joint_torque_Nm();
    if (enabled) {
      EXPECT_NEAR(joint_Nm, 1.0, 0.15);  // the arm held still resists the motor
    } else {
      EXPECT_EQ(joint_Nm, 0.0);
    }
  }
}

TEST(FlexosSimHal, WornOffLeavesTheJointTorqueOutOfTheEffortAndOnPutsItBack) {
  const Profile profile = shipped_flexos_profile();
  const double gravity_Nm = shoulder_gravity_torque_Nm(arm_model_config_from_profile(profile).value(),
                                                       anthropometry_from_profile(profile).value(), 90, 0, 0);
  Rig rig;
  rig.hal.apply(sim(CommandKind::kSimHold, 90));
  ActuatorCommand command;
  for (ArmActuation& arm : command.arm) {
    arm.motor_torque_Nm = 5.0;
    arm.motor_enabled = true;
  }
  auto step = [&](int ticks) {
    rig.run(ticks, command);
    SensorFrame frame;
    rig.hal.read(&frame);  // the frame of the present tick, with the plant as it is now
    return frame;
  };
  const SensorFrame worn_frame = step(3000);
  ASSERT_GT(rig.hal.plant(Arm::kLeft).joint_torque_Nm(), 4.0) << "the SEA must give a torque the test can see";
  EXPECT_NEAR(worn_frame.effort_Nm[0], gravity_Nm - rig.hal.plant(Arm::kLeft).joint_torque_Nm(), 1e-9);
  const struct {
    const char* name;
    bool on;
  } cases[] = {{"sim worn off", false}, {"sim worn on", true}, {"sim worn off again", false}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    rig.hal.apply(sim(CommandKind::kSimWorn, 0, c.on));
    const SensorFrame frame = step(1);
    for (Arm arm : kArms) {
      SCOPED_TRACE(arm == Arm::kLeft ? "left" : "right");
      const double joint_Nm = rig.hal.plant(arm).joint_torque_Nm();
      EXPECT_NEAR(frame.effort_Nm[static_cast<size_t>(index(arm))], c.on ? gravity_Nm - joint_Nm : gravity_Nm, 1e-9);
    }
  }
}

TEST(FlexosSimHal, ASineGivesTheArmImuItsRate) {
  Rig rig;
  rig.hal.apply(sim(CommandKind::kSimNoise, 0, false));
  LoopCommand sine = sim(CommandKind::kSimSine, 45);
  sine.b = 30;
  sine.c = 4;
  rig.hal.apply(sine);
  // The last read is at t = 4.02 s; 100 Hz and two samples of latency give the sample
  // of 4.00 s, a whole period in: the peak rate 30·2π/4 deg/s, plus the bias.
  const SensorFrame frame = rig.run(4021);
  const double peak_dps = 30 * 2 * std::numbers::pi / 4;
  EXPECT_NEAR(frame.arm[0].imu_rate_dps, peak_dps + shipped_flexos_profile().value("imu.rate_bias_dps"), 0.01);
}

TEST(FlexosSimHal, SameSeedGivesTheSameReadingsAndAnotherSeedOthers) {
  auto readings = [](uint64_t seed) {
    Rig rig(seed);
    std::vector<double> out;
    SensorFrame frame;
    for (int i = 0; i < 300; ++i) {
      rig.hal.read(&frame);
      rig.hal.write({});
      out.push_back(frame.trunk_deg);
      out.push_back(frame.arm[0].imu_q_deg);
      out.push_back(frame.arm[1].imu_rate_dps);
    }
    return out;
  };
  const std::vector<double> a = readings(3), b = readings(3), c = readings(4);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)), 0);
}

TEST(FlexosSimHal, RegistersItsKeysAsTheBackendsAndRefusesBadValues) {
  Rig rig;
  for (const char* key : {"imu.rate_Hz", "imu.arm_mounting_offset_deg", "sea.link_inertia_kg_m2",
                          "subject.transition_s", "drive.coulomb_friction_Nm"}) {
    SCOPED_TRACE(key);
    const int found = rig.params.find(key);
    ASSERT_GE(found, 0);
    EXPECT_EQ(rig.params.bindings()[static_cast<size_t>(found)].owner, kHalOwner);
  }
  for (const char* key : {"loop.rate_Hz", "sea.stiffness_Nm_per_rad"})
    EXPECT_LT(rig.params.find(key), 0) << key;
  // The effort's keys are the device's; configured alone, the simulator binds them.
  for (const char* key : {"subject.mass_kg", "arm.gravity_m_per_s2", "subject.accel_step_s"}) {
    SCOPED_TRACE(key);
    const int found = rig.params.find(key);
    ASSERT_GE(found, 0);
    EXPECT_EQ(rig.params.bindings()[static_cast<size_t>(found)].owner, kHalOwner);
  }
  Profile profile = shipped_flexos_profile();
  ASSERT_TRUE(profile.set("subject.angle_min_deg", 180).ok());
  const Status status = FlexosSimHal::check_profile(profile);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("subject.angle_min_deg: must be below subject.angle_max_deg"), std::string::npos)
      << status.message();
}

ActuatorCommand motors(double torque_Nm, bool enabled) {
  ActuatorCommand command;
  for (ArmActuation& arm : command.arm) {
    arm.motor_torque_Nm = torque_Nm;
    arm.motor_enabled = enabled;
  }
  return command;
}

TEST(FlexosSimHal, TheCurrentIsTheAppliedTorqueOverKtAndZeroWithTheMotorOff) {
  const double kt = shipped_flexos_profile().value("drive.torque_constant_Nm_per_A");
  const struct {
    const char* name;
    ActuatorCommand command;
    double expected_A;
  } cases[] = {
      {"2 N·m", motors(2.0, true), 2.0 / kt},
      {"-3.5 N·m", motors(-3.5, true), -3.5 / kt},
      {"motor off", motors(2.0, false), 0.0},
      {"NaN (the plant applies 0)", motors(NAN, true), 0.0},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    Rig rig;
    SensorFrame frame;
    rig.hal.read(&frame);
    EXPECT_EQ(frame.arm[0].current_A, 0.0) << "nothing applied yet";
    rig.hal.write(c.command);
    rig.hal.read(&frame);
    for (const ArmSensors& arm : frame.arm) EXPECT_EQ(arm.current_A, c.expected_A);
  }
}

TEST(FlexosSimHal, TheDriveAnswersEveryTickAndEachImuWhenItDeliversASample) {
  Rig rig;
  const double dt_s = 1.0 / 1000;  // loop.rate_Hz
  for (int tick = 0; tick < 500; ++tick) {
    SensorFrame frame;
    rig.hal.read(&frame);
    const double sample_t_s = static_cast<double>(tick - tick % 10) * dt_s;  // 100 Hz IMUs
    for (const ArmSensors& arm : frame.arm) {
      ASSERT_EQ(arm.drive_rx_t_s, frame.t_s) << "tick " << tick;
      ASSERT_EQ(arm.angle_rx_t_s, sample_t_s) << "tick " << tick;
    }
    ASSERT_EQ(frame.trunk_rx_t_s, sample_t_s) << "tick " << tick;
    ASSERT_EQ(frame.missed_cycles, 0u);
    ASSERT_FALSE(frame.emergency_stopped);
    rig.hal.write(motors(1.0, true));
  }
}

TEST(FlexosSimHal, AnEmergencyStopCutsTheTorqueWhateverTheCommandUntilReleased) {
  Rig rig;
  rig.run(1000, motors(3.0, true));
  ASSERT_EQ(rig.hal.applied_torque_Nm(Arm::kLeft), 3.0);
  rig.hal.emergency_stop();
  SensorFrame frame;
  for (int tick = 0; tick < 2000; ++tick) {
    rig.hal.read(&frame);
    ASSERT_TRUE(frame.emergency_stopped);
    rig.hal.write(motors(3.0, true));
    for (Arm arm : kArms) ASSERT_EQ(rig.hal.applied_torque_Nm(arm), 0.0) << "tick " << tick;
  }
  EXPECT_LT(std::fabs(rig.hal.plant(Arm::kLeft).joint_torque_Nm()), 0.2) << "the SEA unloaded";
  rig.hal.read(&frame);
  EXPECT_EQ(frame.arm[0].current_A, 0.0);
  rig.hal.release_emergency_stop();
  rig.hal.write(motors(3.0, true));
  rig.hal.read(&frame);
  EXPECT_FALSE(frame.emergency_stopped);
  EXPECT_EQ(rig.hal.applied_torque_Nm(Arm::kLeft), 3.0);
}

TEST(FlexosSimHal, TamperLeavesTheCommandAloneWithoutInjections) {
  Rig rig;
  ActuatorCommand command = motors(2.5, true);
  command.arm[1].motor_torque_Nm = -1.0;
  const ActuatorCommand original = command;
  for (int tick = 0; tick < 100; ++tick) {
    SensorFrame frame;
    rig.hal.read(&frame);
    rig.hal.tamper(&command);
    ASSERT_EQ(std::memcmp(&command, &original, sizeof command), 0) << "tick " << tick;
    rig.hal.write(command);
  }
}

TEST(FlexosSimHal, CheckProfileRefusesAMissingOrNonPositiveKtOrEncoderRange) {
  for (const char* key : {"drive.torque_constant_Nm_per_A", "safety.encoder_range_rad"}) {
    SCOPED_TRACE(key);
    Profile missing = shipped_flexos_profile();
    missing.params.erase(key);
    Status status = FlexosSimHal::check_profile(missing);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(std::string("params.") + key + ": missing"), std::string::npos)
        << status.message();
    Profile zero = shipped_flexos_profile();
    zero.params.at(key).value = 0;
    status = FlexosSimHal::check_profile(zero);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(std::string(key) + ": must be positive"), std::string::npos) << status.message();
  }
}

}  // namespace
}  // namespace exo
