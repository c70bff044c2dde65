#pragma once
/// \file convex_mpc.hpp
/// \brief `ConvexMpc<N, Np, Solver>`: the SRBD MPC of one control cycle, structure chosen at compile time.
///
/// Builds the sparse MPC QP (`SrbdMpcBuilder<N>`) and runs `CondensedSolver<Problem, Np, Solver>` on it: condensed
/// as Np says (Np = N: sparse, solved as built; 1 <= Np < N: partial condensing into Np blocks; Np = 0: full
/// condensing to a dense QP), solved with `Solver<CondensedQp>`, expanded back to the original variables; hands
/// out the first forces and the predicted states. A solver that cannot take the chosen structure is refused at
/// compile time.

#include <memory>
#include <utility>

#include "legqp/condensing/condensed_solver.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/mpc/srbd_mpc.hpp"
#include "legqp/qp/kkt.hpp"

namespace legqp {

/// \brief Convex single-rigid-body MPC with horizon N, condensing level Np and a solver template.
/// \tparam N horizon, \tparam Np 0 (dense), 1..N-1 (partially condensed), N (sparse),
/// \tparam Solver a solver template (`RiccatiIpm`, `OcpAdmm` for Np >= 1; `DualActiveSet`, `GoldfarbIdnani`,
/// `DenseIpm`, ... for Np = 0), see `solver_traits`.
///
/// \par Allocation
/// every object (problem, condensed problem, solutions, condensing workspace, solver) is allocated once in the
/// constructor; `solve` does not touch the heap as long as the solver's `solve` does not.
template <int N, int Np, template <class> class Solver>
class ConvexMpc {
  static_assert(N >= 1, "ConvexMpc: the horizon N must be at least 1");

 public:
  static constexpr int horizon = N;
  static constexpr int num_blocks = Np;
  static constexpr bool is_dense = (Np == 0);
  static constexpr bool is_sparse = (Np == N);
  using Builder = SrbdMpcBuilder<N>;
  using Input = MpcInput<N>;
  using Layout = MpcLayout<N>;
  using Problem = OcpQp<Layout>;               ///< the sparse MPC QP
  using ProblemSolution = OcpSolution<Layout>;
  /// The condense -> solve -> expand of every cycle (it refuses a solver that cannot take the structure Np gives).
  using Core = CondensedSolver<Problem, Np, Solver>;
  using Condensing = typename Core::Condensing;
  using CondensedQp = typename Core::CondensedQp;
  using CondensedSolution = typename Core::CondensedSolution;
  using QpSolverType = typename Core::QpSolverType;
  using Settings = typename Core::Settings;

  /// Takes all memory. The weights and the model can be changed later through `builder()`.
  explicit ConvexMpc(const SrbdParams& params = {}, const MpcWeights& weights = MpcWeights::move(),
                     const Settings& settings = {})
      : builder_(params, weights),
        qp_(std::make_unique<Problem>()),
        sol_(std::make_unique<ProblemSolution>()),
        core_(std::make_unique<Core>(settings)) {}

  /// One MPC cycle: build (matrices and vectors), condense, solve, expand. `ws` is passed to the solver, which
  /// starts from the previous cycle's (condensed) solution when asked to. The returned `res_*` are the KKT
  /// residuals of the sparse problem at the expanded solution, and `kSolved` means they are within the solver's
  /// `kkt_tolerance()` (otherwise `kSolvedInaccurate`).
  SolveInfo solve(const Input& in, WarmStart ws = WarmStart::kNone) noexcept { return run(in, true, ws); }

  /// As `solve`, for an input whose matrix part (yaw, contacts, footholds, weights) is the one of the last
  /// `solve`: only x0, the reference and the bounds are rebuilt and recondensed.
  SolveInfo solve_vectors_only(const Input& in, WarmStart ws = WarmStart::kNone) noexcept {
    return run(in, false, ws);
  }

