#include "scripts/bench/encoder_bench.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "src/telemetry/ndjson_encoder.hpp"

namespace exo::bench {
namespace {

using ::testing::HasSubstr;

/// Scalars (numbers, strings, booleans) in a JSON value, members of objects included.
int scalars_in(const nlohmann::json& value) {
  if (!value.is_structured()) return 1;
  int count = 0;
  for (const auto& member : value) count += scalars_in(member);
  return count;
}

TEST(CheckRoundTrip, FindsBothEncodingsExactOnTheBenchmarksSamples) {
  EXPECT_EQ(check_round_trip(make_samples(500, 1)), "");
  EXPECT_EQ(check_round_trip(make_samples(500, 99)), "");
}

TEST(CheckRoundTrip, ReportsAValueThatDoesNotComeBack) {
  std::vector<Sample> samples = make_samples(3, 1);
  samples[2].arm[1].tau_Nm = std::nan("");  // written as null by both encoders
  EXPECT_THAT(check_round_trip(samples), HasSubstr("tau_Nm differs"));
}

TEST(MakeSamples, IsTheSameForTheSameSeedAndDiffersForAnother) {
  const std::vector<Sample> a = make_samples(4, 5), b = make_samples(4, 5), c = make_samples(4, 6);
  ASSERT_EQ(a.size(), 4u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_s, b[i].t_s);
    EXPECT_EQ(a[i].arm[0].theta_deg, b[i].arm[0].theta_deg);
    EXPECT_EQ(a[i].arm[1].effort_Nm, b[i].arm[1].effort_Nm);
  }
  EXPECT_NE(a[0].arm[0].theta_deg, c[0].arm[0].theta_deg);
}

TEST(SampleRecordValues, CountsEveryScalarOfAnEncodedHpulseSampleRecord) {
  std::string line;
  encode_sample(make_samples(1, 1).front(), 0, kHpulseSampleFields, &line);
  const nlohmann::json record = nlohmann::json::parse(line);
  EXPECT_EQ(sample_record_values(), scalars_in(record));
}

}  // namespace
}  // namespace exo::bench
