#pragma once
/// \file riccati_ipm.hpp
/// \brief Primal-dual interior-point solver for OCP QPs with a Riccati recursion on fixed-size stage
/// blocks (HPIPM-class, with HPIPM's modes speed_abs / speed / balance / robust).
///
/// Method: Mehrotra predictor-corrector with HPIPM's conditional corrector and fraction-to-boundary
/// rule, on the "delta" Newton system (residual right-hand side). Before iterating, the structure is
/// analysed: inputs fixed by lbu == ubu become equalities and are eliminated exactly (their rows and
/// columns of the Riccati system are decoupled), general rows whose value is then fixed are checked and
/// dropped, and infinite bound sides are no constraints. Their multipliers are recovered afterwards from
/// stationarity, so the returned point is a KKT point of the original problem. Deviations from HPIPM are
/// listed in docs/ipm.md.
///
/// Layout: this class holds the method (the solve's sequence and the loop's steps); the Riccati recursion is the
/// kernel layer's (kernels/riccati.hpp), the stage workspace and barrier terms in detail/riccati_ipm_stage.hpp,
/// the structure analysis and the probe's cache in detail/riccati_ipm_structure.hpp, the starts, residuals and
/// solution in detail/riccati_ipm_iterate.hpp, the certificates in detail/riccati_ipm_certificates.hpp.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/kernels/riccati.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/ipm/ipm_core.hpp"
#include "legqp/solvers/ipm_settings.hpp"
#include "legqp/solvers/ocp/detail/riccati_ipm_certificates.hpp"
#include "legqp/solvers/ocp/detail/riccati_ipm_iterate.hpp"
#include "legqp/solvers/ocp/detail/riccati_ipm_stage.hpp"
#include "legqp/solvers/ocp/detail/riccati_ipm_structure.hpp"

namespace legqp {


/// \brief Riccati-recursion interior-point solver for `OcpQp<Layout>` (HPIPM-class).
///
/// \par Allocation
/// none in solve(): the workspace is a per-stage array of blocks owned by the object, fixed-size where they
/// fit and heap-allocated once, in the constructor, where they do not (condensed stages with many inputs).
/// Large horizons make the object large: keep it as a member or on the heap.
/// \par Warm start
/// `kPrimal` keeps u, x of the given solution; `kPrimalDual` keeps u, x, pi and the multipliers (slacks
/// are rebuilt from the primal point).
template <class Qp>
class RiccatiIpm {
 public:
  using Problem = Qp;
  using Layout = typename Qp::layout;
  using Solution = OcpSolution<Layout>;
  using Settings = IpmSettings;

  explicit RiccatiIpm(const IpmSettings& s = IpmSettings::for_mode(IpmMode::kSpeed)) : settings_(s) {}

  IpmSettings& settings() noexcept { return settings_; }
  const IpmSettings& settings() const noexcept { return settings_; }

