#pragma once
/// \file prox_alm.hpp
/// \brief ProxAlm: a proximal augmented-Lagrangian dense QP solver (ProxQP-class).
///
/// Outer loop: proximal method of multipliers on
///   min 1/2 x'Hx + g'x  s.t.  Ax = b, lg <= Cx <= ug, lb <= x <= ub
/// with primal proximal weight rho and dual proximal weights mu_eq, mu_in (ProxQP's convention: a smaller mu is
/// a stiffer penalty), and ProxQP's BCL rule deciding whether to accept the multipliers or tighten mu.
/// Inner loop: semismooth Newton on the (strongly convex, piecewise-quadratic) proximal augmented Lagrangian
///   phi(x) = f(x) + rho/2 |x - x_e|^2 + 1/(2 mu_eq) |Ax - b + mu_eq y_e|^2
///            + 1/(2 mu_in) sum_i ([c_i x - u_i + mu_in z_e,i]_+^2 + [c_i x - l_i + mu_in z_e,i]_-^2),
/// with an exact line search (phi' along the direction is piecewise linear and monotone; its root is found by
/// walking the breakpoints). The Newton matrix H + rho I + A'A/mu_eq + C_act'C_act/mu_in (+ active bounds / mu_in)
/// is factorised in its quasi-definite primal-dual form [[H + rho I + D_b/mu_in, A', C_act'], [A, -mu_eq I, 0],
/// [C_act, 0, -mu_in I]] (better conditioned than the primal form when mu is small); the variable bounds are
/// eliminated into the (1,1) block since they only add a diagonal. The factorisation is reused while the active set
/// and mu do not change, and refactorised otherwise (ProxQP instead updates its LDL' by row insertion/deletion).
///
/// Singular H is fine (the proximal term makes every inner problem strongly convex). Infeasibility is detected with
/// ProxQP's criteria: on the multiplier step (dy, dz) of an inner solve for primal infeasibility, on the primal step
/// dx of an outer iteration for dual infeasibility (unbounded objective).
///
/// Ruiz equilibration as ProxQP's preconditioner, but only for badly scaled data (`scaling_spread`), so that
/// well-scaled problems are solved exactly as posed; on a scaled problem ProxQP's test reads the scaled residuals
/// and the contract the original ones. Not carried over from ProxQP: the GPDAL merit variant (the primal merit
/// above is PDAL with the dual variables eliminated) and the closest-feasible mode.
///
/// Layout: this class runs the outer loop (solve_once); the state, the Newton system, the line search and the
/// inner solve are detail::ProxAlmSystem's (detail/prox_alm_system.hpp), the settings in prox_alm_settings.hpp.

#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/solvers/dense/detail/dense_input.hpp"
#include "legqp/solvers/dense/detail/prox_alm_system.hpp"
#include "legqp/solvers/prox_alm_settings.hpp"

namespace legqp {

/// \brief Proximal augmented-Lagrangian solver over `DenseQp<NV, NEQ, NIN>` (ProxQP-class).
///
/// All memory is taken in the constructor; `solve()` does not allocate. Warm start: `WarmStart::kPrimalDual` starts
/// from the primal-dual point in the solution argument and keeps the penalties of the previous solve
/// (ProxQP's WARM_START_WITH_PREVIOUS_RESULT); `kPrimal` keeps x only; `kNone` uses ProxQP's equality-constrained
/// initial guess.
template <class Qp>
class ProxAlm : private detail::ProxAlmSystem<Qp> {
  // The system's state and steps this class's method uses.
  using System = detail::ProxAlmSystem<Qp>;
  using System::ata_ready_, System::complementarity, System::dual_infeasible, System::equil_, System::export_point,
      System::factored_, System::force_primal_dual_, System::gap_ok, System::have_mu_, System::hnorm_, System::info_,
      System::inner_solve, System::inner_total_, System::kContractRounds, System::kkt_ws_, System::mu_eq_,
      System::mu_in_, System::n_, System::neq_, System::nin_, System::primal_infeasible, System::residuals,
      System::rho_, System::scaled_, System::settings_, System::ssol_, System::start_point, System::x_, System::xe_,
      System::y_, System::ye_, System::z_, System::zb_, System::zbe_, System::ze_;

