#pragma once
/// \file dense_ipm.hpp
/// \brief Primal-dual interior-point solver for dense QPs (HPIPM's dense IPM class, same modes).
///
/// Same method as RiccatiIpm (Mehrotra predictor-corrector, conditional corrector, HPIPM's step rule and
/// modes) on `DenseQp<NV, NEQ, NIN>`: the Newton system is reduced to the normal matrix
/// M = H + reg + Gamma_b + C' Gamma_g C (Cholesky), equalities by the Schur complement A M^{-1} A'.
/// Variables fixed by lb == ub are eliminated exactly, rows that only see fixed variables are checked
/// and dropped, infinite sides are no constraints; the multipliers of eliminated bounds are recovered
/// from stationarity. A Hessian that is singular but positive semidefinite is handled by a primal
/// regularisation of the Newton matrix only (the residuals stay exact); an indefinite one gives kNotConvex.
/// Badly scaled data are Ruiz-equilibrated first (`IpmSettings::scaling_rounds`, `scaling_spread`); the iteration
/// then runs on the scaled copy and tests convergence on the residuals mapped back to the caller's units.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/qp/equilibration.hpp"
#include "legqp/solvers/dense/detail/dense_ipm_system.hpp"
#include "legqp/solvers/ipm/ipm_core.hpp"
#include "legqp/solvers/ipm_settings.hpp"

namespace legqp {

/// \brief Interior-point solver for `DenseQp<NV, NEQ, NIN>` (sizes fixed or Dynamic).
///
/// \par Allocation
/// all in the constructor (blocks too large for the object are heap blocks allocated there); none in solve().
/// \par Warm start
/// `kPrimal` keeps x; `kPrimalDual` keeps x, y and the bound multipliers (slacks rebuilt from x).
template <class Qp>
class DenseIpm : private detail::DenseIpmSystem<Qp> {
  // The system's state and steps this class's method uses.
  using System = detail::DenseIpmSystem<Qp>;
  using System::analyse, System::certificate, System::compute_residuals, System::dx_, System::dy_, System::equil_,
      System::factorize, System::finish_invalid, System::init_slacks, System::iterate_finite, System::kkt_ws_,
      System::largest_multiplier, System::load_warm, System::neq_, System::nin_, System::nv_, System::psd_reg_,
      System::qp_, System::reg_, System::res_, System::scaled_, System::schur_ok_, System::set_point_zero,
      System::settings_, System::sides_, System::solve_newton, System::ssol_, System::step_lengths,
      System::trial_mu, System::write_solution, System::x_, System::y_;

 public:
  using Problem = Qp;
  static constexpr int NV = Qp::kNv, NEQ = Qp::kNeq, NIN = Qp::kNin;
  using Solution = DenseSolution<NV, NEQ, NIN>;
  using Settings = IpmSettings;

  explicit DenseIpm(int nv = NV, int neq = NEQ, int nin = NIN,
                    const IpmSettings& s = IpmSettings::for_mode(IpmMode::kSpeed))
      : detail::DenseIpmSystem<Qp>(nv, neq, nin, s) {}

  IpmSettings& settings() noexcept { return settings_; }
  const IpmSettings& settings() const noexcept { return settings_; }