  /// Solves `qp`; the result (and, for a warm start, the starting point) is in `sol`. `change` says what differs
  /// from the previous solve's problem: unchanged matrices and bounds skip their validation and the structure
  /// analysis, an unchanged Hessian skips its comparison with the one last probed for convexity.
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone,
                  ProblemChange change = ProblemChange::everything()) noexcept {
    Stopwatch clock;
    SolveInfo info;
    // What an earlier solve checked and analysed stands only when that solve got past both.
    if (!data_known_) change = ProblemChange::everything();
    data_known_ = false;
    if (validate(qp, change) != DataCheck::kValid) {
      info.status = Status::kInvalidInput;
      return finish_invalid(qp, sol, info, clock);
    }
    if (change.hessian) detail::riccati_ipm::find_zero_cross_terms(qp, work_);
    if (change.matrices || change.bounds ? !detail::riccati_ipm::analyse(qp, work_, num_sides_)
                                          : !detail::riccati_ipm::dropped_rows_feasible(qp, work_)) {
      info.status = Status::kPrimalInfeasible;
      return finish_invalid(qp, sol, info, clock);
    }
    data_known_ = true;
    // Convexity probe: factorise the equality-constrained problem (no barrier). It also gives the
    // minimiser of that problem, a cold start that satisfies the dynamics. A warm start whose Hessian blocks
    // and fixed inputs are those of the last probed problem skips it once those blocks are known to be
    // positive semidefinite stage by stage (then the problem is convex whatever its A and B): the MPC's case,
    // where each cycle changes the dynamics, the gradient and the bounds but not Q, R and S.
    reg_ = settings_.reg_prim;
    detail::riccati_ipm::set_point_zero(qp, work_);
    const bool hessian_as_seen =
        hessian_seen_ && (change.hessian ? detail::riccati_ipm::same_hessian(qp, work_) : detail::riccati_ipm::same_fixed(work_));
    bool probe_needed = true;
    if (ws != WarmStart::kNone && hessian_as_seen) {
      if (hessian_psd_ < 0) hessian_psd_ = detail::riccati_ipm::stage_blocks_psd(qp, work_) ? 1 : 0;
      probe_needed = hessian_psd_ != 1;
    }
    detail::CholResult probe = detail::CholResult::kOk;
    if (probe_needed) {
      compute_residuals(qp, /*with_ineq=*/false);
      probe = factorize(qp, /*barrier=*/false);
      ++info.factorizations;
      if (probe == detail::CholResult::kIndefinite) {
        hessian_seen_ = false;
        info.status = Status::kNotConvex;
        return finish_invalid(qp, sol, info, clock);
      }
      if (!hessian_as_seen) {
        detail::riccati_ipm::remember_hessian(qp, work_);
        hessian_seen_ = true;
        hessian_psd_ = -1;
      }
    }
    if (ws == WarmStart::kNone) {
      cold_start(qp, probe == detail::CholResult::kOk);
    } else {
      detail::riccati_ipm::load_warm(qp, work_, sol, ws == WarmStart::kPrimalDual, settings_.mu0, settings_.warm_floor);
    }
    reg_ = settings_.reg_prim;

    qp_ = &qp;
    Status st = detail::mehrotra_loop(*this, settings_, clock, info);
    if (ws != WarmStart::kNone && (st == Status::kMaxIterations || st == Status::kNumericalFailure) &&
        !clock.exceeded(settings_.time_budget_s)) {
      // A warm point that stalls is no reason to fail: in the MPC's closed loop a quarter of the warm starts
      // stalled at once (a step collapsing below alpha_min where the contact schedule moved the fixed inputs).
      // Start again from the cold, equality-constrained point; the iterations of both attempts are reported.
      const int warm_iterations = info.iterations;
      detail::riccati_ipm::set_point_zero(qp, work_);
      reg_ = settings_.reg_prim;
      compute_residuals(qp, /*with_ineq=*/false);
      const detail::CholResult cold = factorize(qp, /*barrier=*/false);
      ++info.factorizations;
      cold_start(qp, cold == detail::CholResult::kOk);
      reg_ = settings_.reg_prim;
      st = detail::mehrotra_loop(*this, settings_, clock, info);
      info.iterations += warm_iterations;
    }
    detail::riccati_ipm::write_solution(qp, work_, sol);
    info.objective = objective(qp, sol);
    if (st == Status::kSolved && !sol.all_finite()) st = Status::kNumericalFailure;
    if (st != Status::kSolved && detail::diverging_multipliers(res_, detail::riccati_ipm::largest_multiplier(work_)))
      st = Status::kPrimalInfeasible;
    info.status = st;
    apply_contract(info, kkt_residual(qp, sol), kkt_tolerance());
    info.solve_time_s = clock.elapsed();
    return info;
  }

  /// The status contract's tolerances: the settings' four residual tolerances.
  [[nodiscard]] KktTolerance kkt_tolerance() const noexcept { return settings_.kkt_tolerance(); }

 private:
  // The cold start from the zero point: one Newton step of the equality-constrained problem when its
  // factorisation (the probe's) succeeded, which satisfies the dynamics, then HPIPM's slacks and multipliers.
  void cold_start(const Problem& qp, bool factored) noexcept {
    if (factored) {
      solve_newton(qp, /*barrier=*/false);
      apply_primal_step(1.0);
      apply_dual_step(1.0);
    }
    detail::riccati_ipm::init_slacks(qp, work_, settings_.mu0, /*keep_dual=*/false);
  }

  using Work = StageArray<Layout, detail::RiccatiIpmStage>;
  template <class E>
  friend Status detail::mehrotra_loop(E&, const IpmSettings&, const Stopwatch&, SolveInfo&) noexcept;

  // ---- the pieces the shared Mehrotra loop calls ---------------------------------------------------
  double ipm_residuals() noexcept { return compute_residuals(*qp_, true); }
  bool ipm_converged(double mu) const noexcept { return detail::ipm_converged(settings_, res_, mu); }
  bool ipm_finite() noexcept { return all_finite_iterate(); }
  bool ipm_factorize() noexcept { return factorize(*qp_, true) == detail::CholResult::kOk; }
  void ipm_raise_reg() noexcept { reg_ = std::max(reg_ * 100.0, 1e-10); }
  void ipm_comp_rhs(double target, bool second_order) noexcept { set_comp_rhs(target, second_order); }
  void ipm_newton() noexcept { solve_newton(*qp_, true); }
  void ipm_step_lengths(double& ap, double& ad) noexcept { step_lengths(ap, ad); }
  double ipm_trial_mu(double ap, double ad) noexcept { return trial_mu(ap, ad); }
  void ipm_store_corr() noexcept { store_corr(); }
  std::optional<Status> ipm_infeasibility() noexcept { return detail::riccati_ipm::certificate(*qp_, work_); }
  void ipm_update(double ap, double ad) noexcept {
    apply_primal_step(ap);
    apply_dual_step(ad);
  }

