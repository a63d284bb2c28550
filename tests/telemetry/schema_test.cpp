#include "src/telemetry/schema.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "src/telemetry/ndjson_encoder.hpp"
#include "src/telemetry/recording_header.hpp"

namespace exo {
namespace {

using nlohmann::json;

const json& schema() {
  static const json parsed = json::parse(telemetry_schema_json());
  return parsed;
}

const json* record_doc(const std::string& type) {
  for (const json& record : schema()["records"]) {
    if (record["type"] == type) return &record;
  }
  return nullptr;
}

const json* field_doc(const json& fields, const std::string& name) {
  for (const json& field : fields) {
    if (field["name"] == name) return &field;
  }
  return nullptr;
}

/// Every member of `record` (recursively into documented objects) is documented.
void expect_documented(const json& record, const json& fields) {
  for (const auto& item : record.items()) {
    SCOPED_TRACE(item.key());
    const json* doc = field_doc(fields, item.key());
    ASSERT_NE(doc, nullptr) << "undocumented field";
    if (item.value().is_null()) {
      EXPECT_TRUE((*doc)["nullable"].get<bool>());
      continue;
    }
    if (doc->contains("values")) {
      const json& values = (*doc)["values"];
      const json elements = item.value().is_array() ? item.value() : json::array({item.value()});
      for (const json& element : elements) {
        EXPECT_NE(std::find(values.begin(), values.end(), element), values.end()) << element;
      }
    }
    if (doc->contains("fields")) expect_documented(item.value(), (*doc)["fields"]);
  }
}

TEST(TelemetrySchema, IsOneLineOfJson) {
  const std::string text = telemetry_schema_json();
  EXPECT_EQ(text.find('\n'), text.size() - 1);
  EXPECT_EQ(schema()["type"], "schema");
  EXPECT_EQ(schema()["v"], kTelemetrySchemaVersion);
  EXPECT_EQ(schema()["device"], "hpulse");
}

TEST(TelemetrySchema, DescribesEveryRecordTypeAndEachFieldFully) {
  for (const char* type : {"header", "sample", "window", "event", "fault", "drops", "end"}) {
    SCOPED_TRACE(type);
    const json* record = record_doc(type);
    ASSERT_NE(record, nullptr);
    EXPECT_FALSE((*record)["meaning"].get<std::string>().empty());
    ASSERT_FALSE((*record)["fields"].empty());
    for (const json& field : (*record)["fields"]) {
      SCOPED_TRACE(field.dump());
      EXPECT_TRUE(field["name"].is_string());
      EXPECT_TRUE(field["type"].is_string());
      EXPECT_TRUE(field["unit"].is_string() || field["unit"].is_null());
      EXPECT_TRUE(field["nullable"].is_boolean());
      EXPECT_FALSE(field["meaning"].get<std::string>().empty());
    }
    EXPECT_EQ((*record)["fields"][0]["name"], "type");
    EXPECT_EQ((*record)["fields"][0]["values"], json::array({type}));
  }
  EXPECT_EQ(schema()["records"].size(), 7u);
}

TEST(TelemetrySchema, ArmFieldsAreTheSelectableSampleFieldsInOrder) {
  const json* sample = record_doc("sample");
  ASSERT_NE(sample, nullptr);
  for (const char* arm : {"left", "right"}) {
    SCOPED_TRACE(arm);
    const json* doc = field_doc((*sample)["fields"], arm);
    ASSERT_NE(doc, nullptr);
    std::vector<std::string> names;
    for (const json& field : (*doc)["fields"]) names.push_back(field["name"]);
    std::vector<std::string> expected;
    for (uint32_t bit = 1; bit & kArmSampleFields; bit <<= 1) {
      expected.emplace_back(sample_field_name(bit));
    }
    EXPECT_EQ(names, expected);
  }
  ASSERT_NE(field_doc((*sample)["fields"], "state"), nullptr);
}

TEST(TelemetrySchema, DocumentsEveryFieldTheEncodersWrite) {
  Sample sample;
  sample.arm[0].theta_deg = std::numeric_limits<double>::quiet_NaN();
  sample.arm[1].effort_Nm = std::numeric_limits<double>::quiet_NaN();
  WindowRecord window;
  std::vector<std::string> lines(1);
  encode_sample(sample, 0, kEverySampleField, &lines.back());
  for (SafetyState state : {SafetyState::kDisabled, SafetyState::kEnabled, SafetyState::kStopping,
                            SafetyState::kFault, SafetyState::kHoming}) {
    Sample with_state;
    with_state.state = state;
    lines.emplace_back();
    encode_sample(with_state, 3, kEverySampleField, &lines.back(), /*recorder=*/true);
  }
  lines.emplace_back();
  encode_window(window, &lines.back());
  for (int code = 1; code < static_cast<int>(FaultCode::kCount); ++code) {
    FaultRecord fault;
    fault.code = static_cast<FaultCode>(code);
    fault.source = static_cast<FaultSource>(code % (static_cast<int>(FaultSource::kLoop) + 1));
    fault.arm = code % 3 - 1;
    fault.reaction = static_cast<Reaction>(code % 3);
    fault.value = code % 2 == 0 ? std::numeric_limits<double>::quiet_NaN() : 1.5;
    lines.emplace_back();
    encode_fault(fault, &lines.back());
  }
  for (EventKind kind : {EventKind::kEnable, EventKind::kFeedForward, EventKind::kCalibration, EventKind::kMark,
                         EventKind::kMode, EventKind::kLevel, EventKind::kParam, EventKind::kTrialStart,
                         EventKind::kTrialEnd, EventKind::kProtocol, EventKind::kClear,
                         EventKind::kSafeStop, EventKind::kEnableRefused}) {
    EventRecord event;
    event.kind = kind;
    lines.emplace_back();
    encode_event(event, &lines.back());
  }
  for (ProtocolState state :
       {ProtocolState::kStart, ProtocolState::kEnd, ProtocolState::kAbort, ProtocolState::kInterrupt}) {
    EventRecord event;
    event.kind = EventKind::kProtocol;
    event.value = static_cast<double>(state);
    event.trial.load_kg = std::numeric_limits<double>::quiet_NaN();
    lines.emplace_back();
    encode_event(event, &lines.back());
  }
  for (HomeState state : {HomeState::kStart, HomeState::kDone, HomeState::kFailed}) {
    EventRecord event;
    event.kind = EventKind::kHome;
    event.value = static_cast<double>(state);
    lines.emplace_back();
    encode_event(event, &lines.back());
  }
  for (double worn : {0.0, 1.0}) {
    EventRecord event;
    event.kind = EventKind::kWorn;
    event.value = worn;
    lines.emplace_back();
    encode_event(event, &lines.back());
  }
  EventRecord trial;
  trial.kind = EventKind::kTrialEnd;
  trial.trial.seconds = std::numeric_limits<double>::quiet_NaN();
  lines.emplace_back();
  encode_event(trial, &lines.back());
  lines.emplace_back();
  encode_drops(1, 2, 3, &lines.back());
  lines.emplace_back();
  encode_end(1, EndReason::kStreamStopped, 2, 3, &lines.back());
  RecordingHeader header;
  header.fields = kEverySampleField;
  header.calibration = {{"theta_offset_deg", 1.5}};
  lines.push_back(encode_header(header));
  header.recorder_before_s = 2;
  header.recorder_after_s = 2;
  lines.push_back(encode_header(header));
  for (const std::string& line : lines) {
    SCOPED_TRACE(line);
    const json record = json::parse(line);
    const json* doc = record_doc(record["type"]);
    ASSERT_NE(doc, nullptr);
    expect_documented(record, (*doc)["fields"]);
  }
}

}  // namespace
}  // namespace exo
