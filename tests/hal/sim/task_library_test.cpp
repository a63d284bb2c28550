#include "src/hal/sim/task_library.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "tests/hal/sim/task_test_util.hpp"

namespace exo {
namespace {

using test::library;
using test::request;

TEST(TaskLibrary, ShippedFileLoadsWithEveryTaskOfTheVocabularyInOrder) {
  const std::vector<std::string> expected = {"A",        "B",        "C",       "D",     "E",    "F",   "rom",
                                             "isometric", "dynamic", "carrying", "bending", "stand", "rest"};
  EXPECT_EQ(library().names(), expected);
}

TEST(TaskLibrary, SameSeedsGiveTheSameTraceByteForByte) {
  for (const std::string& name : library().names()) {
    SCOPED_TRACE(name);
    const Result<Trace> a = library().synthesize(request(name, 30, 5, 9));
    const Result<Trace> b = library().synthesize(request(name, 30, 5, 9));
    ASSERT_TRUE(a.ok()) << a.status().message();
    ASSERT_TRUE(b.ok());
    for (size_t arm = 0; arm < 2; ++arm) {
      EXPECT_EQ(a->theta_deg[arm], b->theta_deg[arm]);
      EXPECT_EQ(a->load_kg[arm], b->load_kg[arm]);
    }
    EXPECT_EQ(a->trunk_deg, b->trunk_deg);
  }
}

TEST(TaskLibrary, AnotherSubjectOrAnotherTrialMovesDifferently) {
  for (const std::string& name : library().names()) {
    SCOPED_TRACE(name);
    const Trace base = library().synthesize(request(name, 20, 5, 9)).value();
    EXPECT_NE(base.theta_deg[0], library().synthesize(request(name, 20, 5, 10)).value().theta_deg[0]) << "subject";
    EXPECT_NE(base.theta_deg[0], library().synthesize(request(name, 20, 6, 9)).value().theta_deg[0]) << "trial";
  }
}

TEST(TaskLibrary, OneSubjectsPostureOffsetIsSharedByAllTheirTrials) {
  // F with the trial's own scatter switched off: what remains is the subject's.
  std::vector<TaskSpec> tasks;
  for (const std::string& name : library().names()) tasks.push_back(*library().find(name));
  TaskSpec& f = tasks[5];
  ASSERT_EQ(f.name, "F");
  f.rep_offset_sd_deg = f.rep_range_sd = f.endpoint_sd_deg = f.sway_sd_deg = 0;
  TaskLibraryConfig config = library().config();
  config.arm_offset_sd_deg = 0;
  const TaskLibrary quiet(config, tasks);
  auto mean_of = [&](uint64_t trial, uint64_t subject) {
    return test::mean(quiet.synthesize(request("F", 30, trial, subject)).value().theta_deg[0]);
  };
  EXPECT_NEAR(mean_of(1, 77), mean_of(2, 77), 0.2) << "two trials of one subject";
  EXPECT_NEAR(mean_of(3, 77), mean_of(4, 77), 0.2);
  EXPECT_GT(std::abs(mean_of(1, 77) - mean_of(1, 78)), 0.2) << "two subjects";
}

TEST(TaskLibrary, TraceHasEveryColumnAtTheProfileRateWithinTheAngleRange) {
  for (const std::string& name : library().names()) {
    SCOPED_TRACE(name);
    const Trace trace = library().synthesize(request(name, 12.5, 1, 2)).value();
    ASSERT_EQ(trace.size(), 1250u);
    EXPECT_DOUBLE_EQ(trace.t_s[1] - trace.t_s[0], 0.01);
    EXPECT_EQ(trace.trunk_deg.size(), trace.size());
    for (size_t arm = 0; arm < 2; ++arm) {
      EXPECT_EQ(trace.theta_deg[arm].size(), trace.size());
      EXPECT_EQ(trace.theta_dot_dps[arm].size(), trace.size());
      EXPECT_EQ(trace.elbow_deg[arm].size(), trace.size());
      EXPECT_EQ(trace.load_kg[arm].size(), trace.size());
      const auto [low, high] = std::minmax_element(trace.theta_deg[arm].begin(), trace.theta_deg[arm].end());
      EXPECT_GE(*low, 0);
      EXPECT_LE(*high, 180);
    }
  }
}

TEST(TaskLibrary, BothArmsMoveAlikeWithSmallIndependentDifferences) {
  for (const char* name : {"A", "D", "dynamic", "carrying"}) {
    SCOPED_TRACE(name);
    const Trace trace = library().synthesize(request(name, 60, 3, 4)).value();
    double max_difference_deg = 0;
    for (size_t i = 0; i < trace.size(); ++i)
      max_difference_deg = std::max(max_difference_deg, std::abs(trace.theta_deg[0][i] - trace.theta_deg[1][i]));
    EXPECT_GT(max_difference_deg, 0.1);
    EXPECT_LT(max_difference_deg, 10.0);
  }
}

TEST(TaskLibrary, VelocityIsTheCentralDifferenceOfTheAngle) {
  const Trace trace = library().synthesize(request("C", 10, 3, 4)).value();
  for (size_t i : {size_t{10}, size_t{500}, size_t{998}})
    EXPECT_NEAR(trace.theta_dot_dps[1][i], (trace.theta_deg[1][i + 1] - trace.theta_deg[1][i - 1]) / 0.02, 1e-9);
}

TEST(TaskLibrary, EachAlternatingTasksAngleRangeFollowsItsTable) {
  // The 2nd and 98th percentiles of each trial lie at the table's lower and upper
  // posture, within three standard deviations of the subject's and the trial's
  // scatter, twice the end-point scatter and twice the sway.
  const TaskLibraryConfig& config = library().config();
  for (const char* name : {"A", "B", "C", "D", "E", "F", "rom", "stand", "rest"}) {
    SCOPED_TRACE(name);
    const TaskSpec& spec = *library().find(name);
    const double half_deg = 0.5 * (spec.high_deg - spec.low_deg);
    const double offset_sd_deg = std::hypot(spec.rep_offset_sd_deg, config.subject_offset_sd_deg, config.arm_offset_sd_deg);
    const double range_sd_deg = half_deg * std::hypot(spec.rep_range_sd, config.subject_range_sd);
    const double tolerance_deg =
        3 * std::hypot(offset_sd_deg, range_sd_deg) + 2 * spec.endpoint_sd_deg + 2 * spec.sway_sd_deg;
    for (uint64_t trial = 0; trial < 5; ++trial) {
      const Trace trace = library().synthesize(request(name, 90, trial, trial + 100)).value();
      const double low = test::percentile(trace.theta_deg[0], 0.02);
      const double high = test::percentile(trace.theta_deg[0], 0.98);
      EXPECT_NEAR(low, std::max(0.0, spec.low_deg), tolerance_deg) << "trial " << trial;
      EXPECT_NEAR(high, spec.high_deg, tolerance_deg) << "trial " << trial;
      EXPECT_GT(high - low, (spec.high_deg - spec.low_deg) * 0.5) << "trial " << trial;
    }
  }
}

/// The shipped library with every pace scatter switched off.
TaskLibrary steady_pace_library() {
  std::vector<TaskSpec> tasks;
  for (const std::string& name : library().names()) {
    tasks.push_back(*library().find(name));
    tasks.back().rep_pace_sd = 0;
  }
  TaskLibraryConfig config = library().config();
  config.subject_pace_sd = 0;
  return TaskLibrary(config, tasks);
}

TEST(TaskLibrary, OverheadPaintingCyclesEveryOneAndAHalfSecondsFortyActionsPerMinute) {
  // At the nominal pace every trial cycles at 1.5 s; the subjects' and trials' own
  // pace scatters about it (Session #1 was self-paced).
  const TaskLibrary steady = steady_pace_library();
  std::vector<double> periods_s;
  for (uint64_t trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE(trial);
    EXPECT_NEAR(test::mean_period_s(steady.synthesize(request("D", 90, trial, trial)).value().theta_deg[0], 0.01, 10.0),
                1.5, 0.05);
    const Trace trace = library().synthesize(request("D", 90, trial, trial)).value();
    periods_s.push_back(test::mean_period_s(trace.theta_deg[0], 0.01, 10.0));
  }
  EXPECT_NEAR(test::mean(periods_s), 1.5, 0.1);
}

TEST(TaskLibrary, SlowBoxHandlingTakesThreeSecondsPerActionTwentyActionsPerMinute) {
  const Trace trace = library().synthesize(request("B", 90, 2, 3)).value();
  EXPECT_NEAR(test::mean_period_s(trace.theta_deg[1], 0.01, 20.0), 6.0, 0.3);  // an action each way
}

TEST(TaskLibrary, DynamicTaskMakesOneTransitionPerBeatAtTwentyBpm) {
  const Trace trace = library().synthesize(request("dynamic", 120, 2, 3)).value();
  const std::vector<double> onsets_s = test::movement_onsets_s(trace.theta_dot_dps[0], 0.01, 30.0);
  ASSERT_GE(onsets_s.size(), 30u);
  std::vector<double> intervals_s;
  for (size_t i = 1; i < onsets_s.size(); ++i) intervals_s.push_back(onsets_s[i] - onsets_s[i - 1]);
  EXPECT_NEAR(test::mean(intervals_s), 3.0, 0.1);
  for (double interval_s : intervals_s) EXPECT_NEAR(interval_s, 3.0, 0.6);
}

TEST(TaskLibrary, IsometricHoldStaysWithinEightySevenToNinetyThreeMostOfTheTime) {
  std::vector<double> inside_fractions, means_deg;
  for (uint64_t trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE(trial);
    const Trace trace = library().synthesize(request("isometric", 120, trial, trial + 50)).value();
    size_t inside = 0;
    for (double angle_deg : trace.theta_deg[0]) inside += angle_deg >= 87 && angle_deg <= 93;
    inside_fractions.push_back(static_cast<double>(inside) / static_cast<double>(trace.size()));
    EXPECT_GT(inside_fractions.back(), 0.7);
    // not a constant: the hold drifts and is corrected
    EXPECT_GT(test::stddev(trace.theta_deg[0]), 0.5);
    means_deg.push_back(test::mean(trace.theta_deg[0]));
  }
  EXPECT_GT(test::mean(inside_fractions), 0.85);
  // The arms sag under the load: the paper measured 88.73 ± 2.4 deg (Flexos, Sec. IV-A).
  EXPECT_NEAR(test::mean(means_deg), 88.73, 1.0);
}

TEST(TaskLibrary, LoadIsHalfTheBoxPerArmOnlyWhileHeld) {
  const struct {
    const char* name;
    double box_kg;
    double min_held_fraction, max_held_fraction;
  } cases[] = {
      {"A", 1, 0.4, 0.8}, {"B", 1, 0.3, 0.7},       {"isometric", 3, 1, 1}, {"dynamic", 3, 0.25, 0.45},
      {"carrying", 3, 0.5, 0.85}, {"D", 0, 0, 0}, {"stand", 0, 0, 0},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const Trace trace = library().synthesize(request(c.name, 120, 1, 1)).value();
    size_t held = 0;
    for (size_t i = 0; i < trace.size(); ++i) {
      const double load_kg = trace.load_kg[0][i];
      EXPECT_TRUE(load_kg == 0 || load_kg == c.box_kg / 2) << load_kg;
      EXPECT_EQ(load_kg, trace.load_kg[1][i]);
      held += load_kg > 0;
    }
    const double fraction = static_cast<double>(held) / static_cast<double>(trace.size());
    EXPECT_GE(fraction, c.min_held_fraction);
    EXPECT_LE(fraction, c.max_held_fraction);
  }
}

TEST(TaskLibrary, LoadArgumentReplacesTheDefaultBox) {
  const Trace trace = library().synthesize(request("isometric", 10, 1, 1, 5.0)).value();
  EXPECT_EQ(trace.load_kg[0].front(), 2.5);
  EXPECT_EQ(trace.load_kg[1].back(), 2.5);
}

TEST(TaskLibrary, DynamicTaskHoldsTheBoxFromTheMiddleShelfToTheTopAndBack) {
  const Trace trace = library().synthesize(request("dynamic", 36, 0, 0)).value();
  // The box is picked up and put down twice per 18 s cycle (6 transitions of 3 s).
  int pickups = 0;
  for (size_t i = 1; i < trace.size(); ++i) pickups += trace.load_kg[0][i] > 0 && trace.load_kg[0][i - 1] == 0;
  EXPECT_EQ(pickups, 4);
  // While held the arms are between the middle and the top shelf postures.
  const double middle_deg = shelf_shoulder_deg(library().config(), {75, 1.8}, test::arm_model(), 1.20);
  const double top_deg = shelf_shoulder_deg(library().config(), {75, 1.8}, test::arm_model(), 1.59);
  for (size_t i = 0; i < trace.size(); ++i) {
    if (trace.load_kg[0][i] == 0) continue;
    EXPECT_GT(trace.theta_deg[0][i], middle_deg - 12);
    EXPECT_LT(trace.theta_deg[0][i], top_deg + 12);
  }
}

TEST(TaskLibrary, CarryingHoldsTheBoxAtNinetyDegreesWithAStepOscillationAtEightyBpm) {
  const Trace trace = library().synthesize(request("carrying", 140, 0, 0)).value();
  int pickups = 0;
  for (size_t i = 1; i < trace.size(); ++i) pickups += trace.load_kg[0][i] > 0 && trace.load_kg[0][i - 1] == 0;
  EXPECT_EQ(pickups, 8) << "table -> shelf and back, for each of four shelves";
  // Carrying: held near 90 deg most of the held time.
  size_t held = 0, near_ninety = 0;
  for (size_t i = 0; i < trace.size(); ++i) {
    if (trace.load_kg[0][i] == 0) continue;
    ++held;
    near_ninety += std::abs(trace.theta_deg[0][i] - 90) < 8;
  }
  EXPECT_GT(static_cast<double>(near_ninety) / static_cast<double>(held), 0.6);
}

TEST(TaskLibrary, CarryingReleasesOnTheMiddleTopMiddleAndLowerShelfInTurn) {
  const Trace trace = library().synthesize(request("carrying", 140, 0, 0)).value();
  // The posture at each release (held -> free) alternates shelf and table.
  std::vector<double> release_deg;
  for (size_t i = 1; i < trace.size(); ++i)
    if (trace.load_kg[0][i] == 0 && trace.load_kg[0][i - 1] > 0) release_deg.push_back(trace.theta_deg[0][i]);
  ASSERT_EQ(release_deg.size(), 8u);
  const TaskLibraryConfig& config = library().config();
  const double middle = shelf_shoulder_deg(config, {75, 1.8}, test::arm_model(), config.shelf_middle_m);
  const double top = shelf_shoulder_deg(config, {75, 1.8}, test::arm_model(), config.shelf_top_m);
  const double lower = shelf_shoulder_deg(config, {75, 1.8}, test::arm_model(), config.shelf_lower_m);
  const double table = shelf_shoulder_deg(config, {75, 1.8}, test::arm_model(), config.start_table_m);
  const double expected[] = {middle, table, top, table, middle, table, lower, table};
  for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(release_deg[i], expected[i], 12) << "release " << i;
}

TEST(TaskLibrary, ShelfPosturesFollowTheSubjectsStature) {
  const TaskLibraryConfig& config = library().config();
  const double tall = shelf_shoulder_deg(config, {90, 1.95}, test::arm_model(), config.shelf_middle_m);
  const double short_ = shelf_shoulder_deg(config, {60, 1.60}, test::arm_model(), config.shelf_middle_m);
  EXPECT_LT(tall, short_);
  // 1.80 m: shoulder 1.472 m, reach 0.658 m; the middle shelf (1.20 m) is 65.6 deg.
  EXPECT_NEAR(shelf_shoulder_deg(config, {75, 1.8}, test::arm_model(), 1.20), 65.6, 0.2);
  EXPECT_EQ(shelf_shoulder_deg(config, {75, 1.8}, test::arm_model(), 0.0), 0.0) << "below reach";
}

TEST(TaskLibrary, BendingInclinesTheTrunkTowardsTheFloorWithTheArmsHanging) {
  const Trace trace = library().synthesize(request("bending", 33, 0, 0)).value();
  const auto [low, high] = std::minmax_element(trace.trunk_deg.begin(), trace.trunk_deg.end());
  EXPECT_GT(*high, 65);
  EXPECT_LT(*high, 95);
  EXPECT_LT(std::abs(trace.trunk_deg.front()), 5) << "starts upright";
  EXPECT_LT(*low, 5);
  // Arms hanging: relative to the trunk they are flexed by about the inclination.
  for (size_t i = 0; i < trace.size(); i += 50)
    EXPECT_NEAR(trace.theta_deg[0][i] - trace.trunk_deg[i], 4, 8) << "t " << trace.t_s[i];
}

TEST(TaskLibrary, OnlyBendingBendsTheTrunk) {
  for (const std::string& name : library().names()) {
    if (name == "bending") continue;
    SCOPED_TRACE(name);
    const Trace trace = library().synthesize(request(name, 10, 0, 0)).value();
    EXPECT_EQ(*std::max_element(trace.trunk_deg.begin(), trace.trunk_deg.end()), 0.0);
  }
}

TEST(TaskLibrary, ScrewingKeepsTheElbowAtNinetyDegrees) {
  const Trace trace = library().synthesize(request("F", 10, 0, 0)).value();
  EXPECT_EQ(trace.elbow_deg[0].front(), 90);
  EXPECT_EQ(trace.elbow_deg[1].back(), 90);
}

TEST(TaskLibrary, RefusesAnUnknownTaskABadDurationABadLoadAndBadAnthropometry) {
  const struct {
    TaskRequest request;
    const char* message;
  } cases[] = {
      {request("G", 10, 0, 0), "unknown task 'G'"},
      {request("a", 10, 0, 0), "unknown task 'a'"},
      {request("A", 0, 0, 0), "task A: duration 0 s is outside (0, 1200] s"},
      {request("A", -3, 0, 0), "task A: duration -3 s is outside (0, 1200] s"},
      {request("A", NAN, 0, 0), "task A: duration"},
      {request("A", 1201, 0, 0), "task A: duration 1201 s is outside (0, 1200] s"},
      {request("A", 10, 0, 0, 11), "task A: load 11 kg is outside [0, 10] kg"},
      {request("A", 10, 0, 0, INFINITY), "task A: load"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.message);
    const Result<Trace> trace = library().synthesize(c.request);
    ASSERT_FALSE(trace.ok());
    EXPECT_EQ(trace.status().message().rfind(c.message, 0), 0u) << trace.status().message();
  }
  TaskRequest no_height = request("dynamic", 10, 0, 0);
  no_height.anthropometry.height_m = 0;
  EXPECT_EQ(library().synthesize(no_height).status().message(), "task dynamic: height_m must be positive");
}

}  // namespace
}  // namespace exo
