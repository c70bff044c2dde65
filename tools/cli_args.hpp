#pragma once
/// \file cli_args.hpp
/// \brief The command-line walk every executable of the tools and benchmarks shares (legqp-solve, legqp-walk,
/// legqp-replay, legqp_bench_ocp, legqp_bench_condensing): `--key value` options and flags, one message format
/// (`PROG: ...` on stderr) and exit code 2 for a bad command line.
///
/// The tools' wordings of a missing value or an unknown option predate this file and are part of their output,
/// so `ArgWording` keeps each one; a benchmark walks only its own options and hands the rest to Google Benchmark
/// (`ArgWalker::keep`, `ArgWalker::hand_on`).

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace legqp::tools {

/// Reads an integer that is the whole of `s`.
inline bool parse_int(std::string_view s, int& out) {
  const auto* end = s.data() + s.size();
  const auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end;
}

/// Reads exactly `n` comma-separated finite numbers >= `lo` that are the whole of `s`.
inline bool parse_numbers(std::string_view s, std::size_t n, double lo, std::vector<double>& out) {
  out.clear();
  while (true) {
    const std::size_t comma = s.find(',');
    const std::string_view item = s.substr(0, comma);
    double x = 0.0;
    const auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), x);
    if (item.empty() || ec != std::errc() || p != item.data() + item.size() || !std::isfinite(x) || x < lo)
      return false;
    out.push_back(x);
    if (comma == std::string_view::npos) break;
    s.remove_prefix(comma + 1);
  }
  return out.size() == n;
}

/// Splits `s` at commas, leaving out empty items ("a,,b," is a and b).
inline std::vector<std::string> split_list(std::string_view s) {
  std::vector<std::string> out;
  while (!s.empty()) {
    const std::size_t comma = s.find(',');
    if (comma != 0) out.emplace_back(s.substr(0, comma));
    if (comma == std::string_view::npos) break;
    s.remove_prefix(comma + 1);
  }
  return out;
}

/// `PROG: msg` on stderr and exit with `code` (2: a bad command line; 1: the run itself failed).
[[noreturn]] inline void exit_with_message(std::string_view program, const std::string& msg, int code = 2) {
  std::cerr << program << ": " << msg << "\n";
  std::exit(code);
}

/// \brief How the walker words its own messages, where the tools' documented wordings differ.
struct ArgWording {
  /// "option '--x' needs a value" (legqp-solve, the benchmarks) instead of "option --x needs a value".
  bool quote_option = false;
  /// What follows "unknown option '--x'".
  std::string_view unknown_hint = " (--help lists them)";
};

/// \brief Walks the arguments of a tool: `while (args.next()) { if (args.is("--x")) v = args.value(); ... }`.
class ArgWalker {
 public:
  /// `usage` is printed by --help / -h, which exit 0; with an empty `usage` they are options like any other
  /// (a benchmark keeps --help for Google Benchmark).
  ArgWalker(std::string program, int argc, char** argv, std::string usage, ArgWording wording = {})
      : program_(std::move(program)), args_(argv + 1, argv + argc), usage_(std::move(usage)), wording_(wording) {}

  /// Moves to the next option; false past the last. --help and -h print the usage and exit.
  bool next() {
    key_ = (value_ == npos ? key_ : value_) + 1;  // past the value, when the option took one
    value_ = npos;
    if (key_ >= args_.size()) return false;
    if (!usage_.empty() && (is("--help") || is("-h"))) {
      std::fputs(usage_.c_str(), stdout);
      std::exit(0);
    }
    return true;
  }
  /// The current option (also once its value has been taken).
  [[nodiscard]] const std::string& key() const { return args_[key_]; }
  /// Whether the current option is `k`.
  [[nodiscard]] bool is(std::string_view k) const { return key() == k; }
  /// The value of the current option (the next argument); a message and exit 2 when there is none.
  const std::string& value() {
    if (key_ + 1 >= args_.size()) {
      const std::string name = wording_.quote_option ? "'" + key() + "'" : key();
      fail("option " + name + " needs a value");
    }
    value_ = key_ + 1;
    return args_[value_];
  }
  /// The value the current option took with `value()` (call it only after that), for a message about it.
  [[nodiscard]] const std::string& last_value() const { return args_[value_]; }
  /// The value as an integer in [lo, hi]; a message naming the option otherwise.
  int int_value(int lo, int hi) {
    const std::string& v = value();
    int x = 0;
    if (!parse_int(v, x) || x < lo || x > hi)
      fail(key() + " must be an integer " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" + v + "'");
    return x;
  }
  /// The value as a comma-separated list (`split_list`).
  std::vector<std::string> list_value() { return split_list(value()); }
  /// Leaves the current option to another parser: `hand_on` gives it back in argv.
  void keep() { kept_.push_back(key_); }
  /// Rewrites argv[1..] as the kept options, in their order, and returns the new argc.
  [[nodiscard]] int hand_on(char** argv) const {
    int argc = 1;
    for (std::size_t k : kept_) argv[argc++] = argv[k + 1];  // k + 1 >= argc: never overwrites one still to move
    return argc;
  }
  /// The message for an option this tool does not know.
  [[noreturn]] void unknown() const { fail("unknown option '" + key() + "'" + std::string(wording_.unknown_hint)); }
  /// `PROG: msg` on stderr and exit with `code` (`exit_with_message`).
  [[noreturn]] void fail(const std::string& msg, int code = 2) const { exit_with_message(program_, msg, code); }

 private:
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  std::string program_;
  std::vector<std::string> args_;
  std::string usage_;
  ArgWording wording_;
  std::vector<std::size_t> kept_;
  std::size_t key_ = npos, value_ = npos;  // npos + 1 == 0: the first next() moves to args_[0]
};

}  // namespace legqp::tools
