// The command-line walk of every tool and benchmark (tools/cli_args.hpp): values, lists, the per-tool wording of
// its messages, --help, and the options a benchmark hands on to Google Benchmark. The tools' own command lines
// are run by the tools.cli.* and sim.walk.* tests.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "cli_args.hpp"

namespace {

namespace tools = legqp::tools;

/// An argv that outlives the walker (ArgWalker copies the strings; hand_on moves the pointers).
struct Argv {
  std::vector<std::string> text;
  std::vector<char*> ptr;
  explicit Argv(std::vector<std::string> args) : text(std::move(args)) {
    text.insert(text.begin(), "prog");
    for (auto& s : text) ptr.push_back(s.data());
  }
  int argc() const { return static_cast<int>(ptr.size()); }
  char** argv() { return ptr.data(); }
};

TEST(ToolsCliArgs, SplitListLeavesOutEmptyItems) {
  EXPECT_EQ(tools::split_list("a,,b,"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(tools::split_list(",x"), (std::vector<std::string>{"x"}));
  EXPECT_TRUE(tools::split_list("").empty());
  EXPECT_TRUE(tools::split_list(",,").empty());
}

TEST(ToolsCliArgs, KeyStaysTheOptionAfterItsValue) {
  Argv a({"--name", "x", "--flag", "--n", "7", "--list", "p,q"});
  tools::ArgWalker args("prog", a.argc(), a.argv(), "usage\n");
  std::vector<std::string> seen;
  while (args.next()) {
    if (args.is("--name")) {
      EXPECT_EQ(args.value(), "x");
      EXPECT_EQ(args.key(), "--name");
      EXPECT_EQ(args.last_value(), "x");
    } else if (args.is("--n")) {
      EXPECT_EQ(args.int_value(0, 9), 7);
    } else if (args.is("--list")) {
      EXPECT_EQ(args.list_value(), (std::vector<std::string>{"p", "q"}));
    }
    seen.push_back(args.key());
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"--name", "--flag", "--n", "--list"}));
}

TEST(ToolsCliArgs, HandOnKeepsTheKeptOptionsInOrder) {
  Argv a({"--own", "v", "--benchmark_filter=x", "--help", "--flag"});
  tools::ArgWalker args("prog", a.argc(), a.argv(), "");  // empty usage: --help is an option like another
  while (args.next()) {
    if (args.is("--own")) (void)args.value();
    else if (!args.is("--flag")) args.keep();
  }
  char** argv = a.argv();
  ASSERT_EQ(args.hand_on(argv), 3);
  EXPECT_STREQ(argv[0], "prog");
  EXPECT_STREQ(argv[1], "--benchmark_filter=x");
  EXPECT_STREQ(argv[2], "--help");
}

// Runs the walk of `args` to its end, reading each option's value, with `wording`.
void walk(std::vector<std::string> args, tools::ArgWording wording = {}) {
  Argv a(std::move(args));
  tools::ArgWalker w("prog", a.argc(), a.argv(), "usage text\n", wording);
  while (w.next()) {
    if (w.is("--n")) (void)w.int_value(1, 3);
    else if (w.is("--v")) (void)w.value();
    else w.unknown();
  }
}

TEST(ToolsCliArgs, MessagesInEachToolsWording) {
  using testing::ExitedWithCode;
  EXPECT_EXIT(walk({"--v"}), ExitedWithCode(2), "^prog: option --v needs a value\n$");
  EXPECT_EXIT(walk({"--v"}, {.quote_option = true}), ExitedWithCode(2), "^prog: option '--v' needs a value\n$");
  EXPECT_EXIT(walk({"--x"}), ExitedWithCode(2), "^prog: unknown option '--x' \\(--help lists them\\)\n$");
  EXPECT_EXIT(walk({"--x"}, {.unknown_hint = ""}), ExitedWithCode(2), "^prog: unknown option '--x'\n$");
  EXPECT_EXIT(walk({"--n", "4"}), ExitedWithCode(2), "^prog: --n must be an integer 1..3, got '4'\n$");
  EXPECT_EXIT(walk({"--v", "a", "--help", "--x"}), ExitedWithCode(0), "");
}

}  // namespace
