#include "src/offline/ndjson_record.hpp"

#include <gtest/gtest.h>

#include <string>

#include "src/telemetry/ndjson_encoder.hpp"

namespace exo {
namespace {

using Kind = JsonField::Kind;

void expect_same(const JsonField& fast, const JsonField& reference, const char* name) {
  SCOPED_TRACE(name);
  EXPECT_EQ(fast.kind, reference.kind);
  EXPECT_EQ(fast.number, reference.number);
  EXPECT_EQ(fast.text, reference.text);
}

void expect_same(const RecordFields& fast, const RecordFields& reference) {
  expect_same(fast.type, reference.type, "type");
  expect_same(fast.t, reference.t, "t");
  expect_same(fast.event, reference.event, "event");
  expect_same(fast.label, reference.label, "label");
  expect_same(fast.arm, reference.arm, "arm");
  expect_same(fast.level, reference.level, "level");
  expect_same(fast.trial, reference.trial, "trial");
  expect_same(fast.trials, reference.trials, "trials");
  expect_same(fast.subject, reference.subject, "subject");
  expect_same(fast.condition, reference.condition, "condition");
  expect_same(fast.task, reference.task, "task");
  expect_same(fast.load_kg, reference.load_kg, "load_kg");
  expect_same(fast.seconds, reference.seconds, "seconds");
  expect_same(fast.state, reference.state, "state");
  expect_same(fast.tick, reference.tick, "tick");
  expect_same(fast.code, reference.code, "code");
  expect_same(fast.sensor, reference.sensor, "sensor");
  expect_same(fast.value, reference.value, "value");
  expect_same(fast.reaction, reference.reaction, "reaction");
  expect_same(fast.recorder, reference.recorder, "recorder");
  for (size_t a = 0; a < fast.arms.size(); ++a) {
    SCOPED_TRACE(a == 0 ? "left" : "right");
    const ArmFields& f = fast.arms[a];
    const ArmFields& r = reference.arms[a];
    EXPECT_EQ(f.kind, r.kind);
    expect_same(f.theta_deg, r.theta_deg, "theta_deg");
    expect_same(f.theta_dot_dps, r.theta_dot_dps, "theta_dot_dps");
    expect_same(f.level, r.level, "arm level");
    expect_same(f.tau_Nm, r.tau_Nm, "tau_Nm");
    expect_same(f.tau_des_Nm, r.tau_des_Nm, "tau_des_Nm");
    expect_same(f.tau_j_Nm, r.tau_j_Nm, "tau_j_Nm");
    expect_same(f.effort_Nm, r.effort_Nm, "effort_Nm");
  }
}

std::string encoded_sample() {
  Sample sample;
  sample.t_s = 1234.567;
  sample.arm[0].theta_deg = 87.123456789012345;
  sample.arm[0].theta_dot_dps = -1e-7;
  sample.arm[1].theta_deg = 0.1 + 0.2;
  sample.arm[1].theta_dot_dps = 3e300;
  std::string line;
  encode_sample(sample, 42, kHpulseSampleFields, &line);
  line.pop_back();  // '\n'
  return line;
}

TEST(ParseRecord, FastPathTakesTheEncodersLinesAndAgreesWithNlohmann) {
  struct Case {
    std::string line;
    bool fast;  // within the fast path's subset
  };
  const Case cases[] = {
      {encoded_sample(), true},
      {R"({"type":"window","arm":"left","k":3,"t":18,"v":0.25,"A":-0.5,"level":6})", true},
      {R"({"type":"event","v":1,"t":0.5,"event":"mark","label":"task A"})", true},
      {R"({"type":"event","v":1,"t":2,"event":"trial_start","trial":3,"trials":36,"subject":"S01",)"
       R"("condition":"EXO-Fixed","task":"D","load_kg":0,"seconds":120})",
       true},
      {R"({"type":"event","v":1,"t":2,"event":"protocol","state":"abort","label":"p:3: x"})", true},
      {R"({"type":"fault","v":1,"tick":1200,"t":1.2,"code":"sensor_nan","sensor":"angle","arm":"left",)"
       R"("value":null,"reaction":"ss1"})",
       true},
      {R"({"type":"sample","v":1,"t":1.201,"seq":120,"recorder":true,"mode":"off","state":"fault",)"
       R"("left":{"theta_deg":1,"enabled":false},"right":{"inhibited":true}})",
       true},
      {R"({"type":"event","v":1,"t":2,"event":"clear","cleared":false})", true},
      {R"({"type":"sample","t":1,"left":{"level":4,"tau_Nm":2.5,"effort_Nm":null,"load_kg":3},)"
       R"("right":{"tau_des_Nm":4.5,"tau_j_Nm":4.25,"effort_Nm":-1.5}})",
       true},
      {R"(  { "type" : "sample" , "t" : -0 , "left" : { "theta_deg" : 1E2 , "x" : true } }  )",
       true},
      {R"({"type":"sample","t":0.5e-3,"left":{"theta_deg":null,"theta_dot_dps":"fast"}})", true},
      {R"({"type":"sample","t":1,"left":{"theta_deg":1},"left":{"theta_dot_dps":2}})", true},
      {R"({"type":"sample","t":1,"left":{"theta_deg":1},"left":5})", true},
      {R"({"type":"sample","t":1,"t":2,"level":false,"right":{},"other":{"a":1}})", true},
      {"{\"type\":\"sample\",\t\"t\":1}", true},
      {R"({})", true},
      {R"({"type":"event","v":1,"t":0.5,"event":"mark","label":"caf\u00e9 \"x\""})", false},
      {R"({"type":"event","v":1,"t":0.5,"event":"mark","label":"café"})", false},
      {R"({"type":"header","profile":{"params":{"a":{"value":1}}}})", false},
      {R"({"type":"sample","arm":[],"t":3})", false},
      {R"({"type":"sample","t":123456789012345678901234567890e-29})", true},
      {R"({"type":"sample","t":1e-400})", false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.line);
    RecordFields fast, reference, either;
    std::string error;
    ASSERT_TRUE(parse_record_reference(c.line, &reference, &error)) << error;
    ASSERT_TRUE(parse_record(c.line, &either, &error)) << error;
    expect_same(either, reference);
    EXPECT_EQ(parse_record_fast(c.line, &fast), c.fast);
    if (c.fast) expect_same(fast, reference);
  }
}

TEST(ParseRecord, EncoderSampleGivesItsNumbersExactly) {
  RecordFields fields;
  std::string error;
  ASSERT_TRUE(parse_record(encoded_sample(), &fields, &error)) << error;
  EXPECT_EQ(fields.type.text, "sample");
  EXPECT_EQ(fields.t.number, 1234.567);
  EXPECT_EQ(fields.arms[0].kind, Kind::kObject);
  EXPECT_EQ(fields.arms[0].theta_deg.number, 87.123456789012345);
  EXPECT_EQ(fields.arms[0].theta_dot_dps.number, -1e-7);
  EXPECT_EQ(fields.arms[1].theta_deg.number, 0.1 + 0.2);
  EXPECT_EQ(fields.arms[1].theta_dot_dps.number, 3e300);
  EXPECT_TRUE(fields.level.is(Kind::kAbsent));
}

TEST(ParseRecord, TrialEventAndEffortSampleGiveTheirMembers) {
  RecordFields fields;
  std::string error;
  ASSERT_TRUE(parse_record(
      R"({"type":"event","t":2,"event":"trial_end","trial":3,"trials":36,"subject":"S01",)"
      R"("condition":"NO EXO","task":"F","load_kg":1.5,"seconds":120})",
      &fields, &error));
  EXPECT_EQ(fields.trial.number, 3);
  EXPECT_EQ(fields.trials.number, 36);
  EXPECT_EQ(fields.subject.text, "S01");
  EXPECT_EQ(fields.condition.text, "NO EXO");
  EXPECT_EQ(fields.task.text, "F");
  EXPECT_EQ(fields.load_kg.number, 1.5);
  EXPECT_EQ(fields.seconds.number, 120);
  ASSERT_TRUE(parse_record(
      R"({"type":"sample","t":1,"left":{"level":4,"tau_Nm":2.5,"effort_Nm":null},)"
      R"("right":{"tau_des_Nm":4.5,"tau_j_Nm":4.25,"effort_Nm":-1.5}})",
      &fields, &error));
  EXPECT_TRUE(fields.trial.is(Kind::kAbsent));
  EXPECT_EQ(fields.arms[0].level.number, 4);
  EXPECT_EQ(fields.arms[0].tau_Nm.number, 2.5);
  EXPECT_TRUE(fields.arms[0].effort_Nm.is(Kind::kNull));
  EXPECT_EQ(fields.arms[1].tau_des_Nm.number, 4.5);
  EXPECT_EQ(fields.arms[1].tau_j_Nm.number, 4.25);
  EXPECT_EQ(fields.arms[1].effort_Nm.number, -1.5);
}

TEST(ParseRecord, FaultRecordAndRecorderSampleGiveTheirMembers) {
  for (const bool fast : {true, false}) {
    SCOPED_TRACE(fast ? "fast path" : "nlohmann");
    RecordFields fields;
    std::string error;
    std::string fault;
    encode_fault({FaultCode::kOvercurrent, FaultSource::kDrive, 1, 4321, 4.321, 12.5, Reaction::kSto}, &fault);
    fault.pop_back();
    ASSERT_TRUE(fast ? parse_record_fast(fault, &fields) : parse_record_reference(fault, &fields, &error))
        << error;
    EXPECT_EQ(fields.type.text, "fault");
    EXPECT_EQ(fields.tick.number, 4321);
    EXPECT_EQ(fields.t.number, 4.321);
    EXPECT_EQ(fields.code.text, "overcurrent");
    EXPECT_EQ(fields.sensor.text, "drive");
    EXPECT_EQ(fields.arm.text, "right");
    EXPECT_EQ(fields.value.number, 12.5);
    EXPECT_EQ(fields.reaction.text, "sto");
    EXPECT_FALSE(fields.recorder_sample());

    Sample sample;
    sample.state = SafetyState::kFault;
    std::string recorded;
    encode_sample(sample, 7, kHpulseSampleFields, &recorded, /*recorder=*/true);
    recorded.pop_back();
    ASSERT_TRUE(fast ? parse_record_fast(recorded, &fields)
                     : parse_record_reference(recorded, &fields, &error))
        << error;
    EXPECT_TRUE(fields.recorder_sample());
    EXPECT_EQ(fields.state.text, "fault");
    const std::string plain = R"({"type":"sample","t":1,"recorder":false,"left":{"theta_deg":1}})";
    ASSERT_TRUE(fast ? parse_record_fast(plain, &fields) : parse_record_reference(plain, &fields, &error));
    EXPECT_TRUE(fields.recorder.is(Kind::kFalse));
    EXPECT_FALSE(fields.recorder_sample());
  }
}

TEST(ParseRecord, FieldsOfThePreviousLineAreCleared) {
  RecordFields fields;
  std::string error;
  ASSERT_TRUE(parse_record(R"({"type":"x","label":"a","left":{"theta_deg":1}})", &fields, &error));
  ASSERT_TRUE(parse_record(R"({"t":2})", &fields, &error));
  EXPECT_TRUE(fields.type.is(Kind::kAbsent));
  EXPECT_TRUE(fields.label.text.empty());
  EXPECT_TRUE(fields.arms[0].theta_deg.is(Kind::kAbsent));
  EXPECT_EQ(fields.t.number, 2);
}

TEST(ParseRecord, InvalidLinesGetNlohmannsDiagnosis) {
  struct Case {
    const char* line;
    const char* error;
  };
  const Case cases[] = {
      {R"({"t":01})",
       "invalid JSON at column 7: syntax error while parsing object - "
       "unexpected number literal; expected '}'"},
      {R"({"t":1.})",
       "invalid JSON at column 8: syntax error while parsing value - "
       "invalid number; expected digit after '.'; last read: '1.}'"},
      {R"({"t":1} x)",
       "invalid JSON at column 9: syntax error while parsing value - "
       "invalid literal; last read: '1} x'; expected end of input"},
      {R"({"t":1e999})", "number overflow parsing '1e999'"},
      {"{\"a\":\"\xff\"}",
       "invalid JSON at column 7: syntax error while parsing value - "
       "invalid string: ill-formed UTF-8 byte; last read: '\"<FF>'"},
      {R"([{"t":1}])", "not a JSON object"},
      {R"("text")", "not a JSON object"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.line);
    RecordFields fields;
    std::string error;
    EXPECT_FALSE(parse_record(c.line, &fields, &error));
    EXPECT_EQ(error, c.error);
  }
}

TEST(NumberProblem, NamesTheFieldAndWhatIsWrong) {
  struct Case {
    JsonField field;
    const char* problem;
  };
  const Case cases[] = {
      {{Kind::kNumber, 1.5, ""}, ""},
      {{Kind::kAbsent, 0, ""}, "'t' is missing"},
      {{Kind::kNull, 0, ""}, "'t' is null"},
      {{Kind::kString, 0, "1"}, "'t' is not a number"},
      {{Kind::kObject, 0, ""}, "'t' is not a number"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.problem);
    EXPECT_EQ(number_problem(c.field, "'t'"), c.problem);
  }
}

}  // namespace
}  // namespace exo
