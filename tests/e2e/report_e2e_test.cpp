// `exoctl report FILE` on recordings with trials: a hand-written shortened Session #2
// and, when the console has the trial commands, a real run.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/e2e/exoctl_runner.hpp"
#include "tests/offline/recording_fixture.hpp"

namespace exo::testing {
namespace {

using exo::test::FixtureTrial;
using exo::test::hpulse_sample;
using exo::test::trial_event;
using exo::test::window_record;

/// Two subjects, NO EXO and EXO-Adaptive, tasks D and F; the exoskeleton halves the
/// flexor effort.
std::string session2_fixture() {
  std::string text = R"({"type":"header","v":1,"program":"exoctl","device":"hpulse"})" "\n";
  double t = 0;
  int index = 0;
  for (const char* subject : {"S01", "S02"}) {
    for (const char* condition : {"NO EXO", "EXO-Adaptive"}) {
      for (const char* task : {"F", "D"}) {
        const bool exo = std::string(condition) != "NO EXO";
        FixtureTrial trial{++index, 8, subject, condition, task, 0};
        text += trial_event("trial_start", trial, t);
        const int level = std::string(task) == "F" ? 6 : 1;
        for (int i = 0; i < 600; ++i) {
          text += hpulse_sample(t += 0.01, exo ? level : 0, exo ? 3 : 0, exo ? 2 : 4);
        }
        text += window_record("left", t, level);
        text += window_record("right", t, level);
        text += trial_event("trial_end", trial, t);
      }
    }
  }
  return text;
}

/// Lines of `text` from the one starting with `title` to the next blank line.
std::vector<std::string> section(const std::string& text, const std::string& title) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  bool inside = false;
  for (std::string line; std::getline(stream, line);) {
    if (!inside && line.rfind(title, 0) == 0) inside = true;
    if (inside && line.empty()) break;
    if (inside) lines.push_back(line);
  }
  return lines;
}

TEST(ReportE2e, FixtureSessionGivesLevelEffortAndAssistanceTables) {
  ScratchDir dir;
  write_file(dir / "session2.ndjson", session2_fixture());
  const RunResult run = run_exoctl(dir, {"report", "session2.ndjson"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.err, "");
  // Title, header and one row per task and arm (levels), per condition, task and arm.
  const auto levels = section(run.out, "level per task");
  ASSERT_EQ(levels.size(), 2u + 4u) << run.out;
  EXPECT_EQ(levels[2], "D     left        4    1.00  1.00  1.00  0.00");
  const auto effort = section(run.out, "effort per condition");
  ASSERT_EQ(effort.size(), 4u + 8u) << run.out;
  EXPECT_NE(effort[0].find("not EMG"), std::string::npos);
  EXPECT_EQ(effort[4].rfind("NO EXO ", 0), 0u);
  EXPECT_NE(effort[8].find("-50.00"), std::string::npos) << effort[8];
  const auto assistance = section(run.out, "assistance per condition");
  ASSERT_EQ(assistance.size(), 4u + 8u) << run.out;
  EXPECT_NE(assistance[8].find("60.00"), std::string::npos) << assistance[8];  // 3/(3+2)

  const RunResult json = run_exoctl(dir, {"report", "session2.ndjson", "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json doc = nlohmann::json::parse(json.out);
  EXPECT_EQ(doc["type"], "report");
  EXPECT_EQ(doc["trials"].size(), 16u);
  EXPECT_EQ(doc["effort"].size(), 8u);
  EXPECT_EQ(doc["baseline"], "NO EXO");
}

TEST(ReportE2e, MalformedTrialEventExitsDataErrWithFileLine) {
  ScratchDir dir;
  const std::string good = session2_fixture();
  const long bad_line = std::count(good.begin(), good.end(), '\n') + 1;
  write_file(dir / "bad.ndjson",
             good + R"({"type":"event","t":1,"event":"trial_start","trial":"x"})" "\n");
  const RunResult run = run_exoctl(dir, {"report", "bad.ndjson"});
  EXPECT_EQ(run.exit_code, 65);
  EXPECT_EQ(run.out, "");
  EXPECT_EQ(run.err, "bad.ndjson:" + std::to_string(bad_line) +
                         ": trial_start 'trial' is not a number\n");
}

TEST(ReportE2e, RealRunWithTrialsGivesEffortChangeAgainstNoExo) {
  ScratchDir dir;
  const std::string commands =
      "subject S01; condition NO-EXO; telemetry start --to file:rec.ndjson; "
      "trial F --seconds 12; condition EXO-Fixed; enable; mode fixed; level 4; trial F --seconds 12; "
      "wait 1; telemetry stop";
  const RunResult session = run_exoctl(
      dir, {"--fast", "--profile", std::string(EXO_SOURCE_DIR) + "/profiles/hpulse.json", "-c", commands});
  ASSERT_EQ(session.exit_code, 0) << session.err;
  const RunResult run = run_exoctl(dir, {"report", "rec.ndjson", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json doc = nlohmann::json::parse(run.out);
  EXPECT_EQ(doc["baseline"], "NO-EXO");
  ASSERT_EQ(doc["trials"].size(), 4u) << run.out;
  ASSERT_EQ(doc["effort"].size(), 4u) << run.out;
  for (const auto& row : doc["effort"]) {
    SCOPED_TRACE(row.dump());
    EXPECT_EQ(row["task"], "F");
    EXPECT_GT(row["flexor_rms_Nm"].get<double>(), 0);
    if (row["condition"] == "EXO-Fixed") {
      EXPECT_EQ(row["paired"], 1);
      EXPECT_TRUE(row["flexor_change_pct"].is_number());
    }
  }
  EXPECT_EQ(doc["levels"].size(), 2u);
  EXPECT_EQ(doc["incomplete_trials"], 0);
}

}  // namespace
}  // namespace exo::testing
