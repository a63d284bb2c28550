#include "commands/session.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace exo {
namespace {

/// The commands each test command appends its name (and arguments) to.
std::vector<std::string>& log_of(CommandContext& ctx) {
  return *static_cast<std::vector<std::string>*>(ctx.user);
}

std::string joined(std::string_view name, std::span<const std::string_view> args) {
  std::string text(name);
  for (const std::string_view arg : args) text += " " + std::string(arg);
  return text;
}

Status run_a(CommandContext& ctx, std::span<const std::string_view> args) {
  log_of(ctx).push_back(joined("a", args));
  return Status::Ok();
}

Status run_b(CommandContext& ctx, std::span<const std::string_view> args) {
  log_of(ctx).push_back(joined("b", args));
  return Status::Ok();
}

Status run_fail(CommandContext& ctx, std::span<const std::string_view>) {
  log_of(ctx).push_back("fail");
  return Status::Error("fail: it went wrong");
}

Status run_quit(CommandContext& ctx, std::span<const std::string_view>) {
  log_of(ctx).push_back("quit");
  ctx.quit_requested = true;
  return Status::Ok();
}

/// Lines typed by a person: errors must not stop the session.
class TypedLines final : public LineSource {
 public:
  explicit TypedLines(std::vector<std::string> lines) : lines_(std::move(lines)) {}
  bool next(std::string* line) override {
    if (read_ == lines_.size()) return false;
    *line = lines_[read_++];
    return true;
  }
  std::string location() const override { return "typed:" + std::to_string(read_); }
  bool interactive() const override { return true; }

 private:
  std::vector<std::string> lines_;
  std::size_t read_ = 0;
};

class SessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const CommandSpec specs[] = {
        {"a", "a [ARGS]", "record a", 0, CommandSpec::kUnbounded, run_a},
        {"b", "b", "record b", 0, 0, run_b},
        {"fail", "fail", "always fail", 0, 0, run_fail},
        {"quit", "quit", "end the session", 0, 0, run_quit},
    };
    for (const CommandSpec& spec : specs) ASSERT_TRUE(registry.add(spec).ok()) << spec.name;
    ctx.user = &log;
    ctx.out = &out;
    ctx.err = &err;
  }

  int run_script_text(const std::string& text, const SessionOptions& options = {}) {
    std::istringstream in(text);
    StreamLineSource source(in, "script.txt");
    return run_session(source, registry, ctx, options);
  }

  Registry registry;
  std::vector<std::string> log;
  std::ostringstream out;
  std::ostringstream err;
  CommandContext ctx;
};

TEST_F(SessionTest, ScriptRunsEveryLineAndSucceeds) {
  EXPECT_EQ(run_script_text("a 1\n\n# comment\nb\na 'x y'\n"), 0);
  EXPECT_EQ(log, (std::vector<std::string>{"a 1", "b", "a x y"}));
  EXPECT_EQ(err.str(), "");
}

TEST_F(SessionTest, FailingScriptLineStopsWithFileAndLine) {
  EXPECT_EQ(run_script_text("a\nfail\nb\n"), kCommandFailedExit);
  EXPECT_EQ(log, (std::vector<std::string>{"a", "fail"}));
  EXPECT_EQ(err.str(), "script.txt:2: fail: it went wrong\n");
}

TEST_F(SessionTest, ErrorsBeforeAnyCommandRunsAreLocatedToo) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"a\nnope 1\n", "script.txt:2: unknown command 'nope' (try 'help')\n"},
      {"b 1\n", "script.txt:1: b: expected 0 arguments, got 1 (usage: b)\n"},
      {"a\na\na \"open\n", "script.txt:3: unterminated \" quote\n"},
  };
  for (const auto& [script, message] : cases) {
    SCOPED_TRACE(script);
    err.str("");
    EXPECT_EQ(run_script_text(script), kCommandFailedExit);
    EXPECT_EQ(err.str(), message);
  }
}

TEST_F(SessionTest, KeepGoingRunsTheRestAndStillFails) {
  SessionOptions options;
  options.keep_going = true;
  EXPECT_EQ(run_script_text("fail\na\nfail\nb\n", options), kCommandFailedExit);
  EXPECT_EQ(log, (std::vector<std::string>{"fail", "a", "fail", "b"}));
  EXPECT_EQ(err.str(), "script.txt:1: fail: it went wrong\nscript.txt:3: fail: it went wrong\n");
}

TEST_F(SessionTest, KeepGoingRunsTheRestOfALineAfterAFailingCommandToo) {
  SessionOptions options;
  options.keep_going = true;
  StringLineSource source("fail; a 1; nope; b", "-c");
  EXPECT_EQ(run_session(source, registry, ctx, options), kCommandFailedExit);
  EXPECT_EQ(log, (std::vector<std::string>{"fail", "a 1", "b"}));
  EXPECT_EQ(err.str(), "-c:1: fail: it went wrong\n-c:1: unknown command 'nope' (try 'help')\n");
}

