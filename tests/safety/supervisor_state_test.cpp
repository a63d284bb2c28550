// The supervisor's state machine: latching, clear, estop, safe stops, enable
// refusal, the fault records and the disable request.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/safety/supervisor_rig.hpp"

namespace exo {
namespace {

/// One Flexos tick whose left arm IMU reads NaN.
ActuatorCommand nan_tick(SupervisorRig* rig, const ActuatorCommand& command) {
  SensorFrame frame = flexos_frame(rig->tick);
  frame.arm[0].imu_q_deg = NAN;
  return rig->step(frame, command);
}

/// One Flexos tick whose right motor encoder reads NaN.
ActuatorCommand encoder_nan_tick(SupervisorRig* rig, const ActuatorCommand& command) {
  SensorFrame frame = flexos_frame(rig->tick);
  frame.arm[1].motor_rad = NAN;
  return rig->step(frame, command);
}

TEST(SupervisorState, StartsDisabledWithNothingLatched) {
  Supervisor supervisor;
  supervisor.configure(flexos_safety());
  EXPECT_EQ(supervisor.state(), SafetyState::kDisabled);
  EXPECT_EQ(supervisor.status().fault_count, 0);
  EXPECT_EQ(supervisor.enable_refusal(), nullptr);
  FaultRecord record;
  EXPECT_FALSE(supervisor.pop_new_fault(&record));
  EXPECT_FALSE(supervisor.take_disable_request());
}

TEST(SupervisorState, GoesDisabledEnabledFaultClearDisabledEnabledAndNeverBackByItself) {
  SupervisorRig rig(flexos_safety());
  const ActuatorCommand command = torque_command(3.0, 3.0);
  rig.device_enabled = false;
  rig.run_flexos(10, command);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  rig.device_enabled = true;
  EXPECT_EQ(rig.run_flexos(10, command).arm[0].motor_torque_Nm, 3.0);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kEnabled);

  encoder_nan_tick(&rig, command);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kFault);
  EXPECT_TRUE(rig.supervisor.take_disable_request());
  EXPECT_FALSE(rig.supervisor.take_disable_request());  // once
  // The fault gone, the output stays STO: latched.
  EXPECT_TRUE(is_sto(rig.run_flexos(1000, command)));
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kFault);

  ASSERT_TRUE(rig.supervisor.clear(rig.tick));
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  // The device not yet disabled (the loop has not got to it): still nothing re-enables.
  EXPECT_TRUE(is_sto(rig.run_flexos(20, command)));
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  rig.device_enabled = false;
  EXPECT_TRUE(is_sto(rig.run_flexos(5, command)));
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  rig.device_enabled = true;  // `enable`
  EXPECT_EQ(rig.run_flexos(1, command).arm[0].motor_torque_Nm, 3.0);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
}

TEST(SupervisorState, ClearIsFalseWhenNothingIsLatched) {
  SupervisorRig rig(flexos_safety());
  rig.run_flexos(5, torque_command(1.0, 1.0));
  EXPECT_FALSE(rig.supervisor.clear(rig.tick));
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
  EXPECT_EQ(rig.run_flexos(1, torque_command(1.0, 1.0)).arm[1].motor_torque_Nm, 1.0);
}

TEST(SupervisorState, ClearDropsTheFaultsButKeepsTheirTotal) {
  SupervisorRig rig(flexos_safety());
  encoder_nan_tick(&rig, torque_command(0, 0));
  rig.supervisor.estop(rig.tick);
  EXPECT_EQ(rig.supervisor.status().fault_count, 2);
  ASSERT_TRUE(rig.supervisor.clear(rig.tick));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  EXPECT_EQ(rig.supervisor.status().faults_total, 2u);
  EXPECT_EQ(rig.supervisor.status().faults[0].code, FaultCode::kNone);
  EXPECT_EQ(rig.supervisor.enable_refusal(), nullptr);
}