  /// Solves `qp`; the result (and, for a warm start, the starting point) is in `sol`.
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    Stopwatch clock;
    SolveInfo info;
    if (!sizes_match(qp, sol, nv_, neq_, nin_)) {
      info.status = Status::kInvalidInput;
      info.solve_time_s = clock.elapsed();
      return info;
    }
    if (validate(qp) != DataCheck::kValid) {
      info.status = Status::kInvalidInput;
      return finish_invalid(sol, info, clock);
    }
    // The iteration runs on `work` (the equilibrated copy, or qp itself) and its point `wsol`.
    scaled_ = equil_.equilibrate_if_needed(qp, settings_.scaling_rounds, settings_.scaling_spread);
    const Problem& work = scaled_ ? equil_.scaled() : qp;
    Solution& wsol = scaled_ ? ssol_ : sol;
    if (scaled_ && ws != WarmStart::kNone) equil_.to_scaled(sol, ssol_);
    if (!analyse(work)) {
      info.status = Status::kPrimalInfeasible;
      return finish_invalid(sol, info, clock);
    }
    // Convexity probe on H (fixed variables decoupled); its factor also gives the equality-QP minimiser.
    reg_ = settings_.reg_prim;
    set_point_zero();
    compute_residuals(work, false);
    detail::CholResult probe = factorize(work, false);
    ++info.factorizations;
    if (probe == detail::CholResult::kSingular) {
      // Singular: positive semidefinite if a small shift makes it definite.
      const double scale = 1.0 + (nv_ > 0 ? work.H.diagonal().cwiseAbs().maxCoeff() : 0.0);
      reg_ = 1e-8 * scale;
      const detail::CholResult again = factorize(work, false);
      ++info.factorizations;
      if (again == detail::CholResult::kIndefinite) probe = again;
      psd_reg_ = 1e-10 * scale;
    } else {
      psd_reg_ = 0.0;
    }
    if (probe == detail::CholResult::kIndefinite) {
      info.status = Status::kNotConvex;
      return finish_invalid(sol, info, clock);
    }
    if (ws == WarmStart::kNone) {
      if (probe == detail::CholResult::kOk && schur_ok_) {
        solve_newton(false);
        x_ += dx_;
        y_ += dy_;
      }
      init_slacks(false);
    } else {
      load_warm(wsol, ws == WarmStart::kPrimalDual);
    }
    reg_ = std::max(settings_.reg_prim, psd_reg_);

    Status st = detail::mehrotra_loop(*this, settings_, clock, info);
    write_solution(work, wsol);
    if (scaled_) equil_.to_original(ssol_, sol);
    info.objective = objective(qp, sol.x);
    if (st == Status::kSolved && !sol.all_finite()) st = Status::kNumericalFailure;
    if ((st == Status::kMaxIterations || st == Status::kNumericalFailure) &&
        detail::diverging_multipliers(res_, largest_multiplier()))
      st = Status::kPrimalInfeasible;
    info.status = st;
    apply_contract(info, kkt_residual(qp, sol, kkt_ws_), kkt_tolerance());
    info.solve_time_s = clock.elapsed();
    return info;
  }

  /// The status contract's tolerances: the settings' four residual tolerances.
  [[nodiscard]] KktTolerance kkt_tolerance() const noexcept { return settings_.kkt_tolerance(); }

 private:
  template <class E>
  friend Status detail::mehrotra_loop(E&, const IpmSettings&, const Stopwatch&, SolveInfo&) noexcept;

  // ---- the pieces the shared Mehrotra loop calls ---------------------------------------------------
  double ipm_residuals() noexcept { return compute_residuals(*qp_, true); }
  // speed_abs's mu test in the units of the original problem (the scaled problem's cost is c times it).
  bool ipm_converged(double mu) const noexcept {
    return detail::ipm_converged(settings_, res_, scaled_ ? mu / equil_.c() : mu);
  }
  bool ipm_finite() const noexcept { return iterate_finite(); }
  bool ipm_factorize() noexcept { return factorize(*qp_, true) == detail::CholResult::kOk && schur_ok_; }
  void ipm_raise_reg() noexcept { reg_ = std::max(reg_ * 100.0, 1e-10); }
  void ipm_comp_rhs(double target, bool second_order) noexcept { sides_.comp_rhs(target, second_order); }
  void ipm_newton() noexcept { solve_newton(true); }
  void ipm_step_lengths(double& ap, double& ad) const noexcept { step_lengths(ap, ad); }
  double ipm_trial_mu(double ap, double ad) const noexcept { return trial_mu(ap, ad); }
  void ipm_store_corr() noexcept { sides_.store_corr(); }
  std::optional<Status> ipm_infeasibility() noexcept { return certificate(*qp_); }
  void ipm_update(double ap, double ad) noexcept {
    x_ += ap * dx_;
    y_ += ad * dy_;
    sides_.step_slacks(ap);
    sides_.step_multipliers(ad);
  }
};

/// DenseIpm takes dense QPs (fully condensed MPC, WBC).
template <>
struct solver_traits<DenseIpm> {
  static constexpr bool accepts_ocp = false;
  static constexpr bool accepts_dense = true;
};

}  // namespace legqp