 public:
  using Problem = Qp;
  using Solution = DenseSolution<Qp::kNv, Qp::kNeq, Qp::kNin>;
  using Settings = ProxAlmSettings;
  static constexpr int NV = Qp::kNv, NEQ = Qp::kNeq, NIN = Qp::kNin;

  explicit ProxAlm(int nv = NV, int neq = NEQ, int nin = NIN, const Settings& settings = {})
      : detail::ProxAlmSystem<Qp>(nv, neq, nin, settings) {}

  Settings& settings() noexcept { return settings_; }
  const Settings& settings() const noexcept { return settings_; }
  /// Newton (inner) iterations of the last solve; SolveInfo::iterations counts outer iterations.
  [[nodiscard]] int inner_iterations() const noexcept { return inner_total_; }
  /// Current penalties (after the last solve).
  [[nodiscard]] double mu_eq() const noexcept { return mu_eq_; }
  [[nodiscard]] double mu_in() const noexcept { return mu_in_; }

  /// The status contract's tolerances: `kkt_tol` for all four residuals.
  [[nodiscard]] KktTolerance kkt_tolerance() const noexcept { return KktTolerance::uniform(settings_.kkt_tol); }

  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    SolveInfo info = solve_once(qp, sol, ws, true);
    if (scaled_ && info.status == Status::kSolvedInaccurate) {
      // Solved on the scaled problem but short of the contract in the caller's units (the rounding of multipliers
      // that the scaling made large): more rounds on the problem as posed, from that point.
      const SolveInfo first = info;
      const int first_inner = inner_total_;
      info = solve_once(qp, sol, WarmStart::kPrimalDual, false);
      info.iterations += first.iterations;
      info.factorizations += first.factorizations;
      info.solve_time_s += first.solve_time_s;
      inner_total_ += first_inner;
    }
    return info;
  }