TEST(SupervisorState, ClearLatchesAFaultThatIsStillPresentAgainAtOnce) {
  const SafetyConfig config = flexos_safety();
  // A value fault, a stale sensor and an unanswering drive (their histories restart).
  struct Case {
    std::string name;
    void (*inject)(SensorFrame*);
    FaultCode code;
  };
  const Case cases[] = {
      {"encoder NaN", [](SensorFrame* f) { f->arm[0].motor_rad = NAN; }, FaultCode::kSensorNan},
      {"arm IMU stale", [](SensorFrame* f) { f->arm[0].angle_rx_t_s = 0; }, FaultCode::kSensorStale},
      {"drive not answering", [](SensorFrame* f) { f->arm[1].drive_rx_t_s = 0; }, FaultCode::kDriveTimeout},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    SupervisorRig rig(config);
    rig.run_flexos(100, torque_command(1.0, 1.0));
    SensorFrame frame = flexos_frame(rig.tick);
    c.inject(&frame);
    rig.step(frame, torque_command(1.0, 1.0));
    ASSERT_EQ(rig.supervisor.state(), SafetyState::kFault);
    rig.device_enabled = false;  // the loop disabled the device
    rig.run_flexos(5, torque_command(0, 0, false));
    ASSERT_TRUE(rig.supervisor.clear(rig.tick));
    FaultRecord record;
    while (rig.supervisor.pop_new_fault(&record)) {
    }
    frame = flexos_frame(rig.tick);
    c.inject(&frame);
    const uint64_t tick = rig.tick;
    EXPECT_TRUE(is_sto(rig.step(frame, torque_command(0, 0, false))));
    EXPECT_EQ(rig.supervisor.state(), SafetyState::kFault);
    ASSERT_TRUE(rig.supervisor.pop_new_fault(&record));
    EXPECT_EQ(record.code, c.code);
    EXPECT_EQ(record.tick, tick);
    EXPECT_EQ(rig.supervisor.status().faults_total, 2u);
  }
}

TEST(SupervisorState, EstopFromEveryStateCutsTheTorqueAtOnce) {
  const SafetyConfig config = flexos_safety();
  struct Case {
    std::string name;
    void (*reach)(SupervisorRig*);
    SafetyState before;
  };
  const Case cases[] = {
      {"disabled", [](SupervisorRig* r) { r->device_enabled = false; r->run_flexos(5, torque_command(0, 0, false)); },
       SafetyState::kDisabled},
      {"enabled", [](SupervisorRig* r) { r->run_flexos(5, torque_command(5.0, -5.0)); }, SafetyState::kEnabled},
      {"stopping",
       [](SupervisorRig* r) {
         r->run_flexos(5, torque_command(5.0, -5.0));
         r->supervisor.safe_stop(true, r->tick);
         r->run_flexos(5, torque_command(5.0, -5.0));
       },
       SafetyState::kStopping},
      {"fault (SS1 ramping)",
       [](SupervisorRig* r) {
         r->run_flexos(5, torque_command(5.0, -5.0));
         nan_tick(r, torque_command(5.0, -5.0));
       },
       SafetyState::kFault},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    SupervisorRig rig(config);
    c.reach(&rig);
    ASSERT_EQ(rig.supervisor.state(), c.before);
    rig.supervisor.estop(rig.tick);
    EXPECT_EQ(rig.supervisor.state(), SafetyState::kFault);  // at once, before the next output
    EXPECT_EQ(rig.supervisor.reaction(), Reaction::kSto);
    EXPECT_TRUE(rig.supervisor.take_disable_request() || c.before == SafetyState::kFault);
    EXPECT_TRUE(is_sto(rig.step(flexos_frame(rig.tick), torque_command(5.0, -5.0))));
    EXPECT_EQ(rig.supervisor.enable_refusal(), std::string("fault latched"));
    const SafetyStatus& status = rig.supervisor.status();
    const FaultRecord& last = status.faults[static_cast<size_t>(status.fault_count - 1)];
    EXPECT_EQ(last.code, FaultCode::kEstop);
    EXPECT_EQ(last.source, FaultSource::kNone);
    EXPECT_EQ(last.arm, -1);
  }
}

