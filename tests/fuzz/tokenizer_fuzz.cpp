// Fuzz target: the console tokenizer and the completion helpers built on it. Checks
// that every command it returns comes back unchanged from its quoted form.
#include <string>
#include <string_view>
#include <vector>

#include "commands/tokenizer.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const exo::Result<std::vector<exo::Words>> commands = exo::tokenize(line);
  if (commands.ok()) {
    for (const exo::Words& words : commands.value()) {
      exo::fuzz::require(!words.empty(), "tokenize returns no empty command");
      std::string quoted;
      for (const std::string& word : words) quoted += (quoted.empty() ? "" : " ") + exo::quote_word(word);
      const exo::Result<std::vector<exo::Words>> again = exo::tokenize(quoted, quoted.size());
      exo::fuzz::require(again.ok(), "a quoted command tokenizes");
      exo::fuzz::require(again.value().size() == 1 && again.value()[0] == words,
                         "a quoted command tokenizes to the same words");
    }
  }
  const exo::PartialCommand partial = exo::split_for_completion(line);
  exo::fuzz::require(partial.current_raw_bytes <= line.size(), "the current word lies in the line");
  std::vector<std::string> candidates = partial.words;
  candidates.push_back(partial.current + "x");
  candidates.push_back(partial.current + "y");
  const exo::CompletionEdit edit = exo::plan_completion(line, candidates);
  exo::fuzz::require(edit.delete_bytes <= line.size(), "a completion deletes within the line");
  return 0;
}
