#include "src/telemetry/flight_recorder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "src/telemetry/ndjson_encoder.hpp"

namespace exo {
namespace {

using nlohmann::json;

constexpr double kLoopRate_Hz = 1000;
constexpr uint64_t kDivisor = 10;

Sample sample_at(uint64_t tick) {
  Sample sample;
  sample.tick = tick;
  sample.t_s = static_cast<double>(tick) / kLoopRate_Hz;
  sample.arm[0].theta_deg = static_cast<double>(tick % 180);
  return sample;
}

/// What a recorder released, line by line.
struct Released {
  std::string text;
  uint64_t lines = 0;
  uint64_t samples = 0;

  RecorderOutput output() { return {&text, 0, 0}; }
  void add(const RecorderOutput& out) {
    lines += out.lines;
    samples += out.samples;
  }
  std::vector<json> records() const {
    std::vector<json> parsed;
    std::istringstream stream(text);
    for (std::string line; std::getline(stream, line);) parsed.push_back(json::parse(line));
    return parsed;
  }
  /// Ticks of the sample records, from their t.
  std::vector<uint64_t> sample_ticks() const {
    std::vector<uint64_t> ticks;
    for (const json& record : records()) {
      if (record["type"] == "sample") ticks.push_back(std::llround(record["t"].get<double>() * kLoopRate_Hz));
    }
    return ticks;
  }
};

class FlightRecorderTest : public testing::Test {
 protected:
  void feed(uint64_t first_tick, uint64_t end_tick) {
    for (uint64_t tick = first_tick; tick < end_tick; ++tick) {
      RecorderOutput out = released_.output();
      recorder_.sample(sample_at(tick), &out);
      released_.add(out);
    }
  }
  void release_all() {
    RecorderOutput out = released_.output();
    recorder_.release_all(&out);
    released_.add(out);
  }
  /// Ticks in [first, end) on the grid, or within [fault − before, fault + after] of a fault.
  static std::vector<uint64_t> expected_ticks(uint64_t first, uint64_t end, std::vector<uint64_t> faults) {
    std::vector<uint64_t> ticks;
    for (uint64_t tick = first; tick < end; ++tick) {
      bool near = false;
      for (uint64_t fault : faults) near = near || (tick + kBefore >= fault && tick <= fault + kAfter);
      if (tick % kDivisor == 0 || near) ticks.push_back(tick);
    }
    return ticks;
  }

  static constexpr uint64_t kBefore = 20;
  static constexpr uint64_t kAfter = 30;
  FlightRecorder recorder_{kDivisor, kFieldThetaDeg | kFieldState, kBefore, kAfter};
  Released released_;
};

TEST_F(FlightRecorderTest, WithoutAFaultOnlyTheGridSamplesAreWrittenWithTheirSeq) {
  feed(0, 200);
  release_all();
  EXPECT_EQ(released_.sample_ticks(), expected_ticks(0, 200, {}));
  for (const json& record : released_.records()) {
    EXPECT_EQ(record["seq"].get<uint64_t>() * kDivisor,
              static_cast<uint64_t>(std::llround(record["t"].get<double>() * kLoopRate_Hz)));
    EXPECT_FALSE(record.contains("recorder"));
  }
  EXPECT_EQ(released_.samples, 20u);
  EXPECT_EQ(released_.lines, 20u);
}

TEST_F(FlightRecorderTest, AFaultGetsEverySampleFromBeforeToAfterItsTickMarkedOffTheGrid) {
  feed(0, 101);
  recorder_.fault(100);  // the fault record follows its tick's sample
  feed(101, 300);
  release_all();
  const std::vector<uint64_t> expected = expected_ticks(0, 300, {100});
  EXPECT_EQ(released_.sample_ticks(), expected);
  EXPECT_EQ(expected.front(), 0u);
  EXPECT_EQ(std::count_if(expected.begin(), expected.end(), [](uint64_t t) { return t >= 80 && t <= 130; }), 51);
  for (const json& record : released_.records()) {
    const auto tick = static_cast<uint64_t>(std::llround(record["t"].get<double>() * kLoopRate_Hz));
    SCOPED_TRACE(tick);
    EXPECT_EQ(record["seq"].get<uint64_t>(), tick / kDivisor);
    EXPECT_EQ(record.contains("recorder"), tick % kDivisor != 0);
    if (record.contains("recorder")) {
      EXPECT_EQ(record["recorder"], true);
    }
  }
  EXPECT_EQ(released_.samples, expected.size());
}

TEST_F(FlightRecorderTest, AFaultRecordAheadOfItsTicksSampleGetsTheSameWindow) {
  feed(0, 100);
  recorder_.fault(100);
  feed(100, 300);
  release_all();
  EXPECT_EQ(released_.sample_ticks(), expected_ticks(0, 300, {100}));
}

TEST_F(FlightRecorderTest, CloseFaultsShareOneWindowAndDistantFaultsGetTheirOwn) {
  feed(0, 101);
  recorder_.fault(100);
  feed(101, 141);
  recorder_.fault(140);  // overlaps the first window
  feed(141, 401);
  recorder_.fault(400);
  feed(401, 600);
  release_all();
  EXPECT_EQ(released_.sample_ticks(), expected_ticks(0, 600, {100, 140, 400}));
}

TEST_F(FlightRecorderTest, AFaultNearTheStartReachesBackOnlyToTheFirstSample) {
  feed(0, 6);
  recorder_.fault(5);
  feed(6, 100);
  release_all();
  EXPECT_EQ(released_.sample_ticks(), expected_ticks(0, 100, {5}));
}

TEST_F(FlightRecorderTest, HoldsOnlyTheLastBeforeTicksOfSamples) {
  feed(0, 1000);
  EXPECT_EQ(recorder_.held(), kBefore + 1);
  EXPECT_EQ(released_.sample_ticks().back(), 970u);  // 979 and later are still held
  release_all();
  EXPECT_EQ(recorder_.held(), 0u);
  EXPECT_EQ(released_.sample_ticks().back(), 990u);
}

TEST_F(FlightRecorderTest, ReleasingInTheMiddleOfTheAfterWindowWritesEverythingHeld) {
  feed(0, 101);
  recorder_.fault(100);
  feed(101, 115);
  release_all();
  EXPECT_EQ(released_.sample_ticks(), expected_ticks(0, 115, {100}));
  EXPECT_EQ(released_.sample_ticks().back(), 114u);
}

TEST_F(FlightRecorderTest, OtherLinesKeepTheirPlaceBetweenTheSamples) {
  EXPECT_EQ(recorder_.line(), nullptr);  // nothing held: written directly
  feed(0, 45);
  std::string* mark = recorder_.line();
  ASSERT_NE(mark, nullptr);
  *mark = R"({"type":"event","t":0.0445,"event":"mark","label":"a"})" "\n";
  feed(45, 46);
  recorder_.fault(45);
  std::string* fault = recorder_.line();
  ASSERT_NE(fault, nullptr);
  *fault = R"({"type":"fault","t":0.045})" "\n";
  feed(46, 200);
  release_all();
  std::vector<std::string> order;
  double last_t = -1;
  for (const json& record : released_.records()) {
    const double t = record["t"];
    EXPECT_GE(t, last_t) << record;
    last_t = t;
    if (record["type"] != "sample") order.push_back(record["type"].get<std::string>() + "@" + record["t"].dump());
  }
  EXPECT_EQ(order, (std::vector<std::string>{"event@0.0445", "fault@0.045"}));
  EXPECT_EQ(released_.lines, released_.samples + 2);
}

}  // namespace
}  // namespace exo