TEST(SupervisorState, EstopOnHpulseHoldsTheSpindlesAtOnceFromEveryState) {
  for (const bool homing : {false, true}) {
    for (const bool enabled : {false, true}) {
      SCOPED_TRACE(std::string(homing ? "homing" : "not homing") + (enabled ? ", enabled" : ", disabled"));
      SupervisorRig rig(hpulse_safety());
      rig.device_enabled = enabled;
      rig.device_homing = homing;
      rig.run_hpulse(5, spindle_command(7.0), 5.0);
      rig.supervisor.estop(rig.tick);
      EXPECT_EQ(rig.supervisor.state(), SafetyState::kFault);
      const ActuatorCommand out = rig.step(hpulse_frame(rig.tick, 5.0), spindle_command(7.0));
      EXPECT_TRUE(is_hold(out));
      EXPECT_EQ(out.arm[0].spindle_target_mm, 5.0);
      EXPECT_EQ(rig.supervisor.reaction(), Reaction::kHold);
    }
  }
}

TEST(SupervisorState, EnableIsRefusedWhileAFaultIsLatched) {
  SupervisorRig rig(hpulse_safety());
  EXPECT_EQ(rig.supervisor.enable_refusal(), nullptr);
  rig.supervisor.estop(rig.tick);
  ASSERT_NE(rig.supervisor.enable_refusal(), nullptr);
  EXPECT_EQ(std::string(rig.supervisor.enable_refusal()), "fault latched");
  rig.run_hpulse(100, spindle_command(5.0));
  EXPECT_EQ(std::string(rig.supervisor.enable_refusal()), "fault latched");
  ASSERT_TRUE(rig.supervisor.clear(rig.tick));
  EXPECT_EQ(rig.supervisor.enable_refusal(), nullptr);
}

TEST(SupervisorState, NewFaultsPopOldestFirstOnceEach) {
  SupervisorRig rig(flexos_safety());
  SensorFrame frame = flexos_frame(rig.tick);
  frame.arm[1].motor_rad = NAN;  // encoder, right
  frame.trunk_deg = NAN;         // trunk
  rig.step(frame, torque_command(0, 0));
  rig.supervisor.estop(rig.tick);
  FaultRecord record;
  ASSERT_TRUE(rig.supervisor.pop_new_fault(&record));
  EXPECT_EQ(record.code, FaultCode::kSensorNan);
  EXPECT_EQ(record.source, FaultSource::kEncoder);
  EXPECT_EQ(record.arm, 1);
  EXPECT_EQ(record.reaction, Reaction::kSto);
  ASSERT_TRUE(rig.supervisor.pop_new_fault(&record));
  EXPECT_EQ(record.source, FaultSource::kTrunk);
  EXPECT_EQ(record.reaction, Reaction::kSs1);
  ASSERT_TRUE(rig.supervisor.pop_new_fault(&record));
  EXPECT_EQ(record.code, FaultCode::kEstop);
  EXPECT_FALSE(rig.supervisor.pop_new_fault(&record));
}

TEST(SupervisorState, TheSameFaultOnTheSameSensorLatchesOnceAndAnotherSideLatchesAgain) {
  SupervisorRig rig(flexos_safety());
  for (int n = 0; n < 50; ++n) encoder_nan_tick(&rig, torque_command(0, 0));
  rig.supervisor.estop(rig.tick);
  rig.supervisor.estop(rig.tick + 1);
  EXPECT_EQ(rig.supervisor.status().fault_count, 2);
  EXPECT_EQ(rig.supervisor.status().faults_total, 2u);
  SensorFrame frame = flexos_frame(rig.tick);
  frame.arm[0].motor_rad = NAN;  // the other side: a new fault
  frame.arm[1].motor_rad = NAN;
  rig.step(frame, torque_command(0, 0));
  EXPECT_EQ(rig.supervisor.status().fault_count, 3);
  FaultRecord record;
  int popped = 0;
  while (rig.supervisor.pop_new_fault(&record)) ++popped;
  EXPECT_EQ(popped, 3);
}

