// scripts/plot.py on a small recording: three non-empty PNG files named after it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>

#include "tests/e2e/exoctl_runner.hpp"
#include "tests/offline/recording_fixture.hpp"

namespace exo::testing {
namespace {

using exo::test::FixtureTrial;
using exo::test::num;
using exo::test::trial_event;

/// Runs `/usr/bin/python3 scripts/plot.py ARGS` in `dir` (Debian's python, which has
/// python3-matplotlib, whatever `python3` the PATH finds first).
RunResult run_plot(const ScratchDir& dir, const std::vector<std::string>& args) {
  return run_in_dir(dir, "/usr/bin/python3 " + shell_quote(std::string(EXO_SOURCE_DIR) + "/scripts/plot.py"), args);
}

/// Fails the test with the fix when matplotlib is missing (exit 69).
void require_matplotlib(const RunResult& run) {
  ASSERT_NE(run.exit_code, 69) << "python3-matplotlib is missing (scripts/setup.sh installs "
                                  "it): "
                               << run.err;
}

/// A sample with both arms at `angle_deg`, the spring at `level` and `effort_Nm`.
std::string sample(double t, double angle_deg, int level, double effort_Nm) {
  const std::string arm = R"({"theta_deg":)" + num(angle_deg) +
                          R"(,"theta_dot_dps":0,"level_cmd":0,"level":)" + std::to_string(level) +
                          R"(,"spring_mm":0,"tau_Nm":1,"effort_Nm":)" + num(effort_Nm) + "}";
  return R"({"type":"sample","v":1,"t":)" + num(t) + R"(,"seq":0,"mode":"adaptive","left":)" +
         arm + R"(,"right":)" + arm + "}\n";
}

std::string window(const char* arm, double t, int level) {
  return R"({"type":"window","arm":")" + std::string(arm) + R"(","k":0,"t":)" + num(t) +
         R"(,"gamma_deg":90,"sigma_deg":1,"delta_deg":2,"v":0.1,"x_stat":5.5,"w_stat":1,)"
         R"("x_dyn":0.6,"w_dyn":0.02,"A":5.49,"level":)" +
         std::to_string(level) + "}\n";
}

/// Two conditions × tasks A and F, 12 s each at 50 Hz, with windows every 6 s.
std::string recording() {
  std::string text = R"({"type":"header","v":1,"program":"exoctl","device":"hpulse"})" "\n";
  double t = 0;
  int index = 0;
  for (const char* condition : {"NO EXO", "EXO-Adaptive"}) {
    for (const char* task : {"F", "A"}) {
      const bool overhead = std::string(task) == "F";
      FixtureTrial trial{++index, 4, "S01", condition, task, 0};
      text += trial_event("trial_start", trial, t);
      for (int i = 1; i <= 600; ++i) {
        const double angle = overhead ? 90 + 2 * std::sin(i * 0.05) : 40 + 30 * std::sin(i * 0.2);
        text += sample(t += 0.02, angle, overhead ? 6 : 0, std::string(condition) == "NO EXO" ? 4 : 2);
        if (i % 300 == 0) {
          text += window("left", t, overhead ? 6 : 0);
          text += window("right", t, overhead ? 5 : 0);
        }
      }
      text += trial_event("trial_end", trial, t);
    }
  }
  return text;
}

void expect_png(const std::filesystem::path& path) {
  SCOPED_TRACE(path.string());
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  EXPECT_EQ(read_file(path).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(PlotE2e, SmallRecordingGivesThreeNonEmptyPngsNamedAfterIt) {
  ScratchDir dir;
  write_file(dir / "session.ndjson", recording());
  std::filesystem::create_directory(dir / "figures");
  const RunResult run = run_plot(dir, {"session.ndjson", "--out", "figures"});
  require_matplotlib(run);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.err, "");
  for (const char* name : {"panel", "levels", "effort"}) {
    expect_png(dir / "figures" / ("session-" + std::string(name) + ".png"));
  }
  EXPECT_EQ(run.out,
            "figures/session-panel.png\nfigures/session-levels.png\nfigures/session-effort.png\n");
}

TEST(PlotE2e, RecordingWithoutTrialsGivesThePanelAndSaysWhatItSkipped) {
  ScratchDir dir;
  std::string text;
  for (int i = 1; i <= 400; ++i) text += sample(i * 0.01, 45, 0, 1);
  text += window("left", 4, 2);
  write_file(dir / "free.ndjson", text);
  const RunResult run = run_plot(dir, {"free.ndjson"});
  require_matplotlib(run);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  expect_png(dir / "free-panel.png");
  EXPECT_FALSE(std::filesystem::exists(dir / "free-levels.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "free-effort.png"));
  EXPECT_NE(run.err.find("free-levels.png skipped"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("free-effort.png skipped"), std::string::npos) << run.err;
}

TEST(PlotE2e, MalformedLineAndMissingFileGiveTheirExitCodes) {
  ScratchDir dir;
  write_file(dir / "bad.ndjson", sample(0.01, 45, 0, 1) + "{\"type\":\"sample\",\n");
  const RunResult bad = run_plot(dir, {"bad.ndjson"});
  require_matplotlib(bad);
  EXPECT_EQ(bad.exit_code, 65);
  EXPECT_EQ(bad.err.rfind("bad.ndjson:2: invalid JSON", 0), 0u) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad-panel.png"));

  const RunResult missing = run_plot(dir, {"none.ndjson"});
  EXPECT_EQ(missing.exit_code, 66);
  EXPECT_EQ(missing.err, "none.ndjson: cannot open: No such file or directory\n");
}

}  // namespace
}  // namespace exo::testing
