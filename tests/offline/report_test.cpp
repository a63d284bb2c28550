#include "src/offline/report.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "src/offline/exit_codes.hpp"
#include "src/offline/replay.hpp"
#include "tests/offline/offline_test_util.hpp"

namespace exo {
namespace {

using test::write_temp_file;

/// Windows before any mark, two stretches labelled "A" (pooled) and one "B",
/// and records the report skips.
const char* const kHandMade = R"({"type":"header","v":1,"program":"exoctl"}
{"type":"window","arm":"left","k":0,"t":6,"level":6}
{"type":"event","v":1,"t":6.5,"event":"mark","label":"A"}
{"type":"sample","v":1,"t":6.51,"left":{"theta_deg":80,"level":6}}
{"type":"window","arm":"left","k":1,"t":12,"level":1}
{"type":"window","arm":"right","k":1,"t":12,"level":6}

{"type":"window","arm":"left","k":2,"t":18,"level":2}
{"type":"window","arm":"right","k":2,"t":18,"level":5}
{"type":"window","arm":"left","k":3,"t":24,"level":4}
{"type":"event","v":1,"t":25,"event":"level","arm":"left","level":3}
{"type":"event","v":1,"t":26,"event":"mark","label":"B"}
{"type":"window","arm":"left","k":4,"t":30,"level":0}
{"type":"event","v":1,"t":31,"event":"mark","label":"A"}
{"type":"window","arm":"left","k":5,"t":36,"level":3}
{"type":"window","arm":"left","k":6,"t":42,"level":5}
)";

struct Output {
  int code;
  std::string out, err;
};

Output report(const std::string& path, bool json) {
  std::ostringstream out, err;
  const int code = run_report({path, json, ""}, out, err);
  return {code, out.str(), err.str()};
}

TEST(RunReport, TableGroupsWindowsByMarkAndPoolsRepeatedLabels) {
  const Output run = report(write_temp_file("hand.ndjson", kHandMade), false);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.err, "");
  EXPECT_EQ(run.out,
            "label    arm    windows  median    q1    q3   iqr\n"
            "(start)  left         1    6.00  6.00  6.00  0.00\n"
            "A        left         5    3.00  2.00  4.00  2.00\n"
            "A        right        2    5.50  5.25  5.75  0.50\n"
            "B        left         1    0.00  0.00  0.00  0.00\n");
}

TEST(RunReport, JsonReportParsesAndHoldsTheSameRows) {
  const Output run = report(write_temp_file("hand_json.ndjson", kHandMade), true);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  ASSERT_EQ(test::lines_of(run.out).size(), 1u);
  const nlohmann::json doc = nlohmann::json::parse(run.out);
  EXPECT_EQ(doc["type"], "report");
  EXPECT_EQ(doc["v"], kReportSchemaVersion);
  struct Row {
    const char* label;
    const char* arm;
    size_t windows;
    double median, q1, q3, iqr;
  };
  const Row expected[] = {{"(start)", "left", 1, 6, 6, 6, 0},
                          {"A", "left", 5, 3, 2, 4, 2},
                          {"A", "right", 2, 5.5, 5.25, 5.75, 0.5},
                          {"B", "left", 1, 0, 0, 0, 0}};
  ASSERT_EQ(doc["rows"].size(), std::size(expected));
  for (size_t i = 0; i < std::size(expected); ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    const nlohmann::json& row = doc["rows"][i];
    EXPECT_EQ(row["label"], expected[i].label);
    EXPECT_EQ(row["arm"], expected[i].arm);
    EXPECT_EQ(row["windows"], expected[i].windows);
    EXPECT_EQ(row["median"], expected[i].median);
    EXPECT_EQ(row["q1"], expected[i].q1);
    EXPECT_EQ(row["q3"], expected[i].q3);
    EXPECT_EQ(row["iqr"], expected[i].iqr);
  }
}