TEST(SupervisorState, FaultsBeyondTheListAreCountedButNotListed) {
  SupervisorRig rig(flexos_safety());
  SensorFrame frame = flexos_frame(rig.tick);
  for (ArmSensors& arm : frame.arm) {
    arm.motor_rad = arm.deflection_rad = arm.current_A = arm.imu_q_deg = arm.imu_rate_dps = NAN;
  }
  frame.trunk_deg = NAN;
  frame.emergency_stopped = true;
  rig.step(frame, torque_command(NAN, NAN));
  // encoder ×2, drive ×2, angle ×2 (rate and angle are one sensor_nan each side), trunk,
  // watchdog, cmd_nan ×2 = 10
  EXPECT_EQ(rig.supervisor.status().faults_total, 10u);
  EXPECT_EQ(rig.supervisor.status().fault_count, kMaxLatchedFaults);
  for (int n = 0; n < 10; ++n) rig.step(frame, torque_command(NAN, NAN));
  EXPECT_EQ(rig.supervisor.status().faults_total, 10u);  // deduped beyond the list too
  FaultRecord record;
  int popped = 0;
  while (rig.supervisor.pop_new_fault(&record)) ++popped;
  EXPECT_EQ(popped, kMaxLatchedFaults);
}

TEST(SupervisorState, ARecordCarriesTheFrameTimeAndTheOffendingValue) {
  SupervisorRig rig(flexos_safety());
  rig.run_flexos(1234, torque_command(0, 0));
  SensorFrame frame = flexos_frame(rig.tick);
  frame.arm[0].current_A = 40.0;
  rig.step(frame, torque_command(0, 0));
  frame = flexos_frame(rig.tick);
  frame.arm[0].current_A = 41.0;
  rig.step(frame, torque_command(0, 0));
  const FaultRecord fault = rig.only_fault();
  EXPECT_EQ(fault.code, FaultCode::kOvercurrent);
  EXPECT_EQ(fault.tick, 1235u);
  EXPECT_DOUBLE_EQ(fault.t_s, 1.235);
  EXPECT_EQ(fault.value, 41.0);
}

TEST(SupervisorState, ACommandedSs1StopEndsInStoAndDisabledOnceTheDeviceTurnsItsMotorsOff) {
  SupervisorRig rig(flexos_safety());
  rig.run_flexos(100, torque_command(8.0, -2.0));
  rig.supervisor.safe_stop(true, rig.tick);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kStopping);
  EXPECT_TRUE(rig.supervisor.take_disable_request());
  EXPECT_NE(rig.supervisor.enable_refusal(), nullptr);
  ActuatorCommand out = rig.step(flexos_frame(rig.tick), torque_command(8.0, -2.0));
  EXPECT_EQ(out.arm[0].motor_torque_Nm, 8.0);  // the envelope starts at the last output
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kStopping);
  rig.device_enabled = false;  // the loop disabled the device: its motors are off
  for (int n = 0; n < 300; ++n) {
    out = rig.step(flexos_frame(rig.tick), torque_command(0, 0, false));
    EXPECT_TRUE(is_sto(out));
    EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  }
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  EXPECT_EQ(rig.supervisor.enable_refusal(), nullptr);
}

