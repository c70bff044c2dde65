#pragma once
/// \file condensed_solver.hpp
/// \brief `CondensedSolver<Problem, Np, Solver>`: an OCP QP solved through its condensing into Np blocks, the
/// condense -> solve -> expand sequence of one MPC cycle written once (ConvexMpc, the tools and the benchmarks
/// all run it).
///
/// Np = N solves the stage-wise problem as given; 1 <= Np < N condenses it into Np blocks (`PartialCondensing`,
/// the paper's block rule) for an OCP solver; Np = 0 condenses it into one fixed-size `DenseQp`
/// (`FullCondensing`) for a dense solver. Every size is a template parameter: the solver runs on the
/// compile-time-sized condensed type, whose products inline.

#include <memory>
#include <type_traits>

#include "legqp/condensing/full_condensing.hpp"
#include "legqp/condensing/partial_condensing.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/qp/ocp_qp.hpp"

namespace legqp {

namespace detail {
/// The condensing of `OcpQp<Src>` into Np blocks: partial for 1 <= Np <= N (Np = N is not condensed at all, see
/// CondensedSolver), full for Np = 0.
template <class Src, int Np>
struct CondensingOf {
  using type = PartialCondensing<Src, Np>;
};
template <class Src>
struct CondensingOf<Src, 0> {
  using type = FullCondensing<Src>;
};
}  // namespace detail

/// \brief Solves `Problem` (an `OcpQp` over a `UniformOcpLayout`) with `Solver` on its condensing into Np blocks,
/// and hands back the solution of `Problem` itself.
///
/// \tparam Problem the stage-wise QP, `OcpQp<Layout>`, \tparam Np 0 (fully condensed, dense solver), 1..N-1
/// (partially condensed, OCP solver) or N (solved as given), \tparam Solver a solver template (see
/// `solver_traits`); a solver that cannot take the chosen structure is refused at compile time.
///
/// One `solve` condenses what `change` says changed (the matrix part when the Hessian or the constraint matrices
/// did, or at the first solve; the vector part always), solves the condensed QP, warm-started from this object's
/// previous condensed solution when asked to (for Np = N: from `sol`), expands the solution to the original
/// variables and multipliers, and judges it by the KKT residual of `Problem` (`res_*`, and the status contract
/// with the solver's `kkt_tolerance()`). The box indices (idxbu, idxbx) are read with the matrix part: declare
/// `matrices` when they change.
///
/// \par Allocation
/// every object (condensing workspace, condensed problem and solution, solver) is allocated in the constructor;
/// `solve` does not touch the heap as long as the solver's `solve` does not.
template <class Problem, int Np, template <class> class Solver>
class CondensedSolver {
  using Src = typename Problem::layout;
  static constexpr int N = Problem::N;
  static_assert(std::is_same_v<Problem, OcpQp<Src>>, "CondensedSolver: the problem must be an OcpQp");
  static_assert(N >= 1, "CondensedSolver: the horizon N must be at least 1");
  static_assert(Np >= 0 && Np <= N, "CondensedSolver: Np must be 0 (dense), 1..N-1 (partial condensing) or N (sparse)");
  static_assert(Np == 0 || solver_traits<Solver>::accepts_ocp,
                "CondensedSolver: Np >= 1 gives a stage-wise OcpQp, and this solver takes dense QPs only: choose "
                "Np = 0 (full condensing) for it, or an OCP solver (RiccatiIpm, OcpAdmm) for this Np");
  static_assert(Np != 0 || solver_traits<Solver>::accepts_dense,
                "CondensedSolver: Np = 0 gives a dense QP, and this solver takes OcpQp only: choose 1 <= Np <= N for "
                "it, or a dense solver (DenseIpm, DualActiveSet, GoldfarbIdnani, ProxAlm, OnlineActiveSet, "
                "DenseAdmm) for Np = 0");

 public:
  static constexpr int horizon = N;
  static constexpr int num_blocks = Np;
  static constexpr bool is_dense = (Np == 0);
  static constexpr bool is_sparse = (Np == N);
  using Solution = OcpSolution<Src>;
  /// The condensing (for Np = N, `PartialCondensing<Src, N>`, the identity, named but never run).
  using Condensing = typename detail::CondensingOf<Src, Np>::type;
  using CondensedQp = std::conditional_t<is_sparse, Problem, typename Condensing::Target>;
  using CondensedSolution = std::conditional_t<is_sparse, Solution, typename Condensing::TargetSolution>;
  using QpSolverType = Solver<CondensedQp>;
  using Settings = typename QpSolverType::Settings;

