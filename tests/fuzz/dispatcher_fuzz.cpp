// Fuzz target: a console line tokenized and dispatched through a Registry of the real
// commands' names, usages and arities. Their run and completion functions need a
// running session (a Context with a loop), so each is replaced by one that accepts
// anything: this exercises the lookup, the arity checks, help and completion.
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "commands/builtin_commands.hpp"
#include "commands/registry.hpp"
#include "commands/tokenizer.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

exo::Status accept_anything(exo::CommandContext&, std::span<const std::string_view>) {
  return exo::Status::Ok();
}

const exo::Registry& registry() {
  static const exo::Registry instance = [] {
    exo::Registry real;
    exo::register_builtin_commands(&real, "flexos");
    exo::Registry stubbed;
    for (const exo::CommandSpec* spec : real.all()) {
      exo::CommandSpec copy = *spec;
      copy.run = accept_anything;
      copy.complete = nullptr;
      exo::fuzz::require(stubbed.add(copy).ok(), "a real command registers");
    }
    return stubbed;
  }();
  return instance;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  exo::CommandContext ctx;
  std::ostringstream out, err;
  ctx.out = &out;
  ctx.err = &err;
  const exo::Result<std::vector<exo::Words>> commands = exo::tokenize(line);
  if (commands.ok()) {
    for (const exo::Words& words : commands.value()) {
      const exo::Status status = registry().dispatch(ctx, words);
      const exo::CommandSpec* spec = registry().find(words.front());
      exo::fuzz::require(status.ok() || !status.message().empty(), "an error has a message");
      exo::fuzz::require(spec != nullptr || !status.ok(), "an unknown command is refused");
      exo::fuzz::require(status.message().find('\n') == std::string::npos || spec == nullptr,
                         "an arity error is one line");
      (void)registry().help_text(words.front());
    }
  }
  (void)registry().complete(ctx, line);
  return 0;
}
