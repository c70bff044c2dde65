#pragma once
/// \file solver.hpp
/// \brief What makes a class a legqp solver policy: the C++20 concepts and the structure traits.
///
/// A solver is a class template over the problem type (`RiccatiIpm<OcpQp<L>>`, `DualActiveSet<DenseQp<n, me, mi>>`).
/// It owns all its memory (taken in the constructor), exposes `Settings`, and solves with
/// `SolveInfo solve(const Problem&, Solution&, WarmStart) noexcept` without heap allocation, exceptions or
/// virtual calls. `solver_traits<Solver>` says which problem structures the template accepts, so that
/// problem templates such as `ConvexMpc<N, Np, Solver>` can refuse a mismatch with a clear static_assert.

#include <concepts>
#include <utility>

#include "legqp/core/status.hpp"

namespace legqp {

/// \brief Which structures a solver template accepts. Specialise for every solver template:
/// `template <> struct solver_traits<RiccatiIpm> { static constexpr bool accepts_ocp = true, accepts_dense = false; };`
template <template <class> class Solver>
struct solver_traits {
  static constexpr bool accepts_ocp = false;    ///< takes OcpQp (sparse or partially condensed)
  static constexpr bool accepts_dense = false;  ///< takes DenseQp (fully condensed, WBC)
};

/// \brief The contract every solver instance meets.
template <class S>
concept QpSolver = requires(S s, const typename S::Problem& qp, typename S::Solution& sol, WarmStart ws) {
  typename S::Settings;
  { s.solve(qp, sol, ws) } noexcept -> std::same_as<SolveInfo>;
  { s.settings() } -> std::same_as<typename S::Settings&>;
  { std::as_const(s).kkt_tolerance() } noexcept;  ///< the status contract's tolerances (a KktTolerance)
};

/// Solves with `change` declared to solvers that take a `ProblemChange` (RiccatiIpm), plainly otherwise: a problem
/// template calls every policy the same way.
template <class S, class Qp, class Sol>
SolveInfo solve_declaring(S& solver, const Qp& qp, Sol& sol, WarmStart ws, ProblemChange change) noexcept {
  if constexpr (requires { solver.solve(qp, sol, ws, change); }) {
    return solver.solve(qp, sol, ws, change);
  } else {
    return solver.solve(qp, sol, ws);
  }
}

}  // namespace legqp
