// End-to-end: the built exoctl driven through a pipe, --script and -c.
#include <gtest/gtest.h>

#include "tests/e2e/exoctl_runner.hpp"

namespace exo::testing {
namespace {

const char* kSession =
    "telemetry start --rate 50\n"
    "sim sine 90 40 3\n"
    "enable\n"
    "mode adaptive\n"
    "wait 6.5\n"
    "mark hold\n"
    "sim hold 95\n"
    "wait 6.5\n"
    "status --json\n"
    "quit\n";

std::string as_dash_c(const std::string& lines) {
  std::string joined;
  std::istringstream in(lines);
  std::string line;
  while (std::getline(in, line)) joined += (joined.empty() ? "" : "; ") + line;
  return joined;
}

TEST(Console, PipeScriptAndDashCGiveTheSameOutput) {
  ScratchDir dir;
  write_file(dir / "session.exo", kSession);
  const RunResult piped = run_exoctl(dir, {"--fast", "--seed", "7"}, kSession);
  const RunResult scripted = run_exoctl(dir, {"--fast", "--seed", "7", "--script", "session.exo"});
  const RunResult inline_commands = run_exoctl(dir, {"--fast", "--seed", "7", "-c", as_dash_c(kSession)});
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  ASSERT_EQ(scripted.exit_code, 0) << scripted.err;
  ASSERT_EQ(inline_commands.exit_code, 0) << inline_commands.err;
  EXPECT_FALSE(piped.out.empty());
  EXPECT_EQ(piped.out, scripted.out);
  EXPECT_EQ(piped.out, inline_commands.out);
}

TEST(Console, TelemetryOnStdoutIsOnlyNdjsonWithTheDocumentedRecords) {
  ScratchDir dir;
  const RunResult run = run_exoctl(dir, {"--fast", "--seed", "3"}, kSession);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::string bad;
  const auto records = parse_ndjson(run.out, &bad);
  ASSERT_TRUE(bad.empty()) << "not JSON: " << bad;
  ASSERT_FALSE(records.empty());
  const auto samples = of_type(records, "sample");
  ASSERT_GT(samples.size(), 500u);
  for (const auto& sample : samples) {
    ASSERT_EQ(sample["v"], 1);
    for (const char* arm : {"left", "right"})
      for (const char* field : {"theta_deg", "theta_dot_dps", "level_cmd", "level", "spring_mm", "tau_Nm"})
        ASSERT_TRUE(sample[arm].contains(field)) << arm << "." << field;
  }
  // Sample seq is consecutive: no sample was lost.
  for (size_t i = 1; i < samples.size(); ++i) ASSERT_EQ(samples[i]["seq"].get<uint64_t>(), samples[i - 1]["seq"].get<uint64_t>() + 1);
  const auto windows = of_type(records, "window");
  ASSERT_EQ(windows.size(), 4u);  // two 6 s windows per arm in 13 s
  const std::set<std::string> window_keys = {"type", "arm", "k", "t", "gamma_deg", "sigma_deg", "delta_deg", "v",
                                             "x_stat", "w_stat", "x_dyn", "w_dyn", "A", "level"};
  for (const auto& window : windows) {
    std::set<std::string> keys;
    for (const auto& [key, value] : window.items()) keys.insert(key);
    EXPECT_EQ(keys, window_keys);
  }
  const auto events = of_type(records, "event");
  bool marked = false;
  for (const auto& event : events) marked |= event.value("event", "") == "mark" && event.value("label", "") == "hold";
  EXPECT_TRUE(marked);
  EXPECT_EQ(of_type(records, "end").size(), 1u);
  // Command output (status) went to stderr while a stream owned stdout.
  EXPECT_NE(run.err.find("\"type\":\"status\""), std::string::npos);
}

TEST(Console, FastModeEqualsRealTimeForTheSameSeed) {
  ScratchDir dir;
  const std::string session =
      "telemetry start --rate 100\n"
      "sim sine 80 30 1.5\n"
      "enable\n"
      "mode fixed\n"
      "level 2 left\n"
      "wait 1.2\n"
      "mark change\n"
      "level 1\n"
      "wait 1.3\n";
  const RunResult fast = run_exoctl(dir, {"--fast", "--seed", "11"}, session);
  const RunResult real = run_exoctl(dir, {"--seed", "11"}, session);
  ASSERT_EQ(fast.exit_code, 0) << fast.err;
  ASSERT_EQ(real.exit_code, 0) << real.err;
  EXPECT_GT(fast.out.size(), 1000u);
  EXPECT_EQ(fast.out, real.out);
}

TEST(Console, ADifferentSeedGivesDifferentNoise) {
  ScratchDir dir;
  const std::string session = "telemetry start --rate 100\nsim hold 45\nwait 1\n";
  const RunResult a = run_exoctl(dir, {"--fast", "--seed", "1"}, session);
  const RunResult b = run_exoctl(dir, {"--fast", "--seed", "2"}, session);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out, b.out);
}

struct BadCommand {
  const char* command;
  const char* message;
};

TEST(Console, BadCommandsFailWithAMessageAndLeaveStatusUnchanged) {
  const BadCommand cases[] = {
      {"level 7", "level: 7 is outside 0..6"},
      {"level -1", "level: -1 is outside 0..6"},
      {"level 3.5", "level: '3.5' is not a whole number"},
      {"level NaN", "level: 'NaN' is not a number"},
      {"level two", "level: 'two' is not a number"},
      {"level 3 middle", "level: expected left, right or both, got 'middle'"},
      {"level", "level: expected 1 to 2 arguments, got 0"},
      {"mode turbo", "mode: expected off, fixed or adaptive, got 'turbo'"},
      {"frobnicate", "unknown command 'frobnicate'"},
      {"set algo.nope 1", "set: unknown key 'algo.nope'"},
      {"set algo.sigma_min_deg abc", "set algo.sigma_min_deg: 'abc' is not a number"},
      {"set algo.sigma_min_deg 60", "algo.sigma_min_deg"},
      {"set loop.rate_Hz 500", "set: loop.rate_Hz cannot change while the loop runs"},
      {"get nothing.here", "get: unknown key 'nothing.here'"},
      {"wait -1", "wait: -1 is outside"},
      {"sim hold 200", "sim hold: 200 is outside"},
      {"sim sine 90 120 2", "sim sine"},
      {"sim sine 90 10 0", "sim sine PERIOD_S: must be positive"},
      {"sim trace missing.csv", "missing.csv: cannot open"},
      {"telemetry start --rate 7", "telemetry start: --rate"},
      {"telemetry start --fields theta_deg,nope", "nope"},
      {"telemetry stop 99", "telemetry stop: no stream 99"},
      {"profile load missing.json", "missing.json: cannot open"},
      {"mark \"\"", "mark: the label is empty"},
  };
  ScratchDir dir;
  for (const BadCommand& bad : cases) {
    SCOPED_TRACE(bad.command);
    expect_refused_and_unchanged(dir, {"--fast"}, "enable\nmode fixed\nlevel 2\nwait 0.5\n", bad.command, bad.message);
  }
}

TEST(Console, AScriptStopsAtItsFirstFailingCommandWithFileAndLine) {
  ScratchDir dir;
  write_file(dir / "bad.exo", "enable\nmode fixed\nlevel 9\nmark never\n");
  const RunResult only_script = run_exoctl(dir, {"--fast", "--script", "bad.exo"});
  EXPECT_NE(only_script.exit_code, 0);
  EXPECT_NE(only_script.err.find("bad.exo:3: level: 9 is outside 0..6"), std::string::npos) << only_script.err;
  EXPECT_EQ(only_script.out.find("never"), std::string::npos);
}

TEST(Console, FixedLevelMovesTheSpindleAtAboutFiveSecondsPerLevel) {
  ScratchDir dir;
  const RunResult run =
      run_exoctl(dir, {"--fast"}, "enable\nmode fixed\nlevel 3 right\nwait 14\nstatus --json\nwait 2\nstatus --json\n");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto records = parse_ndjson(run.out);
  ASSERT_EQ(records.size(), 2u);
  // 6 mm at 0.4 mm/s: still moving at 14 s, there by 16 s; the left arm stays at 0.
  EXPECT_LT(records[0]["right"]["spring_mm"].get<double>(), 6.0 - 0.1);
  EXPECT_NEAR(records[1]["right"]["spring_mm"].get<double>(), 6.0, 0.01);
  EXPECT_EQ(records[1]["right"]["level"], 3);
  EXPECT_EQ(records[1]["right"]["level_cmd"], 3);
  EXPECT_NEAR(records[1]["left"]["spring_mm"].get<double>(), 0.0, 0.01);
}

TEST(Console, AdaptiveModeRaisesTheLevelForAStaticOverheadHold) {
  ScratchDir dir;
  const RunResult run = run_exoctl(dir, {"--fast"}, "sim hold 90\nenable\nmode adaptive\nwait 45\nstatus --json\n");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto records = parse_ndjson(run.out);
  ASSERT_EQ(records.size(), 1u);
  for (const char* arm : {"left", "right"}) {
    EXPECT_EQ(records[0][arm]["level_cmd"], 6) << arm;
    EXPECT_EQ(records[0][arm]["level"], 6) << arm;
  }
}

TEST(Console, AFileSinkStartsWithAProvenanceHeader) {
  ScratchDir dir;
  const RunResult run =
      run_exoctl(dir, {"--fast", "--seed", "5"}, "telemetry start --to file:rec.ndjson --rate 10\nwait 1\n");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto records = parse_ndjson(read_file(dir / "rec.ndjson"));
  ASSERT_GE(records.size(), 3u);
  EXPECT_EQ(records.front()["type"], "header");
  EXPECT_EQ(records.front()["device"], "hpulse");
  EXPECT_EQ(records.front()["seed"], 5);
  EXPECT_TRUE(records.front().contains("profile"));
  EXPECT_EQ(records.back()["type"], "end");
  EXPECT_EQ(of_type(records, "sample").size(), 10u);
}

TEST(Console, DashCAndAScriptTogetherAreAUsageErrorAndRunNeither) {
  ScratchDir dir;
  write_file(dir / "marks.exo", "status\n");
  const RunResult both = run_exoctl(dir, {"--fast", "--script", "marks.exo", "-c", "get algo.fs_Hz"});
  EXPECT_EQ(both.exit_code, 64);
  EXPECT_EQ(both.out, "");
  EXPECT_NE(both.err.find("-c and --script exclude each other"), std::string::npos) << both.err;
  const RunResult recorded =
      run_exoctl(dir, {"--fast", "--script", "marks.exo", "--record", "r.ndjson", "-c", "wait 1"});
  EXPECT_EQ(recorded.exit_code, 64);
  EXPECT_FALSE(std::filesystem::exists(dir / "r.ndjson"));
}

TEST(Console, ADirectoryGivenAsAScriptOrToRunCannotBeOpened) {
  ScratchDir dir;
  std::filesystem::create_directory(dir / "folder.protocol");
  const RunResult script = run_exoctl(dir, {"--fast", "--script", "folder.protocol"});
  EXPECT_EQ(script.exit_code, 66);
  EXPECT_NE(script.err.find("exoctl: folder.protocol: cannot open: Is a directory"), std::string::npos)
      << script.err;
  const RunResult run = run_exoctl(dir, {"--fast", "-c", "run folder.protocol"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("-c:1: folder.protocol: cannot open: Is a directory"), std::string::npos) << run.err;
}

TEST(Console, KeepGoingRunsTheCommandsOfALineAfterAFailingOneInDashCAndFromAPipe) {
  ScratchDir dir;
  const RunResult dash_c = run_exoctl(dir, {"--fast", "--keep-going", "-c", "frob; get algo.fs_Hz"});
  EXPECT_EQ(dash_c.exit_code, 1);
  EXPECT_EQ(dash_c.out, "100 Hz\n");
  EXPECT_NE(dash_c.err.find("-c:1: unknown command 'frob'"), std::string::npos) << dash_c.err;
  const RunResult piped = run_exoctl(dir, {"--fast", "--keep-going"}, "frob; get algo.fs_Hz\n");
  EXPECT_EQ(piped.exit_code, 1);
  EXPECT_EQ(piped.out, "100 Hz\n");
}

TEST(Console, AConsoleThatCannotWriteItsAnswersExitsWithAnIoError) {
  ScratchDir dir;
  const RunResult full = run_in_dir(dir, "{ " + shell_quote(exoctl_path()) + " --fast -c status > /dev/full; }", {});
  EXPECT_EQ(full.exit_code, 74);
  EXPECT_NE(full.err.find("exoctl: cannot write the output"), std::string::npos) << full.err;
}

TEST(Console, ASecondStreamToTheFileAStreamWritesIsRefusedAndTheRecordingStaysWhole) {
  ScratchDir dir;
  const RunResult run = run_exoctl(dir, {"--fast"},
                                   "telemetry start --to file:rec.ndjson\n"
                                   "sim sine 90 40 3\n"
                                   "wait 1\n"
                                   "telemetry start --to file:./rec.ndjson --rate 10\n");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("stdin:4: telemetry start: ./rec.ndjson: stream #1 writes to it"), std::string::npos)
      << run.err;
  const auto records = parse_ndjson(read_file(dir / "rec.ndjson"));  // every line parses
  ASSERT_GE(records.size(), 3u);
  EXPECT_EQ(records.front()["type"], "header");
  EXPECT_EQ(records.back()["type"], "end");
  EXPECT_EQ(of_type(records, "sample").size(), 100u);

  // Once the first is stopped and the session has moved on, the file can be written anew.
  const RunResult again = run_exoctl(dir, {"--fast"},
                                     "telemetry start --to file:rec.ndjson\n"
                                     "wait 1\n"
                                     "telemetry stop all\n"
                                     "wait 0.1\n"
                                     "telemetry start --to file:rec.ndjson --rate 10\n"
                                     "wait 1\n");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto second = parse_ndjson(read_file(dir / "rec.ndjson"));
  ASSERT_GE(second.size(), 3u);
  EXPECT_EQ(second.front()["rate_Hz"], 10);
  EXPECT_EQ(of_type(second, "sample").size(), 10u);
}

TEST(Console, TheRecordingHeaderCarriesTheSha256OfTheProfileFile) {
  ScratchDir dir;
  const std::string profile = std::string(EXO_SOURCE_DIR) + "/profiles/hpulse.json";
  const RunResult run = run_exoctl(dir, {"--fast", "--profile", profile, "-c",
                                         "telemetry start --to file:rec.ndjson; wait 0.1"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const RunResult sum = run_in_dir(dir, "sha256sum " + shell_quote(profile), {});
  ASSERT_EQ(sum.exit_code, 0) << sum.err;
  const auto records = parse_ndjson(read_file(dir / "rec.ndjson"));
  ASSERT_FALSE(records.empty());
  EXPECT_EQ(records.front()["profile_sha256"], sum.out.substr(0, 64));
  EXPECT_EQ(records.front()["profile_path"], profile);

  // `profile load` makes the loaded file the one later recordings name.
  const RunResult loaded = run_exoctl(dir, {"--fast", "--profile", profile, "-c",
                                            "profile save copy.json; profile load copy.json; "
                                            "telemetry start --to file:after.ndjson; wait 0.1"});
  ASSERT_EQ(loaded.exit_code, 0) << loaded.err;
  const RunResult copy_sum = run_in_dir(dir, "sha256sum copy.json", {});
  const auto after = parse_ndjson(read_file(dir / "after.ndjson"));
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(after.front()["profile_sha256"], copy_sum.out.substr(0, 64));
  EXPECT_EQ(after.front()["profile_path"], "copy.json");
}

TEST(Console, AProfileAwayFromItsTaskLibraryIsCheckedFirstAndTheMissingLibraryNamesTasks) {
  ScratchDir dir;
  ASSERT_EQ(run_exoctl(dir, {"--fast", "-c", "profile save saved.json"}).exit_code, 0);
  const RunResult alone = run_exoctl(dir, {"--fast", "--profile", "saved.json", "-c", "status"});
  EXPECT_EQ(alone.exit_code, 66);
  EXPECT_NE(alone.err.find("tasks.json: cannot open"), std::string::npos) << alone.err;
  EXPECT_NE(alone.err.find("--tasks FILE"), std::string::npos) << alone.err;
  const std::string tasks = std::string(EXO_SOURCE_DIR) + "/profiles/tasks.json";
  const RunResult with_tasks =
      run_exoctl(dir, {"--fast", "--profile", "saved.json", "--tasks", tasks, "-c", "get algo.sigma_min_deg"});
  EXPECT_EQ(with_tasks.exit_code, 0) << with_tasks.err;
  // A bad profile is a configuration error (78), whether or not a task library is beside it.
  std::string text = read_file(dir / "saved.json");
  const size_t loop_rate = text.find("\"loop.rate_Hz\"");
  ASSERT_NE(loop_rate, std::string::npos);
  text.replace(loop_rate, std::string("\"loop.rate_Hz\"").size(), "\"loop.rate_Hzz\"");
  write_file(dir / "bad.json", text);
  const RunResult bad = run_exoctl(dir, {"--fast", "--profile", "bad.json", "-c", "status"});
  EXPECT_EQ(bad.exit_code, 78) << bad.err;
  EXPECT_NE(bad.err.find("bad.json: params.loop.rate_Hz"), std::string::npos) << bad.err;
}

TEST(Console, HelpAndVersionExitZeroAndBadOptionsExit64) {
  ScratchDir dir;
  EXPECT_EQ(run_exoctl(dir, {"--help"}).exit_code, 0);
  const RunResult version = run_exoctl(dir, {"--version"});
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("exoctl"), std::string::npos);
  EXPECT_EQ(run_exoctl(dir, {"--no-such-option"}).exit_code, 64);
  EXPECT_EQ(run_exoctl(dir, {"--profile", "nowhere.json"}).exit_code, 66);
  write_file(dir / "broken.json", "{\"schema\": 3}");
  const RunResult broken = run_exoctl(dir, {"--profile", "broken.json"});
  EXPECT_EQ(broken.exit_code, 78);
  EXPECT_NE(broken.err.find("broken.json"), std::string::npos);
}

TEST(Console, CpuPinsTheLoopThreadAndStatusSaysSo) {
  ScratchDir dir;
  const RunResult pinned = run_exoctl(dir, {"--no-rt", "--cpu", "0", "-c", "wait 0.05; status --json"});
  ASSERT_EQ(pinned.exit_code, 0) << pinned.err;
  EXPECT_NE(pinned.out.find("\"cpu\":0"), std::string::npos) << pinned.out;
  EXPECT_NE(pinned.out.find("\"command_latency_ticks\":{"), std::string::npos) << pinned.out;
  const RunResult unpinned = run_exoctl(dir, {"--fast", "-c", "status --json"});
  EXPECT_NE(unpinned.out.find("\"cpu\":null"), std::string::npos) << unpinned.out;
  const RunResult bad = run_exoctl(dir, {"--cpu", "-1"});
  EXPECT_EQ(bad.exit_code, 64);
  EXPECT_NE(bad.err.find("--cpu"), std::string::npos) << bad.err;
}

TEST(Console, HelpListsEveryCommandFromItsRecord) {
  ScratchDir dir;
  const RunResult run = run_exoctl(dir, {"--fast", "-c", "help; help level"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* name : {"help", "status", "level", "mode", "telemetry", "mark", "wait", "get", "set", "params",
                           "profile", "sim", "quit"})
    EXPECT_NE(("\n" + run.out).find(std::string("\n") + name + " "), std::string::npos) << name;
  EXPECT_NE(run.out.find("usage: level N"), std::string::npos);
}

}  // namespace
}  // namespace exo::testing
