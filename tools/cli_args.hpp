#pragma once
/// \file cli_args.hpp
/// \brief The command-line walk the closed-loop tools share (legqp-walk, legqp-replay): `--key value` options
/// and flags, one message format (`PROG: ...` on stderr) and exit code 2 for a bad command line.

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <string_view>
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

/// \brief Walks the arguments of a tool: `while (args.next()) { if (args.is("--x")) v = args.value(); ... }`.
class ArgWalker {
 public:
  /// `usage` is printed by --help / -h, which exit 0.
  ArgWalker(std::string program, int argc, char** argv, const char* usage)
      : program_(std::move(program)), args_(argv + 1, argv + argc), usage_(usage) {}

  /// Moves to the next option; false past the last. --help and -h print the usage and exit.
  bool next() {
    if (++i_ >= args_.size()) return false;
    if (key() == "--help" || key() == "-h") {
      std::fputs(usage_, stdout);
      std::exit(0);
    }
    return true;
  }
  [[nodiscard]] const std::string& key() const { return args_[i_]; }
  [[nodiscard]] bool is(std::string_view k) const { return key() == k; }
  /// The value of the current option (the next argument); a message and exit 2 when there is none.
  const std::string& value() {
    if (i_ + 1 >= args_.size()) fail("option " + key() + " needs a value");
    return args_[++i_];
  }
  /// The value as an integer in [lo, hi]; a message naming the option otherwise.
  int int_value(int lo, int hi) {
    const std::string& k = key();
    const std::string& v = value();
    int x = 0;
    if (!parse_int(v, x) || x < lo || x > hi)
      fail(k + " must be an integer " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" + v + "'");
    return x;
  }
  /// The message for an option this tool does not know.
  [[noreturn]] void unknown() const { fail("unknown option '" + key() + "' (--help lists them)"); }
  /// `PROG: msg` on stderr and exit with `code` (2: a bad command line; 1: the run itself failed).
  [[noreturn]] void fail(const std::string& msg, int code = 2) const {
    std::cerr << program_ << ": " << msg << "\n";
    std::exit(code);
  }

 private:
  std::string program_;
  std::vector<std::string> args_;
  const char* usage_;
  std::size_t i_ = static_cast<std::size_t>(-1);
};

}  // namespace legqp::tools
