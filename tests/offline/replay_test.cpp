#include "src/offline/replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "src/core/rng.hpp"
#include "src/offline/exit_codes.hpp"
#include "src/telemetry/ndjson_encoder.hpp"
#include "tests/offline/offline_test_util.hpp"

namespace exo {
namespace {

using test::paper_config;
using test::write_temp_file;

/// `seconds` of both arms following theta_deg(t) at fs_Hz.
template <class F>
Trace synthetic_trace(double fs_Hz, double seconds, F theta_deg) {
  Trace trace;
  const int n = static_cast<int>(std::lround(fs_Hz * seconds));
  for (int i = 0; i < n; ++i) {
    const double t_s = i / fs_Hz;
    trace.t_s.push_back(t_s);
    for (auto& column : trace.theta_deg) column.push_back(theta_deg(t_s));
  }
  return trace;
}

Trace static_hold(double fs_Hz, double seconds, uint64_t seed) {
  Rng rng(seed);
  return synthetic_trace(fs_Hz, seconds, [&](double) { return 90 + 0.05 * rng.gaussian(); });
}

Trace fast_sine(double fs_Hz, double seconds) {
  // 20..110 deg at 1.5 Hz: peak velocity 45 deg · 2π · 1.5 Hz ≈ 424 deg/s > ω.
  return synthetic_trace(fs_Hz, seconds, [](double t_s) {
    return 65 - 45 * std::cos(2 * std::numbers::pi * 1.5 * t_s);
  });
}

std::string csv_of(const Trace& trace) {
  std::string text = "t,theta_deg\n";
  for (size_t i = 0; i < trace.size(); ++i) {
    text += std::to_string(trace.t_s[i]) + "," + std::to_string(trace.theta_deg[0][i]) + "\n";
  }
  return text;
}

TEST(ReplayTrace, StaticOverheadHoldGivesLevelSixWindows) {
  const Trace trace = static_hold(100, 60.5, 7);
  const std::vector<WindowRecord> windows = replay_trace(paper_config(), trace, 100, 1);
  ASSERT_EQ(windows.size(), 20u);  // 10 closed windows per arm; the last 0.5 s stays open
  for (size_t i = 0; i < windows.size(); ++i) {
    SCOPED_TRACE("record " + std::to_string(i));
    const WindowRecord& window = windows[i];
    const size_t k = i / 2;
    EXPECT_EQ(window.arm, i % 2 == 0 ? Arm::kLeft : Arm::kRight);
    EXPECT_EQ(window.result.k, k);
    EXPECT_EQ(window.tick, 600 * k + 599);
    EXPECT_EQ(window.t_s, trace.t_s[window.tick]);
    EXPECT_EQ(window.result.level, 6);
  }
}

TEST(ReplayTrace, FastSineGivesLevelZeroWindows) {
  const std::vector<WindowRecord> windows =
      replay_trace(paper_config(), fast_sine(100, 60), 100, 1);
  ASSERT_EQ(windows.size(), 20u);
  for (const WindowRecord& window : windows) {
    SCOPED_TRACE("window " + std::to_string(window.result.k));
    EXPECT_GT(window.result.features.v, 1.0);
    EXPECT_EQ(window.result.level, 0);
  }
}

TEST(ReplayTrace, GivenVelocityIsUsedAsGiven) {
  Trace trace = synthetic_trace(100, 6, [](double) { return 90.0; });
  trace.theta_dot_dps[0].assign(trace.size(), 360.0);  // left: as if moving at ω
  const std::vector<WindowRecord> windows = replay_trace(paper_config(), trace, 100, 1);
  ASSERT_EQ(windows.size(), 2u);
  EXPECT_EQ(windows[0].arm, Arm::kLeft);
  EXPECT_EQ(windows[0].result.features.v, 1.0);
  EXPECT_EQ(windows[1].arm, Arm::kRight);
  EXPECT_EQ(windows[1].result.features.v, 0.0);  // central difference of a constant
}

TEST(ReplayTrace, ComputedVelocityIsTheCentralDifference) {
  // A ramp of 12 deg/s: every central difference is 12 deg/s.
  const Trace trace = synthetic_trace(100, 6, [](double t_s) { return 30 + 12 * t_s; });
  const std::vector<WindowRecord> windows = replay_trace(paper_config(), trace, 100, 1);
  ASSERT_EQ(windows.size(), 2u);
  EXPECT_NEAR(windows[0].result.features.v, 12.0 / 360.0, 1e-9);
}

TEST(ReplayTrace, DecimationUsesEveryNthSampleAndKeepsFileTicks) {
  const auto theta = [](double t_s) {
    return 60 + 30 * std::sin(2 * std::numbers::pi * 0.2 * t_s);
  };
  const Trace fast = synthetic_trace(1000, 12, theta);
  const Trace slow = synthetic_trace(100, 12, theta);
  const std::vector<WindowRecord> decimated = replay_trace(paper_config(), fast, 100, 10);
  const std::vector<WindowRecord> direct = replay_trace(paper_config(), slow, 100, 1);
  ASSERT_EQ(decimated.size(), 4u);
  ASSERT_EQ(direct.size(), decimated.size());
  for (size_t i = 0; i < decimated.size(); ++i) {
    SCOPED_TRACE("record " + std::to_string(i));
    EXPECT_EQ(decimated[i].tick, direct[i].tick * 10);
    EXPECT_NEAR(decimated[i].t_s, direct[i].t_s, 1e-12);
    EXPECT_NEAR(decimated[i].result.A, direct[i].result.A, 1e-9);
    EXPECT_NEAR(decimated[i].result.features.v, direct[i].result.features.v, 1e-9);
  }
}

TEST(ReplayTrace, TraceShorterThanAWindowGivesNoWindows) {
  EXPECT_TRUE(replay_trace(paper_config(), static_hold(100, 5.99, 1), 100, 1).empty());
}

TEST(EstimateRate, MedianStepGivesTheRateSnappedToWholeHertz) {
  struct Case {
    const char* name;
    std::vector<double> t_s;
    double rate_Hz;
  };
  const Case cases[] = {
      {"regular 100 Hz", {0, 0.01, 0.02, 0.03, 0.04}, 100},
      {"jitter", {0, 0.0100004, 0.0199998, 0.0300003}, 100},
      {"a gap does not move the median", {0, 0.01, 0.02, 0.5, 0.51, 0.52}, 100},
      {"even count: mean of the two middle steps", {0, 0.1, 0.3}, 1 / 0.15},
      {"not near a whole rate", {0, 0.03, 0.06, 0.09}, 1 / 0.03},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_NEAR(estimate_rate_Hz(c.t_s), c.rate_Hz, 1e-9);
  }
  EXPECT_EQ(estimate_rate_Hz(std::vector<double>{0, 0.0100004, 0.0199998}), 100.0);
}

TEST(DecimationFor, AcceptsWholeDivisorsOfTheFileRateOnly) {
  struct Case {
    double file_Hz, fs_Hz;
    size_t decimation;  // 0: refused
    const char* error;
  };
  const Case cases[] = {
      {100, 100, 1, ""},
      {100, 50, 2, ""},
      {1000, 100, 10, ""},
      {100.05, 100, 1, ""},
      {100, 200, 0, "--fs 200 Hz is higher than the file's rate of 100 Hz"},
      {100, 150, 0, "--fs 150 Hz is higher than the file's rate of 100 Hz"},
      {100, 30, 0,
       "--fs 30 Hz does not divide the file's rate of 100 Hz (use the file's rate / N)"},
      {100, 40, 0,
       "--fs 40 Hz does not divide the file's rate of 100 Hz (use the file's rate / N)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::to_string(c.file_Hz) + " Hz -> " + std::to_string(c.fs_Hz) + " Hz");
    const Result<size_t> n = decimation_for(c.file_Hz, c.fs_Hz);
    EXPECT_EQ(n.ok(), c.decimation > 0);
    if (n.ok()) {
      EXPECT_EQ(n.value(), c.decimation);
    }
    EXPECT_EQ(n.status().message(), c.error);
  }
}

struct Output {
  int code;
  std::string out, err;
};

Output replay(const std::string& path, double fs_Hz = 0,
              const AdaptiveConfig& config = paper_config()) {
  std::ostringstream out, err;
  const int code = run_replay(config, {path, fs_Hz}, out, err);
  return {code, out.str(), err.str()};
}

TEST(RunReplay, CsvFileGivesOneWindowRecordPerArmAndWindow) {
  const Output run = replay(write_temp_file("hold.csv", csv_of(static_hold(100, 12, 3))));
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.err, "");
  const std::vector<std::string> lines = test::lines_of(run.out);
  ASSERT_EQ(lines.size(), 4u);
  const char* arms[] = {"left", "right", "left", "right"};
  for (size_t i = 0; i < lines.size(); ++i) {
    SCOPED_TRACE(lines[i]);
    const nlohmann::json record = nlohmann::json::parse(lines[i]);
    EXPECT_EQ(record["type"], "window");
    EXPECT_EQ(record["arm"], arms[i]);
    EXPECT_EQ(record["k"], i / 2);
    EXPECT_EQ(record["level"], 6);
  }
}

TEST(RunReplay, FsOptionDecimatesTheFile) {
  const std::string path = write_temp_file("hold200.csv", csv_of(static_hold(200, 12, 5)));
  const Output run = replay(path, 100);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(test::lines_of(run.out).size(), 4u);  // 2 windows of 600 samples at 100 Hz
  const Output full_rate = replay(path, 0);
  ASSERT_EQ(full_rate.code, kExitOk) << full_rate.err;
  EXPECT_EQ(test::lines_of(full_rate.out).size(), 4u);  // 2 windows of 1200 samples at 200 Hz
  const nlohmann::json last = nlohmann::json::parse(test::lines_of(run.out).back());
  EXPECT_DOUBLE_EQ(last["t"].get<double>(), 11.99);  // sample 2398 of the file
}

TEST(RunReplay, MarksArePassedThroughInTimeOrder) {
  std::string text;
  const Trace hold = static_hold(100, 12.5, 9);
  EventRecord mark;
  mark.kind = EventKind::kMark;
  const auto add_mark = [&](double t_s, const char* label) {
    mark.t_s = t_s;
    std::snprintf(mark.label.data(), mark.label.size(), "%s", label);
    encode_event(mark, &text);
  };
  add_mark(0, "before");
  for (size_t i = 0; i < hold.size(); ++i) {
    Sample sample;
    sample.t_s = hold.t_s[i];
    sample.arm[0].theta_deg = hold.theta_deg[0][i];
    encode_sample(sample, i, kFieldThetaDeg, &text);
    if (i == 599) add_mark(hold.t_s[i], "at the first window");
    if (i == 700) add_mark(hold.t_s[i], "inside the second");
  }
  add_mark(12.6, "after");
  const Output run = replay(write_temp_file("marks.ndjson", text));
  ASSERT_EQ(run.code, kExitOk) << run.err;
  std::vector<std::string> order;
  for (const std::string& line : test::lines_of(run.out)) {
    const nlohmann::json record = nlohmann::json::parse(line);
    order.push_back(
        record["type"] == "event"
            ? record["event"].get<std::string>() + " " + record["label"].get<std::string>()
            : record["type"].get<std::string>() + " " + record["arm"].get<std::string>());
  }
  // The recording has both arms in every sample: right follows left.
  EXPECT_EQ(order, (std::vector<std::string>{
                       "mark before", "mark at the first window", "window left", "window right",
                       "mark inside the second", "window left", "window right", "mark after"}));
}

TEST(RunReplay, ARecordingWithAFaultReplaysLikeOneWithoutItsFlightRecorderSamples) {
  // A 100 Hz recording of a 1 kHz loop; the copy with a fault at 5 s also has every
  // tick within 2 s of it, the fault record, the safety events and `state`.
  const Trace hold = static_hold(100, 12.5, 4);
  constexpr uint64_t kFaultTick = 5000;
  std::string plain, with_fault;
  for (size_t i = 0; i < hold.size(); ++i) {
    Sample sample;
    sample.tick = i * 10;
    sample.t_s = hold.t_s[i];
    sample.state = sample.tick < kFaultTick ? SafetyState::kEnabled : SafetyState::kFault;
    sample.arm[0].theta_deg = hold.theta_deg[0][i];
    sample.arm[1].theta_deg = hold.theta_deg[1][i];
    encode_sample(sample, i, kFieldThetaDeg, &plain);
    encode_sample(sample, i, kFieldThetaDeg | kFieldState, &with_fault);
    if (sample.tick == kFaultTick) {
      encode_fault({FaultCode::kSensorJump, FaultSource::kAngle, 1, kFaultTick, 5, 900, Reaction::kHold},
                   &with_fault);
      EventRecord refused;
      refused.kind = EventKind::kEnableRefused;
      refused.t_s = 5;
      std::snprintf(refused.label.data(), refused.label.size(), "fault latched");
      encode_event(refused, &with_fault);
    }
    for (uint64_t tick = sample.tick + 1; tick < sample.tick + 10; ++tick) {
      if (tick + 2000 < kFaultTick || tick > kFaultTick + 2000) continue;
      Sample extra = sample;
      extra.tick = tick;
      extra.t_s = static_cast<double>(tick) / 1000;
      extra.arm[0].theta_deg = 20;  // would pull a window's level down if it were used
      encode_sample(extra, i, kFieldThetaDeg | kFieldState, &with_fault, /*recorder=*/true);
    }
  }
  const Output expected = replay(write_temp_file("no_fault.ndjson", plain));
  ASSERT_EQ(expected.code, kExitOk) << expected.err;
  const Output run = replay(write_temp_file("fault.ndjson", with_fault));
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.err, "");
  EXPECT_EQ(test::lines_of(run.out).size(), 4u);
  EXPECT_EQ(run.out, expected.out);
}

TEST(RunReplay, GapsInTimeAreWarnedAbout) {
  Trace trace = static_hold(100, 12, 2);
  for (size_t i = 300; i < trace.size(); ++i) trace.t_s[i] += 0.5;
  for (size_t i = 900; i < trace.size(); ++i) trace.t_s[i] += 0.25;
  const std::string path = write_temp_file("gaps.csv", csv_of(trace));
  const Output run = replay(path);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_EQ(run.err, path +
                         ": warning: 2 gaps in t (the longest 0.51 s after t = 2.99 s); "
                         "windows count samples, so they span the gaps\n");
}

TEST(RunReplay, FailedWriteGivesIoErr) {
  std::ostringstream out, err;
  out.setstate(std::ios::badbit);
  const std::string path = write_temp_file("write.csv", csv_of(static_hold(100, 6, 8)));
  EXPECT_EQ(run_replay(paper_config(), {path, 0}, out, err), kExitIoErr);
  EXPECT_EQ(err.str(), "replay: cannot write the output\n");
}

TEST(RunReplay, ErrorsGiveTheirExitCodeAndOneLine) {
  const std::string hold = write_temp_file("hold_errors.csv", csv_of(static_hold(100, 7, 4)));
  const std::string single = write_temp_file("single.csv", "t,theta_deg\n0,90\n");
  const std::string bad = write_temp_file("bad_row.csv", "t,theta_deg\n0,90\n0.01,x\n");
  const std::string missing = test::temp_path("no_such.csv");
  AdaptiveConfig inverted = paper_config();
  inverted.sigma_min_deg = 60;
  AdaptiveConfig odd_window = paper_config();
  odd_window.fs_Hz = 80;  // 10 samples per window at 80 Hz, 12.5 at the file's 100 Hz
  odd_window.window_s = 0.125;
  struct Case {
    const char* name;
    std::string path;
    double fs_Hz;
    AdaptiveConfig config;
    int code;
    std::string err_prefix;
  };
  const Case cases[] = {
      {"missing file", missing, 0, paper_config(), kExitNoInput, missing + ": cannot open: "},
      {"bad row", bad, 0, paper_config(), kExitDataErr, bad + ":3: column 'theta_deg': 'x'"},
      {"fs not a divisor", hold, 30, paper_config(), kExitDataErr,
       hold + ": --fs 30 Hz does not divide the file's rate of 100 Hz"},
      {"fs above the file's", hold, 1000, paper_config(), kExitDataErr,
       hold + ": --fs 1000 Hz is higher than"},
      {"negative fs", hold, -5, paper_config(), kExitUsage, "replay: --fs -5: must be a rate"},
      {"one sample", single, 0, paper_config(), kExitDataErr, single + ": 1 sample"},
      {"invalid config", hold, 0, inverted, kExitConfig, "algo.sigma_min_deg"},
      {"window not whole at the file's rate", hold, 0, odd_window, kExitDataErr,
       hold + ": at 100 Hz: "},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Output run = replay(c.path, c.fs_Hz, c.config);
    EXPECT_EQ(run.code, c.code);
    EXPECT_EQ(run.out, "");
    EXPECT_EQ(run.err.rfind(c.err_prefix, 0), 0u) << run.err;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << run.err;
  }
}

}  // namespace
}  // namespace exo
