#pragma once
/// \file prepared_solve.hpp
/// \brief The unit the tools time (`PreparedSolve`: a solver bound to one problem), a registry entry that
/// makes one (`SolverEntry`) and the timing loop over it (`time_solves`).

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "legqp/core/solver.hpp"
#include "legqp/core/timer.hpp"
#include "problem_instance.hpp"
#include "run_options.hpp"

namespace legqp::tools {

/// \brief A solver bound to one problem, with every allocation done: the unit the tools time.
///
/// Cold: each `solve()` starts from scratch on the problem as loaded.
/// Warm: at preparation the problem is solved once cold; the problem then solved is a copy perturbed by
/// `RunOptions::warm_perturb` (OCP: stage-0 b, which holds A x0 since x0 is eliminated; dense: the gradient g),
/// and each `solve()` is warm-started (`WarmStart::kPrimalDual`) from the unperturbed solution, which `reset()`
/// puts back. That is how ../shared/data/ocp/README.md measured HPIPM's and the peers' warm starts.
class PreparedSolve {
 public:
  virtual ~PreparedSolve() = default;
  /// Untimed: restores the starting point (warm) or does nothing (cold).
  virtual void reset() noexcept = 0;
  /// Timed: one solve (with condensing and expansion where the entry condenses).
  virtual SolveInfo solve() noexcept = 0;
  /// Accuracy of the last solution on the original problem, and the run's metadata.
  virtual void evaluate(const SolveInfo& info, RunResult& out) const = 0;
};

/// What a registry entry's `prepare` returns: null with a message in `err` when it cannot run the problem.
using PrepareFn = std::function<std::unique_ptr<PreparedSolve>(const ProblemInstance&, const RunOptions&, std::string& err)>;

/// \brief One named solver configuration.
struct SolverEntry {
  std::string name;         ///< "ipm:speed": family ':' variant
  std::string description;  ///< one line for --list
  bool takes_ocp = false;   ///< accepts OCP problem files
  bool takes_dense = false; ///< accepts dense problem files
  PrepareFn prepare;        ///< binds the solver to a problem
};

/// Template argument of the entry makers (`ocp_solver_entry`, `dense_solver_entry`): the entry also runs condensed
/// problems (see solver_registry.hpp).
inline constexpr bool kWithCondensing = true;

/// Times `repeat` solves of a prepared run (reset untimed, solve timed); fills `out` from the last one.
/// Returns the per-solve wall times in microseconds.
inline std::vector<double> time_solves(PreparedSolve& run, int repeat, RunResult& out) {
  std::vector<double> times_us;
  times_us.reserve(static_cast<std::size_t>(repeat));
  SolveInfo info;
  for (int i = 0; i < repeat; ++i) {
    run.reset();
    Stopwatch clock;
    info = run.solve();
    times_us.push_back(clock.elapsed() * 1e6);
  }
  run.evaluate(info, out);
  return times_us;
}

}  // namespace legqp::tools