 private:
  SolveInfo solve_once(const Problem& qp, Solution& sol, WarmStart ws, bool may_scale) noexcept {
    Stopwatch clock;
    SolveInfo info;
    info_ = &info;
    inner_total_ = 0;
    if (!detail::dense_input_ok(qp, sol, n_, neq_, nin_)) {
      info.status = Status::kInvalidInput;
      return finish(qp, sol, info, clock, false);
    }
    const Settings& s = settings_;
    // The iteration runs on `work`: the Ruiz-equilibrated copy when the data are badly scaled, else qp itself.
    scaled_ = may_scale && equil_.equilibrate_if_needed(qp, s.scaling_rounds, s.scaling_spread);
    const Problem& work = scaled_ ? equil_.scaled() : qp;
    if (scaled_ && ws != WarmStart::kNone) equil_.to_scaled(sol, ssol_);
    const double eps_in_min = std::min(s.eps_abs, s.eps_in_min);
    rho_ = s.rho;
    hnorm_ = work.H.cwiseAbs().maxCoeff();
    if (ws != WarmStart::kPrimalDual || !have_mu_) {
      mu_eq_ = s.mu_eq;
      mu_in_ = s.mu_in;
    }
    have_mu_ = true;
    factored_ = false;
    ata_ready_ = false;
    force_primal_dual_ = false;
    start_point(work, scaled_ ? ssol_ : sol, ws, info);

    double eta_ext0 = std::pow(s.mu_update_factor, s.alpha_bcl);
    double eta_ext = eta_ext0;
    double eta_in = 1.0;
    double pri_prev = kInf, dua_prev = kInf;
    int contract_rounds = 0;
    for (int it = 0; it < s.max_iter; ++it) {
      if (clock.exceeded(s.time_budget_s)) {
        info.status = Status::kTimeLimit;
        return finish(qp, sol, info, clock, true);
      }
      double pri = 0, dua = 0, pri_scale = 0, dua_scale = 0;
      residuals(work, pri, dua, pri_scale, dua_scale);
      const double comp = complementarity(work);
      if (!std::isfinite(pri) || !std::isfinite(dua)) {
        info.status = Status::kNumericalFailure;
        return finish(qp, sol, info, clock, true);
      }
      if (pri <= s.eps_abs + s.eps_rel * pri_scale && dua <= s.eps_abs + s.eps_rel * dua_scale &&
          (!s.check_complementarity || comp <= s.eps_abs + s.eps_rel * std::max(pri_scale, dua_scale)) &&
          gap_ok(work)) {
        // ProxQP's test passed; the contract also wants the KKT residual within kkt_tol. Short of it, go on
        // iterating (the inner tolerance keeps falling) for a few more outer rounds before giving the point as
        // it is (then kSolvedInaccurate).
        export_point(sol);
        if (kkt_tolerance().admits(kkt_residual(qp, sol, kkt_ws_)) || ++contract_rounds > kContractRounds) {
          info.status = Status::kSolved;
          return finish(qp, sol, info, clock, true);
        }
      }
      info.iterations = it + 1;
      // Cold restart (ProxQP): stuck with stiff penalties -> loosen them.
      if (it > 0 && pri >= pri_prev && dua >= dua_prev && mu_in_ <= 1e-5) {
        mu_eq_ = s.cold_reset_mu_eq;
        mu_in_ = s.cold_reset_mu_in;
      }
      pri_prev = pri;
      dua_prev = dua;
      xe_ = x_;
      ye_ = y_;
      ze_ = z_;
      zbe_ = zb_;
      const Status st = inner_solve(work, eta_in, clock);
      if (st != Status::kSolved) {
        info.status = st;
        return finish(qp, sol, info, clock, true);
      }
      if (primal_infeasible(work)) {
        info.status = Status::kPrimalInfeasible;
        return finish(qp, sol, info, clock, false);
      }
      if (dual_infeasible(work)) {
        info.status = Status::kDualInfeasible;
        return finish(qp, sol, info, clock, false);
      }
      double pri_new = 0, dua_new = 0, ps = 0, ds = 0;
      residuals(work, pri_new, dua_new, ps, ds);
      if (pri_new <= eta_ext || inner_total_ > s.safe_guard) {
        eta_ext *= std::pow(mu_in_, s.beta_bcl);
        eta_in = std::max(eta_in * mu_in_, eps_in_min);
      } else {
        // Reject: back to the prox centres' multipliers, stiffer penalties.
        y_ = ye_;
        z_ = ze_;
        zb_ = zbe_;
        const double old_eq = mu_eq_, old_in = mu_in_;
        mu_in_ = std::max(mu_in_ * s.mu_update_factor, s.mu_min_in);
        mu_eq_ = std::max(mu_eq_ * s.mu_update_factor, s.mu_min_eq);
        if (old_eq != mu_eq_ || old_in != mu_in_) factored_ = false;
        eta_ext = eta_ext0 * std::pow(mu_in_, s.alpha_bcl);
        eta_in = std::max(mu_in_, eps_in_min);
      }
    }
    info.status = Status::kMaxIterations;
    return finish(qp, sol, info, clock, true);
  }

  SolveInfo finish(const Problem& qp, Solution& sol, SolveInfo& info, const Stopwatch& clock,
                   bool write) noexcept {
    if (write) {
      export_point(sol);
      if (info.status == Status::kSolved && !sol.all_finite()) info.status = Status::kNumericalFailure;
      if (legqp::all_finite(sol.x)) info.objective = objective(qp, sol.x);
      apply_contract(info, kkt_residual(qp, sol, kkt_ws_), kkt_tolerance());
    } else if (info.status == Status::kPrimalInfeasible || info.status == Status::kDualInfeasible) {
      // Keep the last iterate for inspection (the status says it is not a solution), and its KKT residual in
      // info as every solver reports it.
      export_point(sol);
      apply_contract(info, kkt_residual(qp, sol, kkt_ws_), kkt_tolerance());
    }
    if (info.status != Status::kSolved) have_mu_ = false;
    info_ = nullptr;
    info.solve_time_s = clock.elapsed();
    return info;
  }
};

/// ProxAlm takes dense QPs only.
template <>
struct solver_traits<ProxAlm> {
  static constexpr bool accepts_ocp = false;
  static constexpr bool accepts_dense = true;
};

}  // namespace legqp