  /// As `solve`, for a sparse problem given whole (a recorded one, say) instead of built from an input: it is
  /// copied in (no allocation: fixed-size data), condensed, solved and expanded like a built one.
  SolveInfo solve_problem(const Problem& qp, WarmStart ws = WarmStart::kNone) noexcept {
    *qp_ = qp;
    build_us_ = 0.0;
    return run_condensed(true, ws);
  }

  /// Forces of the first step u_0 (12: FL, FR, RL, RR, world frame x, y, z each).
  [[nodiscard]] const Vec<kSrbdNu>& first_forces() const noexcept { return sol_->template stage<0>().u; }
  /// Predicted state x_k, k = 1..N (k = 0 is the given state).
  [[nodiscard]] const Vec<kSrbdNx>& predicted_state(int k) const noexcept {
    LEGQP_ASSERT(k >= 0 && k <= N, "ConvexMpc::predicted_state: k out of range");
    const Vec<kSrbdNx>* x = nullptr;
    for_each_stage(
        [&](int j, const auto& s) {
          if (j == k) x = &s.x;
        },
        sol_->stages);
    return *x;
  }
  /// Forces of step k = 0..N-1.
  [[nodiscard]] const Vec<kSrbdNu>& predicted_forces(int k) const noexcept {
    LEGQP_ASSERT(k >= 0 && k < N, "ConvexMpc::predicted_forces: k out of range");
    const Vec<kSrbdNu>* u = nullptr;
    for_each_stage(
        [&](int j, const auto& s) {
          if constexpr (std::remove_cv_t<std::remove_reference_t<decltype(s)>>::nu > 0) {
            if (j == k) u = &s.u;
          }
        },
        sol_->stages);
    return *u;
  }

  /// The sparse QP of the last cycle and its (expanded) solution: judge accuracy here, with `kkt_residual`.
  [[nodiscard]] const Problem& problem() const noexcept { return *qp_; }
  [[nodiscard]] const ProblemSolution& solution() const noexcept { return *sol_; }
  /// The problem the solver saw (for Np = N, the sparse problem itself) and its solution.
  [[nodiscard]] const CondensedQp& condensed_problem() const noexcept {
    if constexpr (is_sparse) return *qp_; else return core_->condensed_problem();
  }
  [[nodiscard]] const CondensedSolution& condensed_solution() const noexcept {
    if constexpr (is_sparse) return *sol_; else return std::as_const(*core_).condensed_solution();
  }
  /// Objective of the sparse problem at the expanded solution.
  [[nodiscard]] double objective() const noexcept { return legqp::objective(*qp_, *sol_); }

  [[nodiscard]] Builder& builder() noexcept { return builder_; }
  [[nodiscard]] QpSolverType& solver() noexcept { return core_->solver(); }
  [[nodiscard]] Settings& settings() noexcept { return core_->settings(); }

  /// Wall times of the last cycle's phases in microseconds.
  [[nodiscard]] double build_us() const noexcept { return build_us_; }
  [[nodiscard]] double condense_us() const noexcept { return core_->condense_us(); }
  [[nodiscard]] double solve_us() const noexcept { return core_->solve_us(); }
  [[nodiscard]] double expand_us() const noexcept { return core_->expand_us(); }

 private:
  SolveInfo run(const Input& in, bool matrices, WarmStart ws) noexcept {
    Stopwatch sw;
    if (matrices) builder_.set_matrices(in, *qp_);
    builder_.set_vectors(in, *qp_);
    build_us_ = 1e6 * sw.elapsed();
    return run_condensed(matrices, ws);
  }

  /// Condense, solve, expand the problem in qp_. Without the matrix part rebuilt, the weights and the dynamics
  /// are the last cycle's: only the bounds (and the vectors) are declared changed.
  SolveInfo run_condensed(bool matrices, WarmStart ws) noexcept {
    return core_->solve(*qp_, *sol_, ws, ProblemChange{matrices, matrices, true});
  }

  Builder builder_;
  std::unique_ptr<Problem> qp_;
  std::unique_ptr<ProblemSolution> sol_;
  std::unique_ptr<Core> core_;
  double build_us_ = 0.0;
};

}  // namespace legqp
