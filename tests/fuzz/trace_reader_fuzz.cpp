// Fuzz target: the replay trace readers (CSV and NDJSON) and the line reader under
// them. The input is written to a temporary file, read with read_trace, then read
// again by each reader with small line and block sizes, so that lines cross blocks.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "src/offline/csv_trace.hpp"
#include "src/offline/line_reader.hpp"
#include "src/offline/ndjson_trace.hpp"
#include "src/offline/trace_reader.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

constexpr size_t kSmallLineBytes = 96;
constexpr size_t kSmallBlockBytes = 7;

const std::string& input_path() {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("exo_fuzz_trace_" + std::to_string(::getpid()))).string();
  return path;
}

void check(const exo::TraceResult& result) {
  if (!result.ok()) {
    exo::fuzz::require(!result.error.message.empty(), "an error has a message");
    exo::fuzz::require(result.error.message.find('\n') == std::string::npos, "an error is one line");
    return;
  }
  const exo::Trace& trace = result.trace;
  exo::fuzz::require(!trace.t_s.empty(), "an accepted trace has samples");
  for (size_t i = 1; i < trace.t_s.size(); ++i)
    exo::fuzz::require(trace.t_s[i] > trace.t_s[i - 1], "t increases");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::FILE* file = std::fopen(input_path().c_str(), "wb");
  exo::fuzz::require(file != nullptr, "the temporary file opens");
  exo::fuzz::require(std::fwrite(data, 1, size, file) == size, "the temporary file is written");
  std::fclose(file);
  check(exo::read_trace(input_path()));
  {
    exo::LineReader reader(input_path(), kSmallLineBytes, kSmallBlockBytes);
    check(exo::read_csv_trace(&reader));
  }
  {
    exo::LineReader reader(input_path(), kSmallLineBytes, kSmallBlockBytes);
    check(exo::read_ndjson_trace(&reader));
  }
  std::remove(input_path().c_str());
  return 0;
}
