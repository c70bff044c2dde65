#pragma once
/// \file ocp_admm.hpp
/// \brief OSQP-class ADMM on the stage structure of an OcpQp; the x-update is a Riccati recursion whose
/// factorisation is cached and reused while the matrices and rho stay the same.
///
/// Splitting: the dynamics are kept exact inside the x-update (an equality-constrained stage-wise QP, solved by
/// Riccati), every other row (input and state boxes, general rows C x + D u) is an ADMM row with OSQP's
/// projection, over-relaxation and dual update. With the dynamics as hard rows the x-update is OSQP's
/// quasi-definite KKT system with an infinite rho on those rows, which a Riccati recursion solves in O(N).
///
/// Layout: this class holds the method (its API, and the steps that the shared ADMM sequence,
/// detail::admm::Driver in admm/admm_common.hpp, calls in turn); the stage storage and the row operator are in
/// detail/ocp_admm_stage.hpp, the change detection, convexity test and Ruiz scaling in detail/ocp_admm_setup.hpp,
/// the x-update on the kernel's Riccati recursion in detail/ocp_admm_riccati.hpp, the starts, the ADMM step,
/// the residuals and the solution in detail/ocp_admm_iterate.hpp, the certificates in
/// detail/ocp_admm_certificates.hpp and the polish in detail/ocp_admm_polish.hpp.

#include <algorithm>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/admm/admm_common.hpp"
#include "legqp/solvers/admm_settings.hpp"
#include "legqp/solvers/ipm/ipm_core.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_certificates.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_iterate.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_polish.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_riccati.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_setup.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_stage.hpp"

namespace legqp {

template <class Qp>
class OcpAdmm;

/// \brief OSQP's ADMM on an `OcpQp<Layout>` (any layout: sparse, partially condensed, x_0 given or eliminated).
///
/// The x-update solves the stage-wise KKT system by a Riccati recursion that is factorised once per rho and reused
/// over iterations and over solves while A, B, Q, S, R, C, D, the box indices, the row classes and rho are unchanged
/// (`SolveInfo::factorizations` counts refactorisations). Equality rows (lbu == ubu, lg == ug) take OSQP's rho_eq;
/// x_0 is data. Ruiz scaling, adaptive rho, termination every `check_termination` iterations, primal/dual
/// infeasibility certificates and an allocation-free polish are OSQP's. Multipliers follow HPIPM's signs:
/// lam_u = max(y, 0), lam_l = max(-y, 0), and pi solves the state stationarity rows exactly.
///
/// \par Sequence of solve()
/// (detail::admm::Driver, shared with DenseAdmm) validate the problem; when its matrices differ from those of the
/// last setup, cache them, test convexity, equilibrate (Ruiz, cost scaling) and scale the matrices; scale the
/// vectors and classify the rows; set rho per row and refactorise when rho, sigma or a row class changed; start
/// (cold or warm); iterate the ADMM step, with residuals, termination and certificates every
/// `check_termination` iterations and rho adaptation every `adaptive_rho_interval`; polish a solved point (with
/// `polish` set); write
/// the unscaled solution and apply the status contract.
///
/// \par Allocation
/// none in solve(): all storage is part of the object, fixed-size where a block fits `kFixedStorageMaxElements`
/// and heap-allocated once, in the constructor, where it does not (condensed stages with many inputs and rows:
/// N = 20, Np = 1 has 240 inputs and 320 general rows in one stage). Make it a member or put it on the heap.
template <class Layout>
class OcpAdmm<OcpQp<Layout>> : public detail::admm::SolverState {
 public:
  using Problem = OcpQp<Layout>;
  using Solution = OcpSolution<Layout>;
  using Settings = AdmmSettings;

  explicit OcpAdmm(const AdmmSettings& settings = {}) : detail::admm::SolverState(settings) {}

  /// Solves `qp`. `ws = kPrimal` starts from sol's u, x; `kPrimalDual` also from its multipliers; both keep the
  /// adapted rho of the previous solve. `kNone` starts from zero with `settings().rho`.
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    return detail::admm::Driver::solve(*this, qp, sol, ws);
  }