TEST(SupervisorState, ACommandedSs1RampFollowsAStillEnabledDeviceWithinTheEnvelope) {
  const SafetyConfig config = flexos_safety();
  const uint64_t ramp_ticks = config.ticks(config.ss1_ramp_s);
  SupervisorRig rig(config);
  rig.run_flexos(100, torque_command(8.0, -2.0));
  rig.supervisor.safe_stop(true, rig.tick);
  for (uint64_t elapsed = 0; elapsed < ramp_ticks; ++elapsed) {
    const ActuatorCommand out = rig.step(flexos_frame(rig.tick), torque_command(8.0, -2.0));
    const double fraction = 1.0 - static_cast<double>(elapsed) / static_cast<double>(ramp_ticks);
    EXPECT_NEAR(out.arm[0].motor_torque_Nm, 8.0 * fraction, 1e-9);
    EXPECT_NEAR(out.arm[1].motor_torque_Nm, -2.0 * fraction, 1e-9);
  }
  EXPECT_TRUE(is_sto(rig.step(flexos_frame(rig.tick), torque_command(8.0, -2.0))));
  // The device still enabled: STO holds until it reports disabled; the state is disabled.
  EXPECT_TRUE(is_sto(rig.run_flexos(10, torque_command(8.0, -2.0))));
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
}

TEST(SupervisorState, ASafeStopWithoutRampIsStoAtOnceAndDisabled) {
  SupervisorRig rig(flexos_safety());
  rig.run_flexos(100, torque_command(8.0, -2.0));
  rig.supervisor.safe_stop(false, rig.tick);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  EXPECT_TRUE(rig.supervisor.take_disable_request());
  EXPECT_TRUE(is_sto(rig.step(flexos_frame(rig.tick), torque_command(8.0, -2.0))));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
}

TEST(SupervisorState, ASafeStopWithoutRampEndsARampingStopOrSs1FaultAtOnce) {
  for (const bool fault : {false, true}) {
    SCOPED_TRACE(fault ? "SS1 fault" : "commanded SS1");
    SupervisorRig rig(flexos_safety());
    rig.run_flexos(100, torque_command(8.0, -2.0));
    if (fault)
      nan_tick(&rig, torque_command(8.0, -2.0));
    else
      rig.supervisor.safe_stop(true, rig.tick);
    EXPECT_FALSE(is_sto(rig.run_flexos(10, torque_command(8.0, -2.0))));
    rig.supervisor.safe_stop(false, rig.tick);  // a second SIGINT skips the ramp
    EXPECT_TRUE(is_sto(rig.step(flexos_frame(rig.tick), torque_command(8.0, -2.0))));
  }
}

TEST(SupervisorState, AnHpulseSafeStopHoldsTheSpindlesUntilTheDeviceIsDisabledThenIdles) {
  for (const bool ramp : {true, false}) {
    SCOPED_TRACE(ramp ? "ramp" : "at once");
    SupervisorRig rig(hpulse_safety());
    rig.run_hpulse(100, spindle_command(7.0), 5.0);
    rig.supervisor.safe_stop(ramp, rig.tick);
    EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
    ActuatorCommand out = rig.step(hpulse_frame(rig.tick, 5.0), spindle_command(7.0));
    EXPECT_TRUE(is_hold(out));
    EXPECT_EQ(out.arm[1].spindle_target_mm, 5.0);
    rig.device_enabled = false;
    rig.step(hpulse_frame(rig.tick, 5.01), spindle_command(5.01, false));
    out = rig.step(hpulse_frame(rig.tick, 5.01), spindle_command(5.01, false));
    EXPECT_FALSE(out.arm[0].spindle_quick_stop);
    EXPECT_FALSE(out.arm[0].spindle_enabled);
    EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
    EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  }
}

TEST(SupervisorState, ConfigureRestartsEverything) {
  SupervisorRig rig(flexos_safety());
  encoder_nan_tick(&rig, torque_command(1.0, 1.0));
  ASSERT_EQ(rig.supervisor.state(), SafetyState::kFault);
  rig.supervisor.configure(flexos_safety());
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  EXPECT_EQ(rig.supervisor.status().faults_total, 0u);
  FaultRecord record;
  EXPECT_FALSE(rig.supervisor.pop_new_fault(&record));
  EXPECT_FALSE(rig.supervisor.take_disable_request());
  EXPECT_EQ(rig.run_flexos(1, torque_command(1.0, 1.0)).arm[0].motor_torque_Nm, 1.0);
}

}  // namespace
}  // namespace exo
