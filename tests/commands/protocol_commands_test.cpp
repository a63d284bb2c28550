// The protocol commands' pure parts: trial arguments, the subject's drawn build, and
// the progress display's numbers and lines.
#include "commands/protocol_commands.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "commands/progress.hpp"

namespace exo {
namespace {

ProfileParam param(double value, double min, double max, const char* unit) {
  ProfileParam p;
  p.value = value;
  p.min = min;
  p.max = max;
  p.unit = unit;
  p.doc = "test";
  return p;
}

/// A profile with the subject's build and (optionally) the population it is drawn from.
Profile population_profile(bool with_means) {
  Profile profile;
  profile.device = "hpulse";
  profile.params["subject.height_m"] = param(1.8, 1.2, 2.3, "m");
  profile.params["subject.mass_kg"] = param(75, 30, 200, "kg");
  if (with_means) {
    profile.params["subject.height_mean_m"] = param(1.834, 1.2, 2.3, "m");
    profile.params["subject.height_sd_m"] = param(0.031, 0, 0.5, "m");
    profile.params["subject.bmi_mean_kg_m2"] = param(23.14, 10, 50, "kg/m^2");
    profile.params["subject.bmi_sd_kg_m2"] = param(1.82, 0, 10, "kg/m^2");
  }
  return profile;
}

TEST(ProtocolCommands, TrialArgumentsAreParsedStrictly) {
  Result<TrialArgs> trial = parse_trial_args({"D", "--seconds", "120", "--load-kg", "3"});
  ASSERT_TRUE(trial.ok()) << trial.status().message();
  EXPECT_EQ(trial->task, "D");
  EXPECT_DOUBLE_EQ(trial->seconds, 120);
  EXPECT_DOUBLE_EQ(trial->load_kg, 3);
  EXPECT_DOUBLE_EQ(parse_trial_args({"F", "--seconds", "2"})->load_kg, -1) << "the task's default load";
  struct Bad {
    std::vector<std::string_view> args;
    const char* error;
  };
  const Bad bad[] = {
      {{"D"}, "trial: --seconds S is required"},
      {{"D", "--seconds", "0"}, "trial: --seconds: the duration must be positive"},
      {{"D", "--seconds", "nan"}, "trial: --seconds: 'nan' is not a number"},
      {{"D", "--seconds", "10", "--load-kg", "-1"}, "trial: --load-kg: -1 is outside [0, 100] kg"},
      {{"a-task-name-longer-than-23", "--seconds", "1"}, "trial: the task 'a-task-name-longer-than-23' is longer"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.error);
    Result<TrialArgs> parsed = parse_trial_args(b.args);
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(parsed.status().message().rfind(b.error, 0), 0u) << parsed.status().message();
  }
}

TEST(ProtocolCommands, ASubjectsBuildIsDrawnFromTheSeedAndTheIdAroundThePopulation) {
  const Profile profile = population_profile(true);
  const SubjectBuild s01 = draw_subject_build(profile, 1, "S01");
  EXPECT_DOUBLE_EQ(draw_subject_build(profile, 1, "S01").height_m, s01.height_m) << "reproducible";
  EXPECT_DOUBLE_EQ(draw_subject_build(profile, 1, "S01").mass_kg, s01.mass_kg);
  EXPECT_NE(draw_subject_build(profile, 1, "S02").height_m, s01.height_m);
  EXPECT_NE(draw_subject_build(profile, 2, "S01").height_m, s01.height_m);
  double height_sum = 0;
  const int subjects = 200;
  for (int i = 0; i < subjects; ++i) {
    const SubjectBuild build = draw_subject_build(profile, 7, "S" + std::to_string(i));
    EXPECT_LE(std::fabs(build.height_m - 1.834), 3 * 0.031 + 1e-12);
    const double bmi = build.mass_kg / (build.height_m * build.height_m);
    EXPECT_LE(std::fabs(bmi - 23.14), 3 * 1.82 + 1e-9);
    height_sum += build.height_m;
  }
  EXPECT_NEAR(height_sum / subjects, 1.834, 0.01);
}

TEST(ProtocolCommands, WithoutThePopulationKeysNothingIsDrawn) {
  const SubjectBuild build = draw_subject_build(population_profile(false), 1, "S01");
  EXPECT_LT(build.height_m, 0);
  EXPECT_LT(build.mass_kg, 0);
}

TEST(Progress, NumbersOfTheDisplay) {
  EXPECT_EQ(clock_text(0), "00:00:00");
  EXPECT_EQ(clock_text(3 * 3600 + 10 * 60 + 5.4), "03:10:05");
  EXPECT_EQ(clock_text(-4), "00:00:00");
  EXPECT_EQ(median_level({}), -1);
  EXPECT_EQ(median_level({4, 0, 6}), 4);
  EXPECT_EQ(median_level({1, 1, 5, 5}), 5);
  std::array<LoopStatus::EffortTotals, kArmCount> before{}, after{};
  before[0] = {10, 0, 100};
  after[0] = {10 + 4.0 * 50, 7, 150};  // 50 samples of 2 N·m
  after[1] = before[1];
  const std::array<double, kArmCount> rms = flexor_rms_Nm(before, after);
  EXPECT_DOUBLE_EQ(rms[0], 2.0);
  EXPECT_TRUE(std::isnan(rms[1])) << "no samples";
}

TEST(Progress, ATrialsSummaryLineNamesItAndItsNumbers) {
  TrialSummary summary;
  std::strcpy(summary.trial.subject.data(), "S01");
  std::strcpy(summary.trial.condition.data(), "EXO-Fixed");
  std::strcpy(summary.trial.task.data(), "D");
  summary.trial.index = 3;
  summary.trial.count = 36;
  summary.trial.seconds = 120;
  summary.flexor_rms_Nm = {1.234, 0.5};
  summary.level_median = {4, -1};
  EXPECT_EQ(trial_summary_line(summary),
            "trial 3/36 subject S01 condition EXO-Fixed task D 120 s: effort RMS flexor L/R 1.23/0.50 N\u00b7m, "
            "level median L/R 4/-");
  summary.trial.load_kg = 3;
  summary.trial.condition = {};
  EXPECT_NE(trial_summary_line(summary).find("condition - task D 120 s load 3 kg:"), std::string::npos);
}

}  // namespace
}  // namespace exo