TEST(RunReport, TableKeepsColumnsAlignedForWideAndUnusualLabels) {
  const std::string text = R"({"type":"event","t":0,"event":"mark","label":"überkopf\tarbeit"}
{"type":"window","arm":"right","t":6,"level":4}
)";
  const Output run = report(write_temp_file("labels.ndjson", text), false);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.out,
            "label            arm    windows  median    q1    q3   iqr\n"
            "überkopf?arbeit  right        1    4.00  4.00  4.00  0.00\n");
}

TEST(RunReport, ReportsAReplayByMark) {
  // 90 deg hold with a mark: replay, then report the replay's output.
  std::string text = R"({"type":"event","v":1,"t":0,"event":"mark","label":"overhead"}
)";
  for (int i = 0; i < 1200; ++i) {
    text += R"({"type":"sample","v":1,"t":)" + std::to_string(i / 100.0) +
            R"(,"left":{"theta_deg":90},"right":{"theta_deg":90.5}})" + "\n";
  }
  std::ostringstream replayed, err;
  ASSERT_EQ(
      run_replay(test::paper_config(), {write_temp_file("rec.ndjson", text), 0}, replayed, err),
      kExitOk)
      << err.str();
  const Output run = report(write_temp_file("replayed.ndjson", replayed.str()), false);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.out,
            "label     arm    windows  median    q1    q3   iqr\n"
            "overhead  left         2    6.00  6.00  6.00  0.00\n"
            "overhead  right        2    6.00  6.00  6.00  0.00\n");
}

/// kHandMade with what a recording of the safety supervisor adds: `state` in samples,
/// fault records, flight recorder samples and the safety events.
std::string with_faults() {
  return std::string(kHandMade) +
         R"({"type":"sample","v":1,"t":42.5,"seq":4250,"mode":"adaptive","state":"enabled","left":{"level":5}}
{"type":"fault","v":1,"tick":42501,"t":42.501,"code":"sensor_nan","sensor":"angle","arm":"left","value":null,"reaction":"hold"}
{"type":"sample","v":1,"t":42.501,"seq":4250,"recorder":true,"mode":"adaptive","state":"fault","left":{"level":5}}
{"type":"event","v":1,"t":43,"event":"enable_refused","reason":"fault latched"}
{"type":"event","v":1,"t":44,"event":"clear","cleared":true}
{"type":"event","v":1,"t":45,"event":"home","state":"done"}
{"type":"fault","v":1,"tick":46000,"t":46,"code":"estop","sensor":"none","arm":null,"value":0,"reaction":"hold"}
{"type":"event","v":1,"t":47,"event":"safe_stop","ramp":true}
)";
}

TEST(RunReport, FaultsOfTheRecordingAreListedAfterTheTables) {
  const Output run = report(write_temp_file("faults.ndjson", with_faults()), false);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.err, "");
  EXPECT_EQ(run.out,
            "level per mark and arm: the algorithm's window levels\n"
            "label    arm    windows  median    q1    q3   iqr\n"
            "(start)  left         1    6.00  6.00  6.00  0.00\n"
            "A        left         5    3.00  2.00  4.00  2.00\n"
            "A        right        2    5.50  5.25  5.75  0.50\n"
            "B        left         1    0.00  0.00  0.00  0.00\n"
            "\n"
            "faults latched by the safety supervisor: 2\n"
            "t_s     code        sensor  arm   reaction\n"
            "42.501  sensor_nan  angle   left  hold\n"
            "46.000  estop       none    -     hold\n");
}

TEST(RunReport, JsonReportHoldsTheFaultsAndAnEmptyListWithoutThem) {
  const Output run = report(write_temp_file("faults_json.ndjson", with_faults()), true);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  const nlohmann::json doc = nlohmann::json::parse(run.out);
  EXPECT_EQ(doc["faults"], nlohmann::json::parse(R"([
      {"t":42.501,"tick":42501,"code":"sensor_nan","sensor":"angle","arm":"left","value":null,"reaction":"hold"},
      {"t":46,"tick":46000,"code":"estop","sensor":"none","arm":null,"value":0,"reaction":"hold"}])"));
  EXPECT_EQ(doc["rows"].size(), 4u);
  const Output without = report(write_temp_file("no_faults_json.ndjson", kHandMade), true);
  ASSERT_EQ(without.code, kExitOk) << without.err;
  EXPECT_EQ(nlohmann::json::parse(without.out)["faults"], nlohmann::json::array());
}