TEST_F(SessionTest, KeepGoingReportsALineThatDoesNotTokenizeAndRunsTheNextLine) {
  SessionOptions options;
  options.keep_going = true;
  EXPECT_EQ(run_script_text("a \"open\nb\n", options), kCommandFailedExit);
  EXPECT_EQ(log, (std::vector<std::string>{"b"}));
  EXPECT_EQ(err.str(), "script.txt:1: unterminated \" quote\n");
}

TEST_F(SessionTest, CommandStringRunsEveryCommandSeparatedBySemicolons) {
  StringLineSource source("a 1; b; a 2", "-c");
  EXPECT_EQ(run_session(source, registry, ctx, {}), 0);
  EXPECT_EQ(log, (std::vector<std::string>{"a 1", "b", "a 2"}));
}

TEST_F(SessionTest, CommandStringStopsAtItsFirstErrorLocatedAtLineOne) {
  StringLineSource source("a; fail; b", "-c");
  EXPECT_EQ(run_session(source, registry, ctx, {}), kCommandFailedExit);
  EXPECT_EQ(log, (std::vector<std::string>{"a", "fail"}));
  EXPECT_EQ(err.str(), "-c:1: fail: it went wrong\n");
}

TEST_F(SessionTest, QuitStopsTheLoopWithoutReadingFurther) {
  EXPECT_EQ(run_script_text("a\nquit\nb\n"), 0);
  EXPECT_EQ(log, (std::vector<std::string>{"a", "quit"}));
}

TEST_F(SessionTest, QuitSkipsTheRestOfItsLine) {
  StringLineSource source("a; quit; b", "-c");
  EXPECT_EQ(run_session(source, registry, ctx, {}), 0);
  EXPECT_EQ(log, (std::vector<std::string>{"a", "quit"}));
}

TEST_F(SessionTest, InteractiveErrorsAreReportedAndTheSessionGoesOn) {
  TypedLines source({"fail", "nope", "a \"open", "b", "quit", "a"});
  EXPECT_EQ(run_session(source, registry, ctx, {}), 0);
  EXPECT_EQ(log, (std::vector<std::string>{"fail", "b", "quit"}));
  EXPECT_EQ(err.str(),
            "error: fail: it went wrong\n"
            "error: unknown command 'nope' (try 'help')\n"
            "error: unterminated \" quote\n");
}

TEST_F(SessionTest, EchoWritesEachLineToErrBeforeRunningIt) {
  SessionOptions options;
  options.echo = true;
  EXPECT_EQ(run_script_text("a 1\nfail\n", options), kCommandFailedExit);
  EXPECT_EQ(err.str(), "a 1\nfail\nscript.txt:2: fail: it went wrong\n");
}

TEST_F(SessionTest, RunLineStopsAtTheFirstFailingCommand) {
  const Status status = run_line(registry, ctx, "a; fail; b");
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "fail: it went wrong");
  EXPECT_EQ(log, (std::vector<std::string>{"a", "fail"}));
}

TEST_F(SessionTest, RunLineRunsNothingWhenTheLineDoesNotTokenize) {
  const Status status = run_line(registry, ctx, "a; b \"open");
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "unterminated \" quote");
  EXPECT_TRUE(log.empty());
}

TEST_F(SessionTest, NestedScriptReturnsItsFirstErrorWithItsLocation) {
  std::istringstream in("a\nb\nfail\na\n");
  StreamLineSource source(in, "inner.txt");
  const Status status = run_script(source, registry, ctx);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "inner.txt:3: fail: it went wrong");
  EXPECT_EQ(log, (std::vector<std::string>{"a", "b", "fail"}));
  EXPECT_EQ(err.str(), "");
}

TEST(StreamLineSource, NumbersLinesAndReadsALastLineWithoutNewline) {
  std::istringstream in("one\n\nthree");
  StreamLineSource source(in, "file.txt");
  std::string line;
  EXPECT_FALSE(source.interactive());
  ASSERT_TRUE(source.next(&line));
  EXPECT_EQ(line, "one");
  EXPECT_EQ(source.location(), "file.txt:1");
  ASSERT_TRUE(source.next(&line));
  EXPECT_EQ(line, "");
  ASSERT_TRUE(source.next(&line));
  EXPECT_EQ(line, "three");
  EXPECT_EQ(source.location(), "file.txt:3");
  EXPECT_FALSE(source.next(&line));
}

TEST(StringLineSource, GivesTheWholeTextOnceAsLineOne) {
  StringLineSource source("a\nb; c", "-c");
  std::string line;
  EXPECT_FALSE(source.interactive());
  ASSERT_TRUE(source.next(&line));
  EXPECT_EQ(line, "a\nb; c");
  EXPECT_EQ(source.location(), "-c:1");
  EXPECT_FALSE(source.next(&line));
}

}  // namespace
}  // namespace exo
