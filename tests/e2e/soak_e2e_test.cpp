// `exoctl soak`: short campaigns through the real program, the report's last line
// parsed as a script would.
#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <string>

#include "tests/e2e/exoctl_runner.hpp"

namespace exo::testing {
namespace {

/// The key=value pairs of the report's last line (`soak: hours=... ...`).
std::map<std::string, double> summary_of(const std::string& out) {
  const size_t start = out.rfind("soak: hours=");
  EXPECT_NE(start, std::string::npos) << out;
  std::map<std::string, double> values;
  if (start == std::string::npos) return values;
  std::istringstream line(out.substr(start + 6));
  std::string pair;
  while (line >> pair) {
    const size_t eq = pair.find('=');
    if (eq != std::string::npos) values[pair.substr(0, eq)] = std::stod(pair.substr(eq + 1));
  }
  return values;
}

TEST(SoakE2e, ANominalSoakTripsNothing) {
  for (const char* device : {"hpulse", "flexos"}) {
    SCOPED_TRACE(device);
    ScratchDir dir;
    const RunResult run = run_exoctl(dir, {"soak", "--device", device, "--hours", "0.05", "--seed", "4"});
    EXPECT_EQ(run.exit_code, 0) << run.err;
    const std::map<std::string, double> s = summary_of(run.out);
    EXPECT_NEAR(s.at("hours"), 0.05, 1e-3);
    EXPECT_EQ(s.at("injections"), 0);
    EXPECT_EQ(s.at("violations"), 0);
    EXPECT_EQ(s.at("false_trips"), 0);
  }
}

TEST(SoakE2e, ARandomInjectionSoakDetectsFaultsWithoutViolations) {
  for (const char* device : {"hpulse", "flexos"}) {
    SCOPED_TRACE(device);
    ScratchDir dir;
    const RunResult run =
        run_exoctl(dir, {"soak", "--device", device, "--hours", "0.1", "--seed", "9", "--inject", "random"});
    EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
    const std::map<std::string, double> s = summary_of(run.out);
    EXPECT_GT(s.at("injections"), 20);
    EXPECT_EQ(s.at("violations"), 0) << run.out << run.err;
    EXPECT_EQ(s.at("false_trips"), 0) << run.out << run.err;
    EXPECT_GT(s.at("max_detect_cycles"), 0);
    EXPECT_LE(s.at("max_safe_ms"), 250);
    EXPECT_NE(run.out.find("imu_nan"), std::string::npos);
  }
}

TEST(SoakE2e, BadOptionsAreUsageErrors) {
  ScratchDir dir;
  EXPECT_EQ(run_exoctl(dir, {"soak", "--hours", "-1"}).exit_code, 64);
  EXPECT_EQ(run_exoctl(dir, {"soak", "--inject", "sometimes"}).exit_code, 64);
  EXPECT_EQ(run_exoctl(dir, {"soak", "--device", "exo9"}).exit_code, 64);
}

}  // namespace
}  // namespace exo::testing
