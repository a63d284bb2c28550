#include "src/telemetry/recording_header.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "src/telemetry/ndjson_encoder.hpp"

namespace exo {
namespace {

using nlohmann::json;

TEST(RecordingHeader, CarriesTheProvenanceOfARecording) {
  Profile profile;
  profile.device = "hpulse";
  profile.source = "profiles/hpulse.json";
  profile.params["algo.window_s"].value = 6;
  profile.params["loop.rate_Hz"].value = 1000;
  profile.tables["spring.shape"].x = {0, 90, 180};
  profile.tables["spring.shape"].y = {0, 1, 0.25};
  RecordingHeader header;
  header.t_s = 2.5;
  header.version = "0.1.0";
  header.device = "hpulse";
  header.loop_rate_Hz = 1000;
  header.rate_Hz = 100;
  header.fields = kFieldTauNm | kFieldThetaDeg | kFieldState;
  header.recorder_before_s = 2;
  header.recorder_after_s = 1.5;
  header.profile = &profile;
  header.profile_sha256 = std::string(64, 'a');
  header.calibration = {{"left.theta_offset_deg", -1.25}, {"right.theta_offset_deg", 0.5}};
  header.protocol_path = "scripts/protocols/session1.exo";
  header.protocol_sha256 = std::string(64, 'b');
  header.seed = 18446744073709551615u;
  header.subject = "S\"07";
  header.start_wall_time = "2024-06-11T09:30:00Z";

  const std::string line = encode_header(header);
  EXPECT_EQ(line.find('\n'), line.size() - 1);
  const json parsed = json::parse(line);
  EXPECT_EQ(parsed["type"], "header");
  EXPECT_EQ(parsed["v"], kTelemetrySchemaVersion);
  EXPECT_EQ(parsed["t"], 2.5);
  EXPECT_EQ(parsed["program"], "exoctl");
  EXPECT_EQ(parsed["version"], "0.1.0");
  EXPECT_EQ(parsed["device"], "hpulse");
  EXPECT_EQ(parsed["loop_rate_Hz"], 1000);
  EXPECT_EQ(parsed["rate_Hz"], 100);
  EXPECT_EQ(parsed["flight_recorder"], json::parse(R"({"before_s":2,"after_s":1.5})"));
  EXPECT_EQ(parsed["fields"], json::array({"theta_deg", "tau_Nm", "state"}));
  EXPECT_EQ(parsed["seed"].get<uint64_t>(), header.seed);
  EXPECT_EQ(parsed["subject"], "S\"07");
  EXPECT_EQ(parsed["start_wall_time"], "2024-06-11T09:30:00Z");
  EXPECT_EQ(parsed["profile_path"], "profiles/hpulse.json");
  EXPECT_EQ(parsed["profile_sha256"], std::string(64, 'a'));
  EXPECT_EQ(parsed["profile"]["params"], json::parse(R"({"algo.window_s":6,"loop.rate_Hz":1000})"));
  EXPECT_EQ(parsed["profile"]["tables"]["spring.shape"]["x"], json::array({0, 90, 180}));
  EXPECT_EQ(parsed["profile"]["tables"]["spring.shape"]["y"], json::array({0, 1, 0.25}));
  EXPECT_EQ(parsed["calibration"],
            json::parse(R"({"left.theta_offset_deg":-1.25,"right.theta_offset_deg":0.5})"));
  EXPECT_EQ(parsed["protocol_path"], "scripts/protocols/session1.exo");
  EXPECT_EQ(parsed["protocol_sha256"], std::string(64, 'b'));
}

TEST(RecordingHeader, WritesNullForWhatIsNotKnown) {
  const json parsed = json::parse(encode_header(RecordingHeader{}));
  for (const char* key : {"version", "device", "flight_recorder", "subject", "start_wall_time",
                          "profile_path", "profile_sha256", "profile", "protocol_path", "protocol_sha256"}) {
    SCOPED_TRACE(key);
    ASSERT_TRUE(parsed.contains(key));
    EXPECT_TRUE(parsed[key].is_null());
  }
  EXPECT_EQ(parsed["fields"], json::array());
  EXPECT_EQ(parsed["calibration"], json::object());
}

}  // namespace
}  // namespace exo
