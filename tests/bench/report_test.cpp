#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "scripts/bench/results.hpp"

namespace exo::bench {
namespace {

using ::testing::HasSubstr;
using json = nlohmann::json;

Quantity measured(const std::string& unit, std::initializer_list<double> values) {
  Quantity quantity;
  quantity.unit = unit;
  for (double value : values) quantity.series.add(value);
  return quantity;
}

Quantity aborted(const std::string& unit, const std::string& why) {
  Quantity quantity;
  quantity.unit = unit;
  quantity.error = why;
  return quantity;
}

json json_of(const Results& results) {
  std::ostringstream out;
  print_json(results, out);
  return json::parse(out.str());
}

TEST(PrintJson, HasEveryKeyTheIssueAsksForEvenWhenNothingWasMeasured) {
  const json j = json_of(Results{});
  for (const char* key : {"machine", "date", "loop_vs_cyclictest", "telemetry_isolation", "loop_allocations",
                          "loop_minor_faults", "fast_vs_kernel", "fast_telemetry_vs_off", "encoder_vs_nlohmann",
                          "command_latency_ticks", "replay_hour_s"}) {
    SCOPED_TRACE(key);
    EXPECT_TRUE(j.contains(key));
  }
  for (const char* key : {"p50_ratio", "p99_ratio", "p999_ratio", "overrun_ratio"})
    EXPECT_TRUE(j["loop_vs_cyclictest"].contains(key)) << key;
  for (const char* key : {"p99_ratio", "drops_keeping_up", "drops_stalled"})
    EXPECT_TRUE(j["telemetry_isolation"].contains(key)) << key;
  for (const char* key : {"hpulse", "flexos"}) EXPECT_TRUE(j["fast_vs_kernel"].contains(key)) << key;
  for (const char* key : {"p50", "p999", "max"}) EXPECT_TRUE(j["command_latency_ticks"].contains(key)) << key;
  // Nothing measured: no figure is made up.
  EXPECT_TRUE(j["loop_vs_cyclictest"]["p50_ratio"].is_null());
  EXPECT_TRUE(j["loop_allocations"].is_null());
  EXPECT_TRUE(j["replay_hour_s"].is_null());
}

TEST(PrintJson, GivesTheMedianOfARatioAndJudgesItsGoalOnTheMedian) {
  Results results;
  results.q["loop_vs_cyclictest.p50_ratio"] = measured("1", {1.3, 1.05, 0.9});
  results.q["loop_vs_cyclictest.p99_ratio"] = measured("1", {1.2, 1.15, 1.3});
  const json j = json_of(results);
  EXPECT_DOUBLE_EQ(j["loop_vs_cyclictest"]["p50_ratio"].get<double>(), 1.05);
  EXPECT_EQ(j["goals"]["loop_vs_cyclictest.p50_ratio"]["met"], true);
  EXPECT_DOUBLE_EQ(j["loop_vs_cyclictest"]["p99_ratio"].get<double>(), 1.2);
  EXPECT_EQ(j["goals"]["loop_vs_cyclictest.p99_ratio"]["met"], false);
}

TEST(PrintJson, JudgesCountsThatMustBeZeroOnTheirWorstRepetition) {
  Results results;
  results.q["loop_allocations"] = measured("allocations", {0, 0, 3, 0, 0});
  results.q["loop_minor_faults"] = measured("faults", {0, 0, 0});
  const json j = json_of(results);
  EXPECT_EQ(j["loop_allocations"].get<double>(), 3);
  EXPECT_EQ(j["goals"]["loop_allocations"]["value"].get<double>(), 3);
  EXPECT_EQ(j["goals"]["loop_allocations"]["met"], false);
  EXPECT_EQ(j["goals"]["loop_minor_faults"]["met"], true);
}

TEST(PrintJson, LeavesAnAbortedFigureNullWithItsReason) {
  Results results;
  results.q["telemetry_isolation.p99_ratio"] = aborted("1", "SCHED_FIFO refused");
  results.q["loop_vs_cyclictest.p99_ratio"] = Quantity{"1", {}, ""};  // no value and no reason
  const json j = json_of(results);
  EXPECT_TRUE(j["telemetry_isolation"]["p99_ratio"].is_null());
  EXPECT_TRUE(j["goals"]["telemetry_isolation.p99_ratio"]["met"].is_null());
  EXPECT_TRUE(j["raw"]["telemetry_isolation.p99_ratio"]["median"].is_null());
  EXPECT_EQ(j["raw"]["telemetry_isolation.p99_ratio"]["error"], "SCHED_FIFO refused");
  EXPECT_EQ(j["raw"]["loop_vs_cyclictest.p99_ratio"]["error"], "not measured");
}

TEST(PrintJson, KeepsEveryRepetitionsValueInTheRawFigures) {
  Results results;
  results.q["rt.loop_p99_us"] = measured("us", {52, 48, 61});
  const json j = json_of(results);
  const json& raw = j["raw"]["rt.loop_p99_us"];
  EXPECT_EQ(raw["unit"], "us");
  EXPECT_EQ(raw["values"], json::array({52, 48, 61}));
  EXPECT_DOUBLE_EQ(raw["median"].get<double>(), 52);
  EXPECT_DOUBLE_EQ(raw["min"].get<double>(), 48);
  EXPECT_DOUBLE_EQ(raw["max"].get<double>(), 61);
}

TEST(PrintTable, ShowsAnAbortedFigureAsAbortedAndItsReasonInTheNotes) {
  Results results;
  results.q["rt.cyclictest_p50_us"] = aborted("us", "cyclictest: cannot start: No such file or directory");
  results.q["rt.loop_p50_us"] = measured("us", {40, 44, 42});
  std::ostringstream out;
  print_table(results, out);
  EXPECT_THAT(out.str(), HasSubstr("cyclictest aborted"));
  EXPECT_THAT(out.str(), HasSubstr("42.0 [40.0..44.0] us"));
  EXPECT_THAT(out.str(),
              HasSubstr("- rt.cyclictest_p50_us aborted: cyclictest: cannot start: No such file or directory"));
}

}  // namespace
}  // namespace exo::bench