  /// Takes all memory.
  explicit CondensedSolver(const Settings& settings = {}) {
    if constexpr (is_dense) {
      constexpr auto nv = CondensedQp::kNv, neq = CondensedQp::kNeq, nin = CondensedQp::kNin;
      cond_ = std::make_unique<Condensing>();
      cqp_ = std::make_unique<CondensedQp>(nv, neq, nin);
      csol_ = std::make_unique<CondensedSolution>(nv, neq, nin);
      solver_ = std::make_unique<QpSolverType>(nv, neq, nin, settings);
    } else {
      if constexpr (!is_sparse) {
        cond_ = std::make_unique<Condensing>();
        cqp_ = std::make_unique<CondensedQp>();
        csol_ = std::make_unique<CondensedSolution>();
      }
      solver_ = std::make_unique<QpSolverType>(settings);
    }
  }

  /// Condense (the matrix part when `change.hessian` or `change.matrices`, or at the first solve), solve, expand
  /// into `sol`. `ws` starts the solver from the previous condensed solution (Np = N: from `sol`).
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone,
                  ProblemChange change = {}) noexcept {
    Stopwatch sw;
    SolveInfo info;
    if constexpr (is_sparse) {
      condense_us_ = 0.0;
      info = solve_declaring(*solver_, qp, sol, ws, change);
      solve_us_ = 1e6 * sw.elapsed();
      expand_us_ = 0.0;
    } else {
      const bool matrices = change.hessian || change.matrices || !matrices_condensed_;
      if (matrices) cond_->condense_matrices(qp, *cqp_);
      cond_->condense_vectors(qp, *cqp_);
      matrices_condensed_ = true;
      condense_us_ = 1e6 * sw.elapsed();
      sw.restart();
      // The condensed Hessian and rows both mix the cost with the dynamics; the condensed bounds hold b and x0.
      info = solve_declaring(*solver_, *cqp_, *csol_, ws, ProblemChange{matrices, matrices, true});
      solve_us_ = 1e6 * sw.elapsed();
      sw.restart();
      cond_->expand(qp, *csol_, sol);
      // The contract holds for the problem the user posed, not only for the condensed one the solver saw.
      apply_contract(info, kkt_residual(qp, sol), solver_->kkt_tolerance());
      expand_us_ = 1e6 * sw.elapsed();
    }
    return info;
  }

  /// The problem the solver saw in the last solve and its solution (for Np = N: none is kept, see `solve`). The
  /// solution may be overwritten, e.g. with a saved start for the next warm solve.
  [[nodiscard]] const CondensedQp& condensed_problem() const noexcept
    requires(!is_sparse)
  {
    return *cqp_;
  }
  [[nodiscard]] CondensedSolution& condensed_solution() noexcept
    requires(!is_sparse)
  {
    return *csol_;
  }
  [[nodiscard]] const CondensedSolution& condensed_solution() const noexcept
    requires(!is_sparse)
  {
    return *csol_;
  }

  [[nodiscard]] QpSolverType& solver() noexcept { return *solver_; }
  [[nodiscard]] Settings& settings() noexcept { return solver_->settings(); }
  /// The status contract's tolerances (the solver's).
  [[nodiscard]] auto kkt_tolerance() const noexcept { return solver_->kkt_tolerance(); }

  /// Wall times of the last solve's phases in microseconds (condense: 0 for Np = N; expand includes the residual
  /// of the status contract).
  [[nodiscard]] double condense_us() const noexcept { return condense_us_; }
  [[nodiscard]] double solve_us() const noexcept { return solve_us_; }
  [[nodiscard]] double expand_us() const noexcept { return expand_us_; }

 private:
  std::unique_ptr<Condensing> cond_;
  std::unique_ptr<CondensedQp> cqp_;
  std::unique_ptr<CondensedSolution> csol_;
  std::unique_ptr<QpSolverType> solver_;
  bool matrices_condensed_ = false;
  double condense_us_ = 0.0, solve_us_ = 0.0, expand_us_ = 0.0;
};

}  // namespace legqp
