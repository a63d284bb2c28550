// Fuzz target: the protocol file parser and its seeded expansion. Checks that the
// expansion stays within its step limit and that every step's console text
// tokenizes back to the step's words.
#include <string_view>
#include <vector>

#include "commands/protocol_parser.hpp"
#include "commands/tokenizer.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const exo::Result<exo::ProtocolSource> source = exo::parse_protocol(text, "fuzz.protocol");
  if (!source.ok()) {
    exo::fuzz::require(source.status().message().starts_with("fuzz.protocol:"), "an error names the file");
    return 0;
  }
  constexpr uint64_t kSeed = 1;
  const exo::Result<exo::Protocol> protocol = exo::expand_protocol(source.value(), kSeed);
  if (!protocol.ok()) {
    exo::fuzz::require(protocol.status().message().starts_with("fuzz.protocol:"), "an error names the file");
    return 0;
  }
  exo::fuzz::require(protocol.value().steps.size() <= exo::kMaxProtocolSteps, "the step limit holds");
  for (const exo::ProtocolStep& step : protocol.value().steps) {
    exo::fuzz::require(!step.words.empty(), "a step has a command name");
    const exo::Result<std::vector<exo::Words>> again = exo::tokenize(step.text, step.text.size());
    exo::fuzz::require(again.ok() && again.value().size() == 1 && again.value()[0] == step.words,
                       "a step's text tokenizes to its words");
  }
  return 0;
}
