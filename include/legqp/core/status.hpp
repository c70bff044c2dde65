#pragma once
/// \file status.hpp
/// \brief Solver outcome codes and the per-solve report shared by every legqp solver.

#include <cstdint>
#include <string_view>

namespace legqp {

/// \brief Outcome of a solve. Every solver returns one; `kSolved` is the only success.
///
/// The contract (docs/status.md): `kSolved` only when the KKT residual of the problem given to `solve()`
/// (`legqp::kkt_residual`: stationarity, equality, inequality, complementarity, infinity norms) is within the
/// tolerances the solver was given (`kkt_tolerance()` of each solver). A point whose own exit test passed but
/// whose KKT residual did not is `kSolvedInaccurate`. A solver never reports either with a NaN or Inf in its
/// output.
enum class Status : std::uint8_t {
  kNotRun = 0,          ///< solve() has not been called yet
  kSolved,              ///< converged to the requested tolerances
  kMaxIterations,       ///< iteration limit reached before convergence
  kTimeLimit,           ///< time budget exhausted before convergence
  kPrimalInfeasible,    ///< the constraints admit no point (certificate found or data contradictory)
  kDualInfeasible,      ///< the objective is unbounded below on the feasible set
  kNotConvex,           ///< a Hessian block that must be positive (semi)definite is not
  kInvalidInput,        ///< NaN/Inf in the data, lower > upper, or an inconsistent layout
  kNumericalFailure,    ///< factorisation breakdown, step too short, NaN in the iterates
  kSolvedInaccurate,    ///< the method's exit test passed, the KKT residual of the problem did not (OSQP's name)
};

/// \brief Short, stable name of a status (used by the CLI and the benchmark JSON).
constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::kNotRun: return "not_run";
    case Status::kSolved: return "solved";
    case Status::kMaxIterations: return "max_iterations";
    case Status::kTimeLimit: return "time_limit";
    case Status::kPrimalInfeasible: return "primal_infeasible";
    case Status::kDualInfeasible: return "dual_infeasible";
    case Status::kNotConvex: return "not_convex";
    case Status::kInvalidInput: return "invalid_input";
    case Status::kNumericalFailure: return "numerical_failure";
    case Status::kSolvedInaccurate: return "solved_inaccurate";
  }
  return "unknown";
}

/// \brief What `validate` found in a problem's data: valid, or the first kind of defect. A solver answers every
/// defect with `Status::kInvalidInput`; the kind says which check failed.
enum class DataCheck : std::uint8_t {
  kValid = 0,
  kNotFinite,     ///< NaN or Inf in a matrix, a gradient, an offset or x0
  kBadBounds,     ///< a NaN bound, lower > upper, or +inf as a lower / -inf as an upper bound
  kBadIndex,      ///< a box index outside its stage's inputs or states
  kNotSymmetric,  ///< a Hessian that is not symmetric to 1e-9 relative
  kBadShape,      ///< a matrix whose size does not match the problem's
};

/// \brief Short, stable name of a data check's outcome.
constexpr std::string_view to_string(DataCheck c) noexcept {
  switch (c) {
    case DataCheck::kValid: return "valid";
    case DataCheck::kNotFinite: return "not_finite";
    case DataCheck::kBadBounds: return "bad_bounds";
    case DataCheck::kBadIndex: return "bad_index";
    case DataCheck::kNotSymmetric: return "not_symmetric";
    case DataCheck::kBadShape: return "bad_shape";
  }
  return "unknown";
}

/// \brief What a solve reports besides its solution: status, effort and the solver's own residuals.
///
/// `res_*` are `legqp::kkt_residual` of the returned point in the problem the solver was given (unscaled, even where
/// the method works on a scaled copy); `ConvexMpc` replaces them by those of the original sparse MPC problem.
struct SolveInfo {
  Status status = Status::kNotRun;
  int iterations = 0;          ///< outer iterations of the method
  int factorizations = 0;      ///< matrix factorisations performed in this solve
  double objective = 0.0;      ///< objective of the returned point (problem as given to the solver)
  double res_stat = 0.0;       ///< KKT stationarity residual (inf-norm)
  double res_eq = 0.0;         ///< KKT equality / dynamics residual (inf-norm)
  double res_ineq = 0.0;       ///< largest bound or row violation
  double res_comp = 0.0;       ///< largest |lam * slack|, negative multiplier or multiplier on an absent side
  double solve_time_s = 0.0;   ///< wall time of solve() measured by the solver

  [[nodiscard]] constexpr bool ok() const noexcept { return status == Status::kSolved; }
  /// A point a controller may apply: solved, or solved to the method's own test only (`kSolvedInaccurate`).
  [[nodiscard]] constexpr bool usable() const noexcept {
    return status == Status::kSolved || status == Status::kSolvedInaccurate;
  }
};

/// \brief How a solve starts: from scratch, or from the point already held in the solution argument.
enum class WarmStart : std::uint8_t {
  kNone = 0,       ///< cold start (the method's own initialisation)
  kPrimal,         ///< keep the primal variables of the given solution
  kPrimalDual,     ///< keep primal variables and multipliers (and the active set where the method has one)
};

/// \brief What the caller changed in the problem since the previous `solve()` of the same solver object, so that
/// a warm-started controller pays only for what changed (qpOASES' hotstart, OSQP's update_q against update_P).
///
/// The vectors (gradients, dynamics offsets, x0) may always change. A solver that takes a `ProblemChange` skips
/// the validation and the analysis of the parts declared unchanged; the default promises nothing. A promise that
/// is not kept is the caller's error: the result can then be wrong, but the final KKT check of the problem as
/// passed still runs, so a NaN is never reported as solved. The first solve of an object, and the one after a
/// solve that found invalid data, check everything whatever is declared. RiccatiIpm takes one; DualActiveSet's and
/// GoldfarbIdnani's `reuse_matrices` setting is the standing form of the same promise for H, A and C.
struct ProblemChange {
  bool hessian = true;   ///< the cost's matrices (OCP: Q, R, S; dense: H)
  bool matrices = true;  ///< the constraint matrices (OCP: A, B, C, D; dense: A, C)
  bool bounds = true;    ///< bound values and box indices (OCP: lbu..ug, idxbu, idxbx; dense: lb..ub, lbC, ubC)

  /// Nothing promised: every part may have changed.
  static constexpr ProblemChange everything() noexcept { return {}; }
  /// Only the vectors changed: the same matrices and bounds (an MPC re-solved from a new state and reference).
  static constexpr ProblemChange vectors_only() noexcept { return {false, false, false}; }
  /// The cost's matrices kept, the rest may change (a closed-loop MPC: new dynamics and contact bounds).
  static constexpr ProblemChange same_hessian() noexcept { return {false, true, true}; }
};

}  // namespace legqp
