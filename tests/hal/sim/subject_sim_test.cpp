#include "src/hal/sim/subject_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace exo {
namespace {

TEST(SubjectSim, StartsHoldingTheResetAngle) {
  SubjectSim subject;
  subject.set_transition(0.5);
  subject.reset(10.0);
  EXPECT_EQ(subject.angle_deg(0.0), 10.0);
  EXPECT_EQ(subject.angle_deg(100.0), 10.0);
}

TEST(SubjectSim, HoldBlendsWithASmoothstepOverTheTransitionTime) {
  SubjectSim subject;
  subject.set_transition(0.5);
  subject.reset(0.0);
  subject.hold(2.0, 90.0);
  const struct {
    double t_s, angle_deg;
  } cases[] = {
      {2.0, 0.0}, {2.125, 90.0 * 0.15625}, {2.25, 45.0}, {2.375, 90.0 * 0.84375}, {2.5, 90.0}, {9.0, 90.0},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE("t " + std::to_string(c.t_s));
    EXPECT_NEAR(subject.angle_deg(c.t_s), c.angle_deg, 1e-9);
  }
}

TEST(SubjectSim, BlendNeverJumpsBetweenTrajectories) {
  SubjectSim subject;
  subject.set_transition(0.5);
  subject.reset(0.0);
  subject.sine(0.0, 65.0, 45.0, 0.75);
  const double dt_s = 0.001;
  const double max_step_deg = 1.0;  // 1000 deg/s; a jump would move tens of degrees in one tick
  double previous = subject.angle_deg(0.0);
  for (int n = 1; n < 6000; ++n) {
    const double t_s = n * dt_s;
    if (n == 1000) subject.hold(t_s, 150.0);
    if (n == 1200) subject.sine(t_s, 40.0, 20.0, 2.0);  // a change during a blend
    const double angle = subject.angle_deg(t_s);
    ASSERT_LE(std::fabs(angle - previous), max_step_deg) << "tick " << n;
    previous = angle;
  }
}

TEST(SubjectSim, SinePhaseStartsAtTheCommandTime) {
  SubjectSim subject;
  subject.set_transition(0.0);
  subject.reset(65.0);
  subject.sine(3.0, 65.0, 45.0, 2.0);
  EXPECT_NEAR(subject.angle_deg(3.0), 65.0, 1e-9);
  EXPECT_NEAR(subject.angle_deg(3.5), 110.0, 1e-9);
  EXPECT_NEAR(subject.angle_deg(4.5), 20.0, 1e-9);
  EXPECT_NEAR(subject.angle_deg(5.0), 65.0, 1e-9);
}

TEST(SubjectSim, WithoutTransitionTheNewTrajectoryStartsAtOnce) {
  SubjectSim subject;
  subject.set_transition(0.0);
  subject.reset(0.0);
  subject.hold(1.0, 90.0);
  EXPECT_EQ(subject.angle_deg(1.0), 90.0);
}

TEST(SubjectSim, TraceInterpolatesFromItsFirstTimeAndHoldsItsLastValue) {
  Trace trace;
  trace.t_s = {10.0, 11.0, 12.0};
  trace.theta_deg[index(Arm::kRight)] = {20.0, 40.0, 100.0};
  SubjectSim subject;
  subject.set_transition(0.0);
  subject.reset(20.0);
  subject.trace(5.0, trace, Arm::kRight);
  const struct {
    double t_s, angle_deg;
  } cases[] = {{5.0, 20.0}, {5.5, 30.0}, {6.0, 40.0}, {6.25, 55.0}, {7.0, 100.0}, {30.0, 100.0}};
  for (const auto& c : cases) {
    SCOPED_TRACE("t " + std::to_string(c.t_s));
    EXPECT_NEAR(subject.angle_deg(c.t_s), c.angle_deg, 1e-9);
  }
}

Trace columns_trace() {
  Trace trace;
  trace.t_s = {10.0, 11.0, 12.0};
  trace.theta_deg[index(Arm::kLeft)] = {90.0, 90.0, 90.0};
  trace.elbow_deg[index(Arm::kLeft)] = {0.0, 40.0, 100.0};
  trace.load_kg[index(Arm::kLeft)] = {1.0, 3.0, 5.0};
  trace.trunk_deg = {0.0, 30.0, 60.0};
  return trace;
}

TEST(SubjectSim, TraceElbowIsInterpolatedAndItsLoadHeldFromSampleToSample) {
  const Trace trace = columns_trace();
  SubjectSim subject;
  subject.set_transition(0.0);
  subject.reset(0.0);
  subject.trace(5.0, trace, Arm::kLeft);
  const struct {
    double t_s, elbow_deg, load_kg;
  } cases[] = {{5.0, 0.0, 1.0}, {5.5, 20.0, 1.0}, {5.999, 39.96, 1.0}, {6.0, 40.0, 3.0},
               {6.5, 70.0, 3.0}, {7.0, 100.0, 5.0}, {30.0, 100.0, 5.0}};
  for (const auto& c : cases) {
    SCOPED_TRACE("t " + std::to_string(c.t_s));
    EXPECT_NEAR(subject.elbow_deg(c.t_s), c.elbow_deg, 1e-9);
    EXPECT_EQ(subject.load_kg(c.t_s), c.load_kg);
  }
}

TEST(SubjectSim, WithoutALoadColumnTheLoadIsTheLastSetLoadAndTheElbowStraight) {
  Trace trace = columns_trace();
  trace.load_kg[index(Arm::kLeft)].clear();
  trace.elbow_deg[index(Arm::kLeft)].clear();
  SubjectSim subject;
  subject.set_transition(0.0);
  subject.reset(0.0);
  EXPECT_EQ(subject.load_kg(0.0), 0.0);
  subject.set_load(2.5);
  EXPECT_EQ(subject.load_kg(0.0), 2.5);
  subject.trace(1.0, trace, Arm::kLeft);
  EXPECT_EQ(subject.load_kg(1.5), 2.5);
  EXPECT_EQ(subject.elbow_deg(1.5), 0.0);
  // A trace with a load column overrides it while it plays; a hold returns to it.
  const Trace with_load = columns_trace();
  subject.trace(2.0, with_load, Arm::kLeft);
  EXPECT_EQ(subject.load_kg(2.0), 1.0);
  subject.hold(3.0, 45.0);
  EXPECT_EQ(subject.load_kg(3.0), 2.5);
}

TEST(SubjectSim, TheElbowBlendsBackToStraightLikeTheAngle) {
  SubjectSim subject;
  subject.set_transition(1.0);
  subject.reset(0.0);
  const Trace trace = columns_trace();
  subject.trace(0.0, trace, Arm::kLeft);
  EXPECT_NEAR(subject.elbow_deg(0.5), 0.5 * 20.0, 1e-9);  // smoothstep(0.5) = 0.5 of the way to 20 deg
  subject.hold(3.0, 90.0);
  EXPECT_NEAR(subject.elbow_deg(3.0), 100.0, 1e-9);
  EXPECT_NEAR(subject.elbow_deg(3.5), 50.0, 1e-9);
  EXPECT_EQ(subject.elbow_deg(4.0), 0.0);
}

TEST(SubjectSim, TrunkCommandsHoldOrFollowTheTracesTrunkColumn) {
  const Trace trace = columns_trace();
  SubjectSim trunk;
  trunk.set_transition(0.0);
  trunk.reset(0.0);
  LoopCommand command;
  command.kind = CommandKind::kSimTrace;
  command.trace = &trace;
  apply_trunk_command(command, 1.0, &trunk);
  EXPECT_NEAR(trunk.angle_deg(1.5), 15.0, 1e-9);
  EXPECT_NEAR(trunk.angle_deg(2.5), 45.0, 1e-9);
  command.kind = CommandKind::kSimTrunk;
  command.a = 10.0;
  apply_trunk_command(command, 4.0, &trunk);
  EXPECT_EQ(trunk.angle_deg(4.0), 10.0);
  // A trace without a trunk column leaves the trunk alone.
  Trace arms_only = columns_trace();
  arms_only.trunk_deg.clear();
  command.kind = CommandKind::kSimTrace;
  command.trace = &arms_only;
  apply_trunk_command(command, 5.0, &trunk);
  EXPECT_EQ(trunk.angle_deg(6.0), 10.0);
}

TEST(SubjectSim, ATraceWithoutATrunkColumnMakesATrunkThatFollowedATraceHoldWhereItIs) {
  // The console frees the earlier trace once a later one for both arms is in force:
  // the trunk must not go on reading it.
  const Trace bending = columns_trace();
  SubjectSim trunk;
  trunk.set_transition(0.0);
  trunk.reset(0.0);
  LoopCommand command;
  command.kind = CommandKind::kSimTrace;
  command.trace = &bending;
  apply_trunk_command(command, 1.0, &trunk);
  ASSERT_TRUE(trunk.follows_trace());
  const double at_switch_deg = trunk.angle_deg(2.5);
  Trace arms_only = columns_trace();
  arms_only.trunk_deg.clear();
  command.trace = &arms_only;
  apply_trunk_command(command, 2.5, &trunk);
  EXPECT_FALSE(trunk.follows_trace());
  EXPECT_EQ(trunk.angle_deg(2.5), at_switch_deg);
  EXPECT_EQ(trunk.angle_deg(9.0), at_switch_deg);
}

TEST(SubjectSim, LoadCommandsSetTheLoadOfTheArmsInTheMask) {
  std::array<SubjectSim, kArmCount> subjects{};
  LoopCommand command;
  command.kind = CommandKind::kSimLoad;
  command.arms = ArmMask::only(Arm::kRight);
  command.a = 4.0;
  apply_subject_command(command, 0.0, &subjects);
  EXPECT_EQ(subjects[index(Arm::kLeft)].load_kg(0.0), 0.0);
  EXPECT_EQ(subjects[index(Arm::kRight)].load_kg(0.0), 4.0);
}

TEST(SubjectSim, AccelerationIsTheForwardSecondDifferenceOfTheAngle) {
  constexpr double kH = 0.01;
  constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
  SubjectSim subject;
  subject.set_transition(0.5);
  subject.reset(10.0);
  subject.sine(1.0, 90.0, 30.0, 2.0);
  for (const double t_s : {1.0, 1.2, 1.49, 1.5, 1.73, 2.5, 3.0, 40.25}) {  // in the blend and after
    SCOPED_TRACE("t " + std::to_string(t_s));
    const double expected = (subject.angle_deg(t_s) - 2 * subject.angle_deg(t_s + kH) + subject.angle_deg(t_s + 2 * kH)) /
                            (kH * kH) * kRadPerDeg;
    EXPECT_NEAR(subject.accel_rad_per_s2(t_s, kH), expected, 1e-7 * 5.2);  // the peak is 5.2 rad/s²
  }
  subject.hold(50.0, 45.0);  // in the blend: the generic difference
  const double blend = (subject.angle_deg(50.1) - 2 * subject.angle_deg(50.1 + kH) + subject.angle_deg(50.1 + 2 * kH)) /
                       (kH * kH) * kRadPerDeg;
  EXPECT_EQ(subject.accel_rad_per_s2(50.1, kH), blend);
  EXPECT_NE(blend, 0.0);
  EXPECT_EQ(subject.accel_rad_per_s2(51.0, kH), 0.0);
  EXPECT_EQ(subject.accel_rad_per_s2(51.0, 0.0), 0.0);
}

}  // namespace
}  // namespace exo
