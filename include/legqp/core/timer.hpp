#pragma once
/// \file timer.hpp
/// \brief Monotonic wall clock for solvers' time budgets (no allocation, no system call beyond the clock).

#include <chrono>

namespace legqp {

/// \brief Measures elapsed wall time since construction or the last `restart()`.
class Stopwatch {
 public:
  Stopwatch() noexcept : start_(Clock::now()) {}
  void restart() noexcept { start_ = Clock::now(); }
  /// Seconds since start.
  [[nodiscard]] double elapsed() const noexcept {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  /// True when a positive budget (seconds) has been used up; a budget <= 0 means none.
  [[nodiscard]] bool exceeded(double budget_s) const noexcept { return budget_s > 0.0 && elapsed() > budget_s; }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

}  // namespace legqp
