#include "scripts/bench/replay_bench.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "src/offline/trace_reader.hpp"

namespace exo::bench {
namespace {

using ::testing::HasSubstr;

/// A file name of this test process in the test framework's temporary directory.
std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "bench_" + std::to_string(getpid()) + "_" + name;
}

TEST(MakeTrace, HasDurationTimesRateSamplesOnAFixedGridForBothArms) {
  const Trace trace = make_trace(2.5, 100, 7);
  ASSERT_EQ(trace.size(), 250u);
  for (size_t i = 0; i < trace.size(); ++i) EXPECT_DOUBLE_EQ(trace.t_s[i], static_cast<double>(i) / 100) << i;
  EXPECT_EQ(trace.theta_deg[0].size(), 250u);
  EXPECT_EQ(trace.theta_deg[1].size(), 250u);
  EXPECT_TRUE(trace.theta_dot_dps[0].empty());
  EXPECT_TRUE(trace.theta_dot_dps[1].empty());
  EXPECT_NE(trace.theta_deg[0], trace.theta_deg[1]);  // a different period per arm
}

TEST(MakeTrace, IsTheSameForTheSameSeedAndDiffersForAnother) {
  EXPECT_EQ(make_trace(1, 100, 3).theta_deg[0], make_trace(1, 100, 3).theta_deg[0]);
  EXPECT_NE(make_trace(1, 100, 3).theta_deg[0], make_trace(1, 100, 4).theta_deg[0]);
}

TEST(WriteCsv, WritesATraceTheReplayReadsBackExactly) {
  const Trace trace = make_trace(3, 100, 11);
  const std::string path = temp_path("trace.csv");
  ASSERT_EQ(write_csv(trace, path), "");
  const TraceResult read = read_trace(path);
  std::remove(path.c_str());
  ASSERT_TRUE(read.ok()) << read.error.message;
  EXPECT_EQ(read.trace.t_s, trace.t_s);
  EXPECT_EQ(read.trace.theta_deg[0], trace.theta_deg[0]);
  EXPECT_EQ(read.trace.theta_deg[1], trace.theta_deg[1]);
}

TEST(WriteCsv, SaysWhichFileItCouldNotOpen) {
  const std::string path = temp_path("no-such-folder") + "/trace.csv";
  EXPECT_THAT(write_csv(make_trace(0.1, 100, 1), path), HasSubstr(path + ": cannot open"));
}

}  // namespace
}  // namespace exo::bench
