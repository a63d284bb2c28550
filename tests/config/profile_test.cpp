#include "src/config/profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "src/config/param_table.hpp"

namespace exo {
namespace {

/// A minimal valid profile with `params_body` as the params object's members and
/// `extra` appended as further root members.
std::string profile_text(const std::string& params_body, const std::string& extra = "") {
  return R"({"schema": "exoctl-profile/1", "device": "hpulse", "params": {)" + params_body + "}" + extra + "}";
}

const std::string kWindow =
    R"("algo.window_s": {"value": 6, "unit": "s", "min": 1, "max": 60, "doc": "Window length."})";
const std::string kShape =
    R"(, "tables": {"spring.shape": {"x_unit": "deg", "y_unit": "1", "doc": "Shape.", "x": [0, 90, 180], "y": [0, 1, 0]}})";

TEST(ParseProfile, ReadsParamsAndTables) {
  const Result<Profile> profile = parse_profile(profile_text(kWindow, kShape), "p.json");
  ASSERT_TRUE(profile.ok()) << profile.status().message();
  EXPECT_EQ(profile->device, "hpulse");
  EXPECT_EQ(profile->source, "p.json");
  const ProfileParam* window = profile->find("algo.window_s");
  ASSERT_NE(window, nullptr);
  EXPECT_EQ(window->value, 6);
  EXPECT_EQ(window->min, 1);
  EXPECT_EQ(window->max, 60);
  EXPECT_EQ(window->unit, "s");
  EXPECT_EQ(window->doc, "Window length.");
  EXPECT_EQ(profile->value("algo.window_s"), 6);
  const ProfileTable* shape = profile->find_table("spring.shape");
  ASSERT_NE(shape, nullptr);
  EXPECT_EQ(shape->x, (std::vector<double>{0, 90, 180}));
  EXPECT_EQ(shape->y, (std::vector<double>{0, 1, 0}));
  EXPECT_EQ(profile->find("algo.nothing"), nullptr);
  EXPECT_EQ(profile->find_table("nothing"), nullptr);
}

TEST(ParseProfile, RefusesBadInputNamingWhereItIs) {
  const auto param = [](const std::string& members) { return profile_text(R"("k.x": {)" + members + "}"); };
  const std::string ok_param = R"("value": 1, "unit": "s", "min": 0, "max": 2, "doc": "d")";
  const auto table = [](const std::string& members) { return profile_text("", R"(, "tables": {"t": {)" + members + "}}"); };
  const struct {
    const char* name;
    std::string text;
    const char* message;
  } cases[] = {
      {"not JSON", "{\"schema\":", "p.json: invalid JSON at byte 11: "},
      {"not an object", "[1, 2]", "p.json: expected a JSON object"},
      {"unknown root member", profile_text("", R"(, "extra": 1)"), "p.json: extra: unknown member (expected schema, device, params, tables, calibration)"},
      {"wrong schema", R"({"schema": "exoctl-profile/2", "device": "hpulse", "params": {}})", "p.json: schema: expected \"exoctl-profile/1\", got \"exoctl-profile/2\""},
      {"unknown device", R"({"schema": "exoctl-profile/1", "device": "robot", "params": {}})", "p.json: device: unknown device 'robot' (hpulse, flexos or tasks)"},
      {"no schema", R"({"device": "hpulse", "params": {}})", "p.json: missing member 'schema'"},
      {"no device", R"({"schema": "exoctl-profile/1", "params": {}})", "p.json: missing member 'device'"},
      {"no params", R"({"schema": "exoctl-profile/1", "device": "hpulse"})", "p.json: missing member 'params'"},
      {"params not an object", R"({"schema": "exoctl-profile/1", "device": "hpulse", "params": []})", "p.json: params: expected an object"},
      {"param not an object", profile_text(R"("k.x": 3)"), "p.json: params.k.x: expected an object {value, unit, min, max, doc}"},
      {"unknown param member", param(ok_param + R"(, "default": 1)"), "p.json: params.k.x.default: unknown member (expected value, unit, min, max, doc)"},
      {"missing doc", param(R"("value": 1, "unit": "s", "min": 0, "max": 2)"), "p.json: params.k.x: missing member 'doc'"},
      {"string value", param(R"("value": "1", "unit": "s", "min": 0, "max": 2, "doc": "d")"), "p.json: params.k.x.value: expected a number, got string"},
      {"numeric unit", param(R"("value": 1, "unit": 5, "min": 0, "max": 2, "doc": "d")"), "p.json: params.k.x.unit: expected a string, got number"},
      {"min above max", param(R"("value": 1, "unit": "s", "min": 3, "max": 2, "doc": "d")"), "p.json: params.k.x: min 3 is above max 2"},
      {"value out of range", param(R"("value": 7, "unit": "s", "min": 0, "max": 2, "doc": "d")"), "p.json: params.k.x.value: 7 is outside [0, 2]"},
      {"empty doc", param(R"("value": 1, "unit": "s", "min": 0, "max": 2, "doc": "")"), "p.json: params.k.x.doc: must not be empty"},
      {"tables not an object", profile_text("", R"(, "tables": 1)"), "p.json: tables: expected an object"},
      {"unknown table member", table(R"("x_unit": "deg", "y_unit": "1", "doc": "d", "x": [0, 1], "y": [0, 1], "z": 1)"), "p.json: tables.t.z: unknown member (expected x_unit, y_unit, doc, x, y)"},
      {"missing y", table(R"("x_unit": "deg", "y_unit": "1", "doc": "d", "x": [0, 1])"), "p.json: tables.t: missing member 'y'"},
      {"one point", table(R"("x_unit": "deg", "y_unit": "1", "doc": "d", "x": [0], "y": [0])"), "p.json: tables.t.x: needs at least 2 points"},
      {"unequal columns", table(R"("x_unit": "deg", "y_unit": "1", "doc": "d", "x": [0, 1, 2], "y": [0, 1])"), "p.json: tables.t: x has 3 points but y has 2"},
      {"x not increasing", table(R"("x_unit": "deg", "y_unit": "1", "doc": "d", "x": [0, 2, 2], "y": [0, 1, 2])"), "p.json: tables.t.x[2]: not increasing"},
      {"non-number in column", table(R"("x_unit": "deg", "y_unit": "1", "doc": "d", "x": [0, 1], "y": [0, null])"), "p.json: tables.t.y[1]: expected a number, got null"},
      {"column not an array", table(R"("x_unit": "deg", "y_unit": "1", "doc": "d", "x": 3, "y": [0, 1])"), "p.json: tables.t.x: expected an array of numbers"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const Result<Profile> profile = parse_profile(c.text, "p.json");
    ASSERT_FALSE(profile.ok());
    EXPECT_EQ(profile.status().message().rfind(c.message, 0), 0u) << profile.status().message();
    EXPECT_EQ(profile.status().message().find('\n'), std::string::npos) << "one line";
  }
  const Result<Profile> good = parse_profile(param(ok_param), "p.json");
  EXPECT_TRUE(good.ok()) << good.status().message();
}

TEST(ParseProfile, HostileTextGivesOneLineErrorsOrIsAccepted) {
  const auto param = [](const std::string& value) {
    return profile_text(R"("k.x": {"value": )" + value + R"(, "unit": "s", "min": 0, "max": 2, "doc": "d"})");
  };
  const struct {
    const char* name;
    std::string text;
    std::string message;  // the whole message; empty when the text is accepted
  } cases[] = {
      {"a 10 MB line", profile_text("", R"(, "x": ")" + std::string(10 * 1024 * 1024, 'x') + "\""),
       "p.json: 10485833 bytes, larger than the limit of 4194304"},
      {"a NUL byte", std::string("{\"schema\": \"a\0\"}", 16),
       "p.json: invalid JSON at byte 14: parse error at line 1, column 14: syntax error while parsing "
       "value - invalid string: control "
       "character U+0000 (NUL) must be escaped to \\u0000; last read: '\"a<U+0000>'"},
      {"invalid UTF-8", "{\"schema\": \"\xff\"}",
       "p.json: invalid JSON at byte 13: parse error at line 1, column 13: syntax error while parsing "
       "value - invalid string: ill-formed UTF-8 byte; last read: '\"<FF>'"},
      {"a long wrong schema", R"({"schema": ")" + std::string(1000, 's') + R"(", "device": "hpulse", "params": {}})",
       "p.json: schema: expected \"exoctl-profile/1\", got \"" + std::string(64, 's') + "...\""},
      {"a key longer than the limit", profile_text("\"" + std::string(300, 'k') + "\": 1"),
       "p.json: key \"" + std::string(64, 'k') + "...\" is longer than 256 bytes"},
      {"a control character in a key", profile_text(R"("k\nx": 3)"),
       "p.json: params.k<0A>x: expected an object {value, unit, min, max, doc}"},
      {"arrays nested 10,000 deep", std::string(10000, '[') + std::string(10000, ']'),
       "p.json: nested deeper than 8 levels"},
      {"objects nested 10,000 deep", profile_text("", R"(, "x": )" + [] {
         std::string deep;
         for (int i = 0; i < 10000; ++i) deep += "{\"a\":";
         return deep + "1" + std::string(10000, '}');
       }()),
       "p.json: nested deeper than 8 levels"},
      {"1e999", param("1e999"), "p.json: number overflow parsing '1e999'"},
      {"a huge integer", param("99999999999999999999"),
       "p.json: params.k.x.value: 1e+20 is outside [0, 2]"},
      {"a huge negative integer", param("-99999999999999999999"),
       "p.json: params.k.x.value: -1e+20 is outside [0, 2]"},
      {"a long fraction", param("1." + std::string(5000, '0') + "1"), ""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const Result<Profile> profile = parse_profile(c.text, "p.json");
    if (c.message.empty()) {
      EXPECT_TRUE(profile.ok()) << profile.status().message();
      continue;
    }
    ASSERT_FALSE(profile.ok());
    EXPECT_EQ(profile.status().message(), c.message);
  }
}

TEST(LoadProfile, RefusesAFileOverTheSizeLimitBeforeReadingIt) {
  const std::string path = std::string(EXO_BINARY_DIR) + "/profile_test_big.json";
  {
    FILE* file = std::fopen(path.c_str(), "w");
    ASSERT_NE(file, nullptr);
    const std::string spaces(kMaxProfileBytes + 1, ' ');
    std::fwrite(spaces.data(), 1, spaces.size(), file);
    std::fclose(file);
  }
  const Result<Profile> profile = load_profile(path);
  std::remove(path.c_str());
  ASSERT_FALSE(profile.ok());
  EXPECT_EQ(profile.status().message(),
            path + ": " + std::to_string(kMaxProfileBytes + 1) + " bytes, larger than the limit of " +
                std::to_string(kMaxProfileBytes));
}

TEST(ParseProfile, TablesAreOptional) {
  const Result<Profile> profile = parse_profile(profile_text(kWindow), "p.json");
  ASSERT_TRUE(profile.ok()) << profile.status().message();
  EXPECT_TRUE(profile->tables.empty());
}

TEST(ParseProfile, ToJsonRoundTrips) {
  const Result<Profile> first = parse_profile(profile_text(kWindow, kShape), "p.json");
  ASSERT_TRUE(first.ok());
  const Result<Profile> second = parse_profile(first->to_json(), "again.json");
  ASSERT_TRUE(second.ok()) << second.status().message();
  EXPECT_EQ(second->to_json(), first->to_json());
  EXPECT_EQ(second->value("algo.window_s"), 6);
  EXPECT_EQ(second->find_table("spring.shape")->y, first->find_table("spring.shape")->y);
}

TEST(LoadProfile, MissingFileNamesThePath) {
  const Result<Profile> profile = load_profile("/nonexistent/dir/p.json");
  ASSERT_FALSE(profile.ok());
  EXPECT_EQ(profile.status().message().rfind("/nonexistent/dir/p.json: cannot open: ", 0), 0u)
      << profile.status().message();
}

TEST(LoadProfile, NamesTheFileInParseErrors) {
  const std::string path = std::string(EXO_BINARY_DIR) + "/profile_test_bad.json";
  {
    FILE* file = std::fopen(path.c_str(), "w");
    ASSERT_NE(file, nullptr);
    std::fputs(profile_text(R"("k.x": {"value": 9, "unit": "s", "min": 0, "max": 2, "doc": "d"})").c_str(), file);
    std::fclose(file);
  }
  const Result<Profile> profile = load_profile(path);
  std::remove(path.c_str());
  ASSERT_FALSE(profile.ok());
  EXPECT_EQ(profile.status().message(), path + ": params.k.x.value: 9 is outside [0, 2]");
}

TEST(ProfileSet, ChangesAValueInsideItsRange) {
  Result<Profile> profile = parse_profile(profile_text(kWindow), "p.json");
  ASSERT_TRUE(profile.ok());
  EXPECT_TRUE(profile->set("algo.window_s", 10).ok());
  EXPECT_EQ(profile->value("algo.window_s"), 10);
  EXPECT_TRUE(profile->set("algo.window_s", 60).ok());  // the bounds are inclusive
  EXPECT_TRUE(profile->set("algo.window_s", 1).ok());
}

TEST(ProfileSet, RefusesBadValuesAndLeavesTheProfileUnchanged) {
  const struct {
    const char* key;
    double value;
    const char* message;
  } cases[] = {
      {"algo.window_s", 61, "algo.window_s: 61 is outside [1, 60] s"},
      {"algo.window_s", 0, "algo.window_s: 0 is outside [1, 60] s"},
      {"algo.window_s", std::nan(""), "algo.window_s: not a finite number"},
      {"algo.window_s", INFINITY, "algo.window_s: not a finite number"},
      {"algo.windows", 6, "unknown key 'algo.windows' (see 'params')"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.key + std::string(" = ") + std::to_string(c.value));
    Result<Profile> profile = parse_profile(profile_text(kWindow), "p.json");
    ASSERT_TRUE(profile.ok());
    const Status status = profile->set(c.key, c.value);
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.message(), c.message);
    EXPECT_EQ(profile->value("algo.window_s"), 6);
    EXPECT_EQ(profile->params.size(), 1u);
  }
}

TEST(ParamTableBind, CopiesEveryBoundValue) {
  Result<Profile> profile = parse_profile(profile_text(kWindow), "p.json");
  ASSERT_TRUE(profile.ok());
  double window_s = 0;
  ParamTable table;
  table.add("algo.window_s", "s", false, &window_s, 1);
  ASSERT_TRUE(table.bind(profile.value()).ok());
  EXPECT_EQ(window_s, 6);
  EXPECT_EQ(table.find("algo.window_s"), 0);
  EXPECT_EQ(table.find("algo.other"), -1);
  EXPECT_EQ(table.bindings()[0].owner, 1);
  table.apply(0, 8.5);
  EXPECT_EQ(window_s, 8.5);
}

TEST(ParamTableBind, RefusesMissingKeysWrongUnitsAndUnknownKeysWithoutWritingAnything) {
  const std::string two = kWindow + R"(, "algo.fs_Hz": {"value": 100, "unit": "Hz", "min": 1, "max": 1000, "doc": "Rate."})";
  Result<Profile> profile = parse_profile(profile_text(two), "p.json");
  ASSERT_TRUE(profile.ok()) << profile.status().message();
  const struct {
    const char* name;
    const char* key;
    const char* unit;
    const char* message;
  } cases[] = {
      {"missing", "algo.step_s", "s", "p.json: params.algo.step_s: missing"},
      {"wrong unit", "algo.window_s", "ms", "p.json: params.algo.window_s.unit: expected \"ms\", got \"s\""},
      {"unknown", "algo.window_s", "s", "p.json: params.algo.fs_Hz: unknown key"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    double target = -1;
    ParamTable table;
    table.add(c.key, c.unit, true, &target);
    const Status status = table.bind(profile.value());
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.message(), c.message);
    EXPECT_EQ(target, -1);
  }
}

TEST(ParamTableBind, AllowsOtherComponentsKeysWhenNotRefusingUnknown) {
  const std::string two = kWindow + R"(, "algo.fs_Hz": {"value": 100, "unit": "Hz", "min": 1, "max": 1000, "doc": "Rate."})";
  Result<Profile> profile = parse_profile(profile_text(two), "p.json");
  ASSERT_TRUE(profile.ok());
  double window_s = 0;
  ParamTable table;
  table.add("algo.window_s", "s", false, &window_s);
  EXPECT_TRUE(table.bind(profile.value(), /*refuse_unknown=*/false).ok());
  EXPECT_EQ(window_s, 6);
}

TEST(Interpolate, IsLinearBetweenPointsAndHeldBeyondTheEnds) {
  const std::vector<double> x = {0, 10, 20}, y = {0, 5, -5};
  const struct {
    double at, expected;
  } cases[] = {{-3, 0}, {0, 0}, {2, 1}, {10, 5}, {15, 0}, {20, -5}, {99, -5}};
  for (const auto& c : cases) {
    SCOPED_TRACE("at " + std::to_string(c.at));
    EXPECT_DOUBLE_EQ(interpolate(x, y, c.at), c.expected);
  }
  EXPECT_EQ(interpolate({}, {}, 3.0), 0.0);
}

}  // namespace
}  // namespace exo
