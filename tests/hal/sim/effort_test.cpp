// The simulated subject's shoulder effort in both simulators' frames.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>

#include "src/devices/device.hpp"
#include "src/devices/flexos/flexos_device.hpp"
#include "src/devices/hpulse/hpulse_device.hpp"
#include "src/hal/sim/effort_model.hpp"
#include "src/hal/sim/flexos_sim_hal.hpp"
#include "src/hal/sim/sim_hal.hpp"
#include "src/model/arm_model_profile.hpp"
#include "src/model/spring_torque.hpp"
#include "tests/devices/flexos_shipped_profile.hpp"
#include "tests/hal/sim/shipped_profile.hpp"

namespace exo {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
/// The Flexos paper's Table III: the 75 kg, 1.80 m subject's straight arm held
/// horizontal needs 11.11 N·m (printed to two decimals).
constexpr double kHorizontalArmNm = 11.11;
constexpr double kPrintedTolerance = 0.005;

double gravity_Nm(const Profile& profile, double shoulder_deg, double elbow_deg = 0, double load_kg = 0) {
  return shoulder_gravity_torque_Nm(arm_model_config_from_profile(profile).value(),
                                    anthropometry_from_profile(profile).value(), shoulder_deg, elbow_deg, load_kg);
}

double inertia_kg_m2(const Profile& profile, double elbow_deg = 0, double load_kg = 0) {
  return shoulder_inertia_kg_m2(arm_model_config_from_profile(profile).value(),
                                anthropometry_from_profile(profile).value(), elbow_deg, load_kg);
}

/// The H-PULSE profile with the spring's torque at 0 N·m: the exoskeleton gives nothing.
Profile hpulse_without_spring() {
  Profile profile = shipped_hpulse_profile();
  EXPECT_TRUE(profile.set("spring.peak_torque_min_Nm", 0).ok());
  EXPECT_TRUE(profile.set("spring.peak_torque_max_Nm", 0).ok());
  return profile;
}

struct HpulseRig {
  explicit HpulseRig(const Profile& profile = shipped_hpulse_profile()) : hal(7) {
    const Status status = hal.configure(profile, &params);
    EXPECT_TRUE(status.ok()) << status.message();
  }
  /// Runs `ticks` periods with the spindles driven to target_mm; the last frame.
  SensorFrame run(int ticks, double target_mm = 0) {
    ActuatorCommand command;
    for (ArmActuation& arm : command.arm) arm = {target_mm, true};
    SensorFrame frame;
    for (int i = 0; i < ticks; ++i) {
      hal.read(&frame);
      hal.write(command);
    }
    hal.read(&frame);
    return frame;
  }
  void set(const std::string& key, double value) {
    const int index = params.find(key);
    ASSERT_GE(index, 0) << key;
    params.apply(index, value);
    hal.param_changed(index);
  }
  SimHal hal;
  ParamTable params;
};

struct FlexosRig {
  explicit FlexosRig(const Profile& profile = shipped_flexos_profile()) : hal(7) {
    const Status status = hal.configure(profile, &params);
    EXPECT_TRUE(status.ok()) << status.message();
  }
  SensorFrame run(int ticks, double motor_torque_Nm = 0, bool enabled = false) {
    ActuatorCommand command;
    for (ArmActuation& arm : command.arm) {
      arm.motor_torque_Nm = motor_torque_Nm;
      arm.motor_enabled = enabled;
    }
    SensorFrame frame;
    for (int i = 0; i < ticks; ++i) {
      hal.read(&frame);
      hal.write(command);
    }
    hal.read(&frame);
    return frame;
  }
  FlexosSimHal hal;
  ParamTable params;
};

LoopCommand sim(CommandKind kind, double a = 0, double b = 0, double c = 0) {
  LoopCommand command;
  command.kind = kind;
  command.a = a;
  command.b = b;
  command.c = c;
  return command;
}

TEST(SimulatedEffort, AStaticHoldAtNinetyDegreesWithTheExoskeletonOffIsTheArmsGravityTorque) {
  const Profile profile = hpulse_without_spring();
  HpulseRig rig(profile);
  rig.hal.apply(sim(CommandKind::kSimHold, 90));
  const SensorFrame frame = rig.run(1000);
  for (size_t arm = 0; arm < 2; ++arm) {
    SCOPED_TRACE("arm " + std::to_string(arm));
    EXPECT_DOUBLE_EQ(frame.effort_Nm[arm], gravity_Nm(profile, 90));
    EXPECT_NEAR(frame.effort_Nm[arm], kHorizontalArmNm, kPrintedTolerance);
    EXPECT_EQ(frame.load_kg[arm], 0.0);
  }
}

TEST(SimulatedEffort, HpulseAtLevelSixRelievesTheShoulderByTheSpringTorque) {
  const Profile profile = shipped_hpulse_profile();
  const double range_mm = profile.value("spindle.range_mm");
  HpulseRig rig;
  rig.hal.apply(sim(CommandKind::kSimHold, 90));
  const SensorFrame at_zero = rig.run(1000, 0);
  const SensorFrame at_six = rig.run(60000, range_mm);  // the spindle travels to full pre-tension
  ASSERT_NEAR(rig.hal.true_spindle_mm(Arm::kLeft), range_mm, 1e-6);
  SpringConfig spring;
  spring.range_mm = range_mm;
  spring.peak_torque_min_Nm = profile.value("spring.peak_torque_min_Nm");
  spring.peak_torque_max_Nm = profile.value("spring.peak_torque_max_Nm");
  spring.shape_x_deg = profile.find_table("spring.shape")->x;
  spring.shape_y = profile.find_table("spring.shape")->y;
  EXPECT_NEAR(at_zero.effort_Nm[0], gravity_Nm(profile, 90) - spring_torque_Nm(spring, 90, 0), 1e-12);
  EXPECT_NEAR(at_six.effort_Nm[0],
              gravity_Nm(profile, 90) - spring_torque_Nm(spring, 90, rig.hal.true_spindle_mm(Arm::kLeft)), 1e-12);
  EXPECT_NEAR(at_six.effort_Nm[0], kHorizontalArmNm - profile.value("spring.peak_torque_max_Nm"), kPrintedTolerance);
  EXPECT_LT(at_six.effort_Nm[0], at_zero.effort_Nm[0]);
}

TEST(SimulatedEffort, ALoadRaisesTheEffortByItsWeightTimesItsLeverArm) {
  const Profile profile = hpulse_without_spring();
  const double height_m = profile.value("subject.height_m");
  const double lever_m = height_m * (profile.value("arm.upper_length_fraction") + profile.value("arm.forearm_length_fraction") +
                                     profile.value("arm.hand_com_fraction") * profile.value("arm.hand_length_fraction"));
  const double weight_N_per_kg = profile.value("arm.gravity_m_per_s2");
  constexpr double kLoadKg = 2.0;
  Trace trace;
  trace.t_s = {0.0, 0.01, 0.02};
  trace.theta_deg[index(Arm::kLeft)] = {90, 90, 90};
  trace.load_kg[index(Arm::kLeft)] = {kLoadKg, kLoadKg, kLoadKg};
  for (const bool from_trace : {true, false}) {
    SCOPED_TRACE(from_trace ? "the trace's load column" : "kSimLoad");
    HpulseRig rig(profile);
    if (from_trace) {
      LoopCommand command = sim(CommandKind::kSimTrace);
      command.trace = &trace;
      rig.hal.apply(command);
    } else {
      rig.hal.apply(sim(CommandKind::kSimHold, 90));
      LoopCommand load = sim(CommandKind::kSimLoad, kLoadKg);
      load.arms = ArmMask::only(Arm::kLeft);
      rig.hal.apply(load);
    }
    const SensorFrame frame = rig.run(1000);
    EXPECT_NEAR(frame.effort_Nm[0] - gravity_Nm(profile, 90), kLoadKg * weight_N_per_kg * lever_m, 1e-9);
    EXPECT_EQ(frame.load_kg[0], kLoadKg);
    EXPECT_EQ(frame.load_kg[1], from_trace ? kLoadKg : 0.0);  // the trace's only arm drives both
  }
}

TEST(SimulatedEffort, AFlexedElbowShortensTheLeverArm) {
  const Profile profile = hpulse_without_spring();
  Trace trace;
  trace.t_s = {0.0, 1.0};
  trace.theta_deg[index(Arm::kLeft)] = {90, 90};
  trace.elbow_deg[index(Arm::kLeft)] = {90, 90};
  HpulseRig rig(profile);
  LoopCommand command = sim(CommandKind::kSimTrace);
  command.trace = &trace;
  rig.hal.apply(command);
  const SensorFrame frame = rig.run(1000);
  EXPECT_NEAR(frame.effort_Nm[0], gravity_Nm(profile, 90, 90), 1e-12);
  // The forearm points up: only the upper arm's length is left as the lever of the
  // forearm, hand and load.
  EXPECT_LT(frame.effort_Nm[0], 0.75 * gravity_Nm(profile, 90));
}

TEST(SimulatedEffort, TheInertiaTermFollowsTheShouldersAccelerationOnASine) {
  const Profile profile = hpulse_without_spring();
  constexpr double kMeanDeg = 90, kAmplitudeDeg = 30, kPeriodS = 2.0;
  const double omega = 2 * std::numbers::pi / kPeriodS;
  const double peak_accel = kAmplitudeDeg * kRadPerDeg * omega * omega;
  const double inertia = inertia_kg_m2(profile);
  HpulseRig rig(profile);
  rig.hal.apply(sim(CommandKind::kSimSine, kMeanDeg, kAmplitudeDeg, kPeriodS));
  rig.run(1000);  // past the 0.5 s blend
  const double h_s = profile.value("subject.accel_step_s");
  double max_abs_error_Nm = 0;
  double effort_at_bottom_Nm = 0, effort_at_top_Nm = 0;
  for (int tick = 1000; tick <= 3000; ++tick) {
    SensorFrame frame;
    rig.hal.read(&frame);
    const double t_s = rig.hal.time_s();
    const double q_deg = rig.hal.true_angle_deg(Arm::kLeft);
    // The forward difference at t is the centred one at t + h: O(h²) from q̈(t + h).
    const double accel = -peak_accel * std::sin(omega * (t_s + h_s));
    const double inertial_Nm = frame.effort_Nm[0] - gravity_Nm(profile, q_deg);
    max_abs_error_Nm = std::max(max_abs_error_Nm, std::fabs(inertial_Nm - inertia * accel));
    if (tick == 1500) effort_at_bottom_Nm = frame.effort_Nm[0];  // q = 60 deg, accelerating upward
    if (tick == 2500) effort_at_top_Nm = frame.effort_Nm[0];     // q = 120 deg, accelerating downward
    rig.hal.write(ActuatorCommand{});
  }
  // Peak I·q̈ is about 2.7 N·m for the paper's subject.
  EXPECT_GT(inertia * peak_accel, 2.0);
  // The centred second difference of a sine is off by (ωh)²/12 of its peak (to leading order).
  const double truncation = (omega * h_s) * (omega * h_s) / 12;
  EXPECT_LT(max_abs_error_Nm, (1.1 * truncation + 1e-4) * inertia * peak_accel);
  // Gravity is the same at 60 and 120 deg: the difference is the inertia, 2·I·q̈max.
  EXPECT_NEAR(effort_at_bottom_Nm - effort_at_top_Nm, 2 * inertia * peak_accel, 0.04 * inertia * peak_accel);
  EXPECT_GT(effort_at_bottom_Nm, gravity_Nm(profile, 60));
}

TEST(SimulatedEffort, ExtensorEffortAppearsWhenTheSpringOutweighsALightArm) {
  const Profile profile = shipped_hpulse_profile();
  HpulseRig rig;
  rig.set("subject.mass_kg", 30);  // live, as `set subject.mass_kg 30`
  rig.hal.apply(sim(CommandKind::kSimHold, 20));
  const SensorFrame frame = rig.run(60000, profile.value("spindle.range_mm"));
  Profile light = profile;
  ASSERT_TRUE(light.set("subject.mass_kg", 30).ok());
  EXPECT_LT(gravity_Nm(light, 20), 2.0);
  EXPECT_LT(frame.effort_Nm[0], 0.0) << "the spring lifts harder than the light arm weighs";
  EXPECT_LT(frame.effort_Nm[1], 0.0);
}

TEST(SimulatedEffort, FlexosDisabledHoldIsTheGravityTorqueAndTheJointTorqueRelievesIt) {
  const Profile profile = shipped_flexos_profile();
  FlexosRig rig;
  rig.hal.apply(sim(CommandKind::kSimHold, 90));
  const SensorFrame off = rig.run(3000);
  EXPECT_NEAR(off.effort_Nm[0], kHorizontalArmNm, 0.02);
  const SensorFrame on = rig.run(3000, 5.0, true);
  EXPECT_NEAR(on.effort_Nm[0], gravity_Nm(profile, 90) - rig.hal.plant(Arm::kLeft).joint_torque_Nm(), 1e-12);
  EXPECT_NEAR(on.effort_Nm[0], kHorizontalArmNm - 5.0, 0.05);
}

TEST(SimulatedEffort, FlexosExtensorEffortWhenTheJointTorqueExceedsGravityWithTheArmLow) {
  const Profile profile = shipped_flexos_profile();
  FlexosRig rig;
  rig.hal.apply(sim(CommandKind::kSimHold, 20));
  constexpr double kMotorNm = 8.0;
  ASSERT_LT(gravity_Nm(profile, 20), kMotorNm);
  const SensorFrame frame = rig.run(4000, kMotorNm, true);
  EXPECT_NEAR(frame.effort_Nm[0], gravity_Nm(profile, 20) - kMotorNm, 0.1);
  EXPECT_LT(frame.effort_Nm[0], 0.0);
}

TEST(SimulatedEffort, FlexosTraceDrivesTheTrunkAndTheLoad) {
  Trace trace;
  trace.t_s = {0.0, 1.0};
  trace.theta_deg[index(Arm::kRight)] = {30, 30};
  trace.load_kg[index(Arm::kRight)] = {3, 3};
  trace.trunk_deg = {40, 40};
  FlexosRig rig;
  LoopCommand command = sim(CommandKind::kSimTrace);
  command.trace = &trace;
  rig.hal.apply(command);
  const SensorFrame frame = rig.run(1000);
  EXPECT_NEAR(rig.hal.true_trunk_deg(), 40.0, 1e-12);
  EXPECT_EQ(frame.load_kg[0], 3.0);
  EXPECT_EQ(frame.load_kg[1], 3.0);
}

TEST(SimulatedEffort, FlexosFollowsTheDevicesLiveAnthropometry) {
  const Profile profile = shipped_flexos_profile();
  FlexosDevice device;
  FlexosSimHal hal(7);
  ParamTable params;
  ASSERT_TRUE(device.configure(profile, &params).ok());
  ASSERT_TRUE(hal.configure(profile, &params).ok());
  const int mass = params.find("subject.mass_kg");
  ASSERT_GE(mass, 0);
  EXPECT_EQ(params.bindings()[static_cast<size_t>(mass)].owner, kDeviceOwner);
  LoopCommand hold = sim(CommandKind::kSimHold, 90);
  hal.apply(hold);
  SensorFrame frame;
  for (int i = 0; i < 1000; ++i) {
    hal.read(&frame);
    hal.write(ActuatorCommand{});
  }
  hal.read(&frame);
  const double at_75_kg = frame.effort_Nm[0];
  params.apply(mass, 150);  // `set subject.mass_kg 150`: the loop tells the device only
  device.param_changed(mass);
  hal.write(ActuatorCommand{});
  hal.read(&frame);
  EXPECT_NEAR(frame.effort_Nm[0], 2 * at_75_kg, 0.01);
}

TEST(SimulatedEffort, HpulseFollowsTheDevicesLiveSpring) {
  const Profile profile = shipped_hpulse_profile();
  HpulseDevice device;
  SimHal hal(7);
  ParamTable params;
  ASSERT_TRUE(device.configure(profile, &params).ok());
  ASSERT_TRUE(hal.configure(profile, &params).ok());
  const int peak = params.find("spring.peak_torque_min_Nm");
  ASSERT_GE(peak, 0);
  EXPECT_EQ(params.bindings()[static_cast<size_t>(peak)].owner, kDeviceOwner);
  const int mass = params.find("subject.mass_kg");
  ASSERT_GE(mass, 0);
  EXPECT_EQ(params.bindings()[static_cast<size_t>(mass)].owner, kHalOwner);
  hal.apply(sim(CommandKind::kSimHold, 90));
  SensorFrame frame;
  for (int i = 0; i < 1000; ++i) hal.write(ActuatorCommand{});
  hal.read(&frame);
  const double before = frame.effort_Nm[0];
  params.apply(peak, profile.value("spring.peak_torque_min_Nm") + 1.0);
  device.param_changed(peak);
  hal.write(ActuatorCommand{});
  hal.read(&frame);
  EXPECT_NEAR(frame.effort_Nm[0], before - 1.0, 1e-9);  // spindle at 0 mm: the peak is the minimum
}

TEST(SimulatedEffort, ForwardSecondDifferenceIsTheAccelerationInRadians) {
  EXPECT_NEAR(forward_second_difference_rad_per_s2(10, 11, 14, 0.1), 200 * kRadPerDeg, 1e-12);
  EXPECT_EQ(forward_second_difference_rad_per_s2(10, 11, 14, 0), 0.0);
}

TEST(SimulatedEffort, SensorFrameEffortIsUnknownByDefault) {
  const SensorFrame frame;
  EXPECT_TRUE(std::isnan(frame.effort_Nm[0]));
  EXPECT_TRUE(std::isnan(frame.effort_Nm[1]));
  EXPECT_EQ(frame.load_kg[0], 0.0);
}

}  // namespace
}  // namespace exo