 private:
  using Work = StageArray<Layout, detail::OcpAdmmStage>;
  using Factors = StageArray<Layout, detail::OcpAdmmFactor>;
  static constexpr int nx0 = Problem::nx0;

  friend struct detail::admm::Driver;

  // ---- the steps the Driver calls, in its order --------------------------------------------------------------

  bool inputs_ok(const Problem& qp, const Solution&) const noexcept { return validate(qp) == DataCheck::kValid; }

  // Setup, when the matrices differ from those of the last setup: cache them, test convexity, equilibrate
  // (Ruiz and cost scaling into c_), scale the matrices.
  bool matrices_changed(const Problem& qp) const noexcept { return detail::ocp_admm::matrices_changed(qp, w_); }
  void copy_matrices(const Problem& qp) noexcept { detail::ocp_admm::copy_matrices(qp, w_); }
  bool convex() noexcept { return detail::ocp_admm::convex(w_); }
  void ruiz(const Problem& qp) noexcept { detail::ocp_admm::ruiz(qp, w_, settings_.scaling, c_); }
  void scale_matrices() noexcept { detail::ocp_admm::scale_matrices(w_, c_); }

  // Every solve: the scaled vectors and row classes (true when a class changed, or none was set yet), x_0.
  bool scale_vectors(const Problem& qp) noexcept {
    const bool changed = detail::ocp_admm::scale_vectors(qp, w_, c_);
    if constexpr (nx0 > 0) x0_ = qp.x0;
    return changed || !kinds_valid_;
  }

  // Rho per row and the x-update's factorisation, redone when rho, sigma or a row class changed.
  void set_rho_vector() noexcept {
    detail::ocp_admm::set_rho_vector(w_, rho_, settings_);
    kinds_valid_ = true;
  }
  bool refactor(SolveInfo& info) noexcept {
    ++info.factorizations;
    factor_valid_ = detail::ocp_admm::factorize(w_, fac_, settings_.sigma, false);
    rho_fact_ = rho_;
    sigma_fact_ = settings_.sigma;
    return factor_valid_;
  }

  // The iteration: start, ADMM steps, the periodic residuals and certificates.
  void initialise(const Solution& sol, WarmStart ws) noexcept { detail::ocp_admm::initialise(w_, sol, ws, x0_, c_); }
  void admm_iteration() noexcept {
    detail::ocp_admm::admm_iteration(w_, fac_, x0_, settings_.sigma, settings_.alpha);
  }
  detail::admm::Residuals residuals() noexcept { return detail::ocp_admm::residuals(w_, c_); }
  bool primal_infeasible() noexcept { return detail::ocp_admm::primal_infeasible(w_, settings_.eps_prim_inf); }
  bool dual_infeasible() noexcept { return detail::ocp_admm::dual_infeasible(w_, settings_.eps_dual_inf, c_); }

  // After a solved exit: the polish (kept only when it improves the residuals), then the unscaled solution.
  void polish(SolveInfo& info, detail::admm::Residuals& res) noexcept {
    if (detail::ocp_admm::polish(w_, fac_pol_, x0_, c_, settings_, info, res)) polished_ = true;
  }
  void write_solution(Solution& sol) noexcept { detail::ocp_admm::write_solution(w_, sol, x0_, c_); }
  double objective_of(const Problem& qp, const Solution& sol) const noexcept { return objective(qp, sol); }
  KktResidual kkt_of(const Problem& qp, const Solution& sol) const noexcept { return kkt_residual(qp, sol); }

  Work w_{};           // per-stage storage: matrices last seen, scaling, scaled problem, iterate, polish set
  Factors fac_{};      // the x-update's factorisation with the ADMM's rho
  Factors fac_pol_{};  // the polish's, with 1/delta on the active rows
  Vec<nx0> x0_ = Vec<nx0>::Zero();
  double c_ = 1.0;     // cost scaling
};

/// OcpAdmm takes stage-wise problems (sparse or partially condensed).
template <>
struct solver_traits<OcpAdmm> {
  static constexpr bool accepts_ocp = true;
  static constexpr bool accepts_dense = false;
};

}  // namespace legqp