TEST(RunReport, ARecordingWithFaultsOnlyGivesTheFaultsTable) {
  // A session that faulted before the first window closed: lenient about what it
  // does not need (no sensor, an unknown reaction).
  const std::string text =
      R"({"type":"header","v":1,"program":"exoctl","flight_recorder":{"before_s":2,"after_s":2}}
{"type":"sample","v":1,"t":0.5,"seq":50,"mode":"fixed","state":"enabled","left":{"theta_deg":80}}
{"type":"fault","t":0.75,"code":"watchdog","arm":null,"reaction":"later"}
{"type":"end","v":1,"t":0.8,"reason":"stop","samples":1,"dropped":0}
)";
  const Output run = report(write_temp_file("only_faults.ndjson", text), false);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.out,
            "faults latched by the safety supervisor: 1\n"
            "t_s    code      sensor  arm  reaction\n"
            "0.750  watchdog  -       -    later\n");
}

TEST(RunReport, BadInputGivesItsExitCodeAndFileLine) {
  const std::string window = std::string(R"({"type":"window","arm":"left","level":1})") + "\n";
  struct Case {
    const char* name;
    std::string text;
    std::string message;  // after "FILE"
  };
  const Case cases[] = {
      {"invalid JSON", window + "{\"type\":\"window\",}\n",
       ":2: invalid JSON at column 18: syntax error while parsing object key - unexpected '}'; "
       "expected string literal"},
      {"no type", window + "{\"arm\":\"left\"}\n", ":2: record without a string 'type'"},
      {"arm both", R"({"type":"window","arm":"both","level":1})",
       ":1: window 'arm' is not \"left\" or \"right\""},
      {"arm missing", R"({"type":"window","level":1})",
       ":1: window 'arm' is not \"left\" or \"right\""},
      {"level null", R"({"type":"window","arm":"left","level":null})",
       ":1: window 'level' is null"},
      {"level missing", window + window + R"({"type":"window","arm":"right"})",
       ":3: window 'level' is missing"},
      {"mark without label", R"({"type":"event","event":"mark","t":1})",
       ":1: mark without a string 'label'"},
      {"fault without t", R"({"type":"fault","code":"estop"})", ":1: fault 't' is missing"},
      {"fault t null", R"({"type":"fault","t":null,"code":"estop"})", ":1: fault 't' is null"},
      {"fault code not a string", window + R"({"type":"fault","t":1,"code":3})",
       ":2: fault 'code' is not a string"},
      {"no windows", R"({"type":"event","event":"mark","label":"a"})", ": no window records"},
      {"empty file", "", ": no window records"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = write_temp_file("bad_report.ndjson", c.text);
    const Output run = report(path, false);
    EXPECT_EQ(run.code, kExitDataErr);
    EXPECT_EQ(run.out, "");
    EXPECT_EQ(run.err, path + c.message + "\n");
  }
}

TEST(RunReport, FailedWriteGivesIoErr) {
  std::ostringstream out, err;
  out.setstate(std::ios::badbit);
  EXPECT_EQ(run_report({write_temp_file("write.ndjson", kHandMade), false, ""}, out, err), kExitIoErr);
  EXPECT_EQ(err.str(), "report: cannot write the output\n");
}

TEST(RunReport, MissingFileGivesNoInput) {
  const std::string path = test::temp_path("no_such_report.ndjson");
  const Output run = report(path, true);
  EXPECT_EQ(run.code, kExitNoInput);
  EXPECT_EQ(run.err, path + ": cannot open: No such file or directory\n");
}

}  // namespace
}  // namespace exo