  // ---- Newton system: the kernel's Riccati recursion with the barrier terms -----------------------
  detail::CholResult factorize(const Problem& qp, bool barrier) noexcept {
    return detail::riccati_factorize(qp.stages, work_, [&](const auto& st, auto& w, auto& Rt, auto& Stt, auto& Qt) {
      return detail::ipm_barrier_blocks(st, w, reg_, barrier, Rt, Stt, Qt);
    });
  }

  // Complementarity right-hand side: rm = lam t (+ dt_aff dlam_aff) - target on real sides.
  void set_comp_rhs(double target, bool second_order) noexcept {
    for_each_stage([&](int, auto& w) { w.comp_rhs(target, second_order); }, work_);
  }

  void store_corr() noexcept {
    for_each_stage([&](int, auto& w) { w.store_corr(); }, work_);
  }

  // Solves the Newton system with the current factorisation and right-hand sides; fills the step.
  void solve_newton(const Problem& qp, bool barrier) noexcept {
    detail::riccati_solve(qp.stages, work_, [&](const auto& st, const auto& w, auto& gu, auto& gx) {
      detail::ipm_reduced_gradient(st, w, barrier, gu, gx);
    });
    if (barrier) for_each_stage([&](int, const auto& st, auto& w) { detail::ipm_side_step(st, w); }, qp.stages, work_);
  }

  double compute_residuals(const Problem& qp, bool with_ineq) noexcept {
    mu_ = detail::riccati_ipm::compute_residuals(qp, work_, with_ineq, num_sides_, res_);
    return mu_;
  }

  void step_lengths(double& ap, double& ad) noexcept {
    ap = 1.0;
    ad = 1.0;
    for_each_stage([&](int, auto& w) { w.step_lengths(ap, ad); }, work_);
    if (!settings_.split_step) ap = ad = std::min(ap, ad);
  }

  double trial_mu(double ap, double ad) noexcept {
    if (num_sides_ == 0) return 0.0;
    double s = 0.0;
    for_each_stage([&](int, auto& w) { s += w.trial_comp(ap, ad); }, work_);
    return s / num_sides_;
  }

  void apply_primal_step(double a) noexcept {
    for_each_stage(
        [&](int k, auto& w) {
          w.u += a * w.du;
          if (k > 0) w.x += a * w.dx;
          w.step_slacks(a);
        },
        work_);
  }
  void apply_dual_step(double a) noexcept {
    for_each_stage(
        [&](int, auto& w) {
          w.pi += a * w.dpi;
          w.step_multipliers(a);
        },
        work_);
  }

  bool all_finite_iterate() noexcept {
    bool ok = true;
    for_each_stage(
        [&](int, auto& w) {
          ok = ok && legqp::all_finite(w.u) && legqp::all_finite(w.x) && legqp::all_finite(w.pi) && w.finite();
        },
        work_);
    return ok && std::isfinite(mu_);
  }

  SolveInfo finish_invalid(const Problem& qp, Solution& sol, SolveInfo& info, const Stopwatch& clock) noexcept {
    for_each_stage(
        [&](int k, auto& s) {
          s = std::remove_cvref_t<decltype(s)>{};
          if (k == 0 && legqp::all_finite(qp.x0)) detail::riccati_ipm::set_x0_sol(qp, s);
        },
        sol.stages);
    info.solve_time_s = clock.elapsed();
    return info;
  }

  IpmSettings settings_;
  const Problem* qp_ = nullptr;
  Work work_;
  int num_sides_ = 0;
  double reg_ = 0.0;
  bool data_known_ = false;    // the last solve validated and analysed its problem (ProblemChange may skip both)
  bool hessian_seen_ = false;  // the *_seen blocks hold the Hessian of the last probed problem
  int hessian_psd_ = -1;       // whether its stage blocks are positive semidefinite: -1 not checked yet, 0, 1
  double mu_ = 0.0;
  detail::IpmResidualNorms res_;
};

/// RiccatiIpm takes stage-wise (sparse or partially condensed) OCP QPs.
template <>
struct solver_traits<RiccatiIpm> {
  static constexpr bool accepts_ocp = true;
  static constexpr bool accepts_dense = false;
};

}  // namespace legqp
