#include "src/offline/trial_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace exo {
namespace {

TrialLabel label(int index, const char* condition, const char* task, const char* subject = "S01") {
  TrialLabel l;
  l.index = index;
  l.count = 4;
  l.subject = subject;
  l.condition = condition;
  l.task = task;
  return l;
}

ArmSampleValues hpulse(double level, double tau_Nm, double effort_Nm) {
  ArmSampleValues v;
  v.level = level;
  v.tau_exo_Nm = tau_Nm;
  v.effort_Nm = effort_Nm;
  return v;
}

TEST(TrialCollector, EffortRmsSplitsFlexorAndExtensorOverAllSamplesOfTheTrial) {
  TrialCollector c;
  ASSERT_TRUE(c.start(label(1, "NO EXO", "B")).ok());
  const double efforts[] = {4, 4, 4, -2, NAN};  // the NaN one (hardware) is not counted
  double t = 0;
  for (double e : efforts) c.sample(Arm::kLeft, hpulse(0, 0, e), t += 0.01);
  ASSERT_TRUE(c.end(label(1, "NO EXO", "B")).ok());
  ASSERT_EQ(c.results().size(), 2u);
  const TrialArmStats& left = c.results()[0];
  EXPECT_EQ(left.arm, Arm::kLeft);
  EXPECT_EQ(left.samples, 5u);
  EXPECT_DOUBLE_EQ(*left.flexor_rms_Nm, std::sqrt(48.0 / 4));
  EXPECT_DOUBLE_EQ(*left.extensor_rms_Nm, 1.0);
  EXPECT_DOUBLE_EQ(*left.assist_pct, 0.0);
  EXPECT_FALSE(c.results()[1].flexor_rms_Nm.has_value());  // no right-arm samples
}

TEST(TrialCollector, LevelIsTheMedianOfTheWindowsElseOfTheSampleLevels) {
  TrialCollector c;
  ASSERT_TRUE(c.start(label(1, "X", "D")).ok());
  for (double level : {1.0, 6.0, 2.0}) c.window(Arm::kLeft, level);
  for (double level : {5.0, 5.0, -1.0, 3.0}) {
    c.sample(Arm::kLeft, hpulse(level, 0, 0), 0);
    c.sample(Arm::kRight, hpulse(level, 0, 0), 0);
  }
  ASSERT_TRUE(c.end(label(1, "X", "D")).ok());
  EXPECT_EQ(c.results()[0].level_source, LevelSource::kWindow);
  EXPECT_EQ(*c.results()[0].level_median, 2.0);
  EXPECT_EQ(c.results()[0].windows, 3u);
  EXPECT_EQ(c.results()[1].level_source, LevelSource::kSample);
  EXPECT_EQ(*c.results()[1].level_median, 5.0);  // −1 (unknown) left out
}

TEST(TrialCollector, AssistanceIsTheExoskeletonsShareOfTheRequiredTorque) {
  TrialCollector c;
  ASSERT_TRUE(c.start(label(1, "EXO-Fixed", "F")).ok());
  for (double e : {2.0, 2.0, 2.0, -2.0}) c.sample(Arm::kLeft, hpulse(4, 2, e), 0);
  for (int i = 0; i < 4; ++i) c.sample(Arm::kRight, hpulse(0, 0.01, 0.01), 0);  // arms down
  ASSERT_TRUE(c.end(label(1, "EXO-Fixed", "F")).ok());
  EXPECT_DOUBLE_EQ(*c.results()[0].assist_pct, 100.0 * 8 / 12);
  EXPECT_FALSE(c.results()[1].assist_pct.has_value());  // required 0.02 N·m < 0.1
}

TEST(TrialCollector, WhileNotWornTheExoskeletonsTorqueCountsAsZeroInTheAssistanceShare) {
  TrialCollector c;
  c.worn(false);  // `sim worn off`: the device still reports its spring torque
  ASSERT_TRUE(c.start(label(1, "NO EXO", "F")).ok());
  for (int i = 0; i < 4; ++i) c.sample(Arm::kLeft, hpulse(4, 2, 6), 0);
  ASSERT_TRUE(c.end(label(1, "NO EXO", "F")).ok());
  c.worn(true);
  ASSERT_TRUE(c.start(label(2, "EXO-Fixed", "F")).ok());
  for (double e : {2.0, 2.0, 2.0, -2.0}) c.sample(Arm::kLeft, hpulse(4, 2, e), 0);
  ASSERT_TRUE(c.end(label(2, "EXO-Fixed", "F")).ok());
  ASSERT_TRUE(c.start(label(3, "EXO-Fixed", "F")).ok());
  for (int i = 0; i < 2; ++i) c.sample(Arm::kLeft, hpulse(4, 2, 2), 0);  // worn: 2 of 4 N·m
  c.worn(false);
  for (int i = 0; i < 2; ++i) c.sample(Arm::kLeft, hpulse(4, 2, 4), 0);  // taken off: 0 of 4 N·m
  ASSERT_TRUE(c.end(label(3, "EXO-Fixed", "F")).ok());
  ASSERT_EQ(c.results().size(), 6u);
  const struct {
    const char* name;
    size_t row;
    double assist_pct;
  } cases[] = {
      {"not worn", 0, 0.0},
      {"worn again", 2, 100.0 * 8 / 12},
      {"taken off halfway", 4, 100.0 * 4 / 16},
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(k.name);
    const TrialArmStats& left = c.results()[k.row];
    ASSERT_EQ(left.arm, Arm::kLeft);
    ASSERT_TRUE(left.assist_pct.has_value());
    EXPECT_DOUBLE_EQ(*left.assist_pct, k.assist_pct);
  }
  EXPECT_DOUBLE_EQ(*c.results()[0].flexor_rms_Nm, 6.0);  // the effort itself is what was recorded
}

TEST(TrialCollector, FlexosTrialGetsTheTrackingDelayOfItsJointTorque) {
  TrialCollector c;
  ASSERT_TRUE(c.start(label(1, "EXO", "dynamic")).ok());
  const double lag_s = 0.045, dt_s = 0.001;  // 1 kHz, decimated to 200 Hz
  for (int i = 0; i < 8000; ++i) {
    const double t = i * dt_s;
    ArmSampleValues v;
    v.tau_des_Nm = 3 * std::sin(2 * std::numbers::pi * 0.4 * t);
    v.tau_exo_Nm = 3 * std::sin(2 * std::numbers::pi * 0.4 * (t - lag_s));
    v.effort_Nm = 1;
    c.sample(Arm::kRight, v, t);
  }
  ASSERT_TRUE(c.end(label(1, "EXO", "dynamic")).ok());
  ASSERT_TRUE(c.results()[1].delay_ms.has_value());
  EXPECT_NEAR(*c.results()[1].delay_ms, 45.0, 0.5);
  EXPECT_FALSE(c.results()[0].delay_ms.has_value());
}

TEST(TrialCollector, RefusesNestedAndUnmatchedTrials) {
  TrialCollector c;
  EXPECT_EQ(c.end(label(2, "X", "A")).message(), "trial_end of trial 2 without its trial_start");
  ASSERT_TRUE(c.start(label(1, "X", "A")).ok());
  EXPECT_EQ(c.start(label(2, "X", "A")).message(), "trial_start of trial 2 while trial 1 is open");
  EXPECT_EQ(c.end(label(3, "X", "A")).message(), "trial_end of trial 3 while trial 1 is open");
}

TEST(TrialCollector, AbandonedAndUnfinishedTrialsAreLeftOutAndCounted) {
  TrialCollector c;
  ASSERT_TRUE(c.start(label(1, "X", "A")).ok());
  c.sample(Arm::kLeft, hpulse(0, 0, 1), 0);
  c.abandon();
  c.sample(Arm::kLeft, hpulse(0, 0, 1), 0);  // outside a trial: ignored
  ASSERT_TRUE(c.start(label(2, "X", "A")).ok());
  ASSERT_TRUE(c.end(label(2, "X", "A")).ok());
  ASSERT_TRUE(c.start(label(3, "X", "A")).ok());
  c.finish();
  EXPECT_EQ(c.trials(), 1u);
  EXPECT_EQ(c.incomplete(), 2u);
  EXPECT_EQ(c.results()[0].trial.index, 2);
  EXPECT_EQ(c.results()[0].samples, 0u);
}

TEST(NoExoCondition, AcceptsThePapersNamesForTheConditionWithoutTheExoskeleton) {
  struct Case {
    const char* name;
    bool no_exo;
  };
  const Case cases[] = {{"NO EXO", true},    {"w.o. Exo", true},   {"no-exo", true},
                        {"NoExo", true},     {"wo exo", true},     {" NO EXO ", true},
                        {"EXO-Fixed", false}, {"EXO-Adaptive", false}, {"no exo 2", false},
                        {"", false}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(is_no_exo_condition(c.name), c.no_exo);
  }
}

TEST(PairWithBaseline, ChangeIsAgainstTheBaselineOfTheSameSubjectTaskAndArm) {
  const auto trial = [](const char* subject, const char* condition, const char* task, Arm arm,
                        double flexor, double extensor) {
    TrialArmStats s;
    s.trial = label(1, condition, task, subject);
    s.arm = arm;
    s.flexor_rms_Nm = flexor;
    s.extensor_rms_Nm = extensor;
    return s;
  };
  std::vector<TrialArmStats> trials = {
      trial("S01", "NO EXO", "B", Arm::kLeft, 4, 1),     trial("S01", "NO EXO", "B", Arm::kLeft, 2, 1),
      trial("S01", "EXO", "B", Arm::kLeft, 1.5, 1.5),    trial("S01", "EXO", "B", Arm::kRight, 1, 1),
      trial("S02", "EXO", "B", Arm::kLeft, 1, 1),        trial("S02", "NO EXO", "B", Arm::kLeft, 2, 0.001),
  };
  EXPECT_EQ(find_baseline(trials, ""), "NO EXO");
  EXPECT_EQ(find_baseline(trials, "EXO"), "EXO");
  EXPECT_FALSE(find_baseline(trials, "other").has_value());
  pair_with_baseline(&trials, "NO EXO");
  EXPECT_TRUE(trials[0].baseline);
  EXPECT_FALSE(trials[0].flexor_change_pct.has_value());
  EXPECT_DOUBLE_EQ(*trials[2].flexor_change_pct, -50.0);  // against the mean 3
  EXPECT_DOUBLE_EQ(*trials[2].extensor_change_pct, 50.0);
  EXPECT_FALSE(trials[3].flexor_change_pct.has_value());  // no right-arm baseline
  EXPECT_DOUBLE_EQ(*trials[4].flexor_change_pct, -50.0);  // baseline later in the file
  EXPECT_FALSE(trials[4].extensor_change_pct.has_value());  // baseline RMS below 0.01 N·m
}

}  // namespace
}  // namespace exo
