// profiles/tasks.json: loading, and the one-line errors of a bad file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "src/hal/sim/task_library.hpp"

namespace exo {
namespace {

std::string shipped_text() {
  std::ifstream file(std::string(EXO_SOURCE_DIR) + "/profiles/tasks.json");
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

/// Writes `text` to a scratch file and loads it.
Result<TaskLibrary> load_text(const std::string& text) {
  // One file per test process: ctest runs the tests of this binary in parallel.
  const std::string path = ::testing::TempDir() + std::to_string(::getpid()) + "_tasks_profile_test.json";
  std::ofstream(path, std::ios::binary) << text;
  Result<TaskLibrary> library = load_task_library(path);
  std::remove(path.c_str());
  return library;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(TaskProfile, ShippedFileLoads) {
  const Result<TaskLibrary> library = load_task_library(std::string(EXO_SOURCE_DIR) + "/profiles/tasks.json");
  ASSERT_TRUE(library.ok()) << library.status().message();
  EXPECT_EQ(library->config().rate_Hz, 100);
  EXPECT_EQ(library->find("F")->elbow_deg, 90);
  EXPECT_EQ(library->find("A")->load_kg, 1);
  EXPECT_EQ(library->find("isometric")->load_kg, 3);
}

TEST(TaskProfile, BadFilesAreRefusedWithTheFileAndTheKey) {
  const std::string text = shipped_text();
  const std::string key_A_low = "\"task.A.low_deg\": {\"value\": 20,";
  const struct {
    const char* what;
    std::string text;
    std::string message;  ///< after "PATH: "
  } cases[] = {
      {"unknown key",
       replaced(text, "\"params\": {",
                "\"params\": {\"task.A.speed\": {\"value\": 1, \"unit\": \"1\", \"min\": 0, \"max\": 2, \"doc\": \"x\"},"),
       "params.task.A.speed: unknown key"},
      {"missing key", replaced(text, "\"task.F.elbow_deg\"", "\"task.G.elbow_deg\""), "params.task.F.elbow_deg: missing"},
      {"out of range", replaced(text, key_A_low, "\"task.A.low_deg\": {\"value\": 200,"),
       "params.task.A.low_deg.value: 200 is outside [0, 180]"},
      {"wrong unit", replaced(text, "\"unit\": \"1/min\"", "\"unit\": \"bpm\""),
       "params.task.dynamic.bpm.unit: expected \"1/min\", got \"bpm\""},
      {"low above high", replaced(text, key_A_low, "\"task.A.low_deg\": {\"value\": 120,"),
       "params.task.A.low_deg: above task.A.high_deg"},
      {"not a flag", replaced(text, "\"task.A.paced\": {\"value\": 0,", "\"task.A.paced\": {\"value\": 0.5,"),
       "params.task.A.paced: 0.5 is not 0 or 1"},
      {"another device", replaced(text, "\"device\": \"tasks\"", "\"device\": \"hpulse\""),
       "device: expected \"tasks\""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const Result<TaskLibrary> library = load_text(c.text);
    ASSERT_FALSE(library.ok());
    const std::string& message = library.status().message();
    EXPECT_NE(message.find("tasks_profile_test.json: " + c.message), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line";
  }
}

TEST(TaskProfile, InvalidJsonNamesTheByteOfTheError) {
  const std::string text = shipped_text();
  const size_t at = text.find("\"trace.rate_Hz\"");
  const Result<TaskLibrary> library = load_text(text.substr(0, at) + "," + text.substr(at));
  ASSERT_FALSE(library.ok());
  EXPECT_NE(library.status().message().find("invalid JSON at byte " + std::to_string(at + 1)), std::string::npos)
      << library.status().message();
}

TEST(TaskProfile, MissingFileNamesThePath) {
  const Result<TaskLibrary> library = load_task_library("no/such/tasks.json");
  ASSERT_FALSE(library.ok());
  EXPECT_EQ(library.status().message().rfind("no/such/tasks.json: cannot open", 0), 0u);
}

}  // namespace
}  // namespace exo
