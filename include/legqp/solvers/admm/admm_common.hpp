#pragma once
/// \file admm_common.hpp
/// \brief Pieces both ADMM solvers share: row classification, rho rules, the row projection, residual bookkeeping
/// and the exit test, certificate terms, the solver state and the solve sequence (Driver). The residual and
/// certificate folds are in admm_termination.hpp, the polish in admm_polish.hpp (the Ruiz clipping is
/// equilibration.hpp's `ruiz_limit`, shared with the dense IPM).

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "legqp/core/numeric.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/equilibration.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/solvers/admm_settings.hpp"

namespace legqp::detail::admm {

inline constexpr double kEqTol = 1e-4;       // scaled |u - l| below this makes an equality row (OSQP RHO_TOL)
inline constexpr double kDivTol = 1e-30;     // guards divisions by norms that may vanish

/// How a constraint row is treated: no finite side, two-sided/one-sided inequality, or equality.
enum class RowKind : std::uint8_t { kLoose, kIneq, kEq };

/// Class of a row from its scaled bounds (absent sides are +-infinity).
inline RowKind classify_row(double lo, double hi) noexcept {
  const bool fl = std::isfinite(lo), fu = std::isfinite(hi);
  if (!fl && !fu) return RowKind::kLoose;
  if (fl && fu && hi - lo < kEqTol) return RowKind::kEq;
  return RowKind::kIneq;
}

/// OSQP's rho of one row: rho_min for free rows, rho_eq_scale * rho for equalities.
inline double row_rho(RowKind k, double rho, const AdmmSettings& s) noexcept {
  switch (k) {
    case RowKind::kLoose: return s.rho_min;
    case RowKind::kEq: return s.rho_eq_scale * rho;
    case RowKind::kIneq: break;
  }
  return rho;
}

/// A scaled bound kept as +-infinity when absent, so that projections and row classes need no threshold.
inline double scaled_lower(double l, double e) noexcept { return finite_lower(l) ? e * l : -kInf; }
inline double scaled_upper(double u, double e) noexcept { return finite_upper(u) ? e * u : kInf; }

/// OSQP's projection and dual update of one row after the x-update: over-relaxed row value zr from the rows at
/// the new x (gx) and the previous z, z the projection of zr + y / rho onto [lo, hi], y += dy = rho (zr - z); dy
/// is kept for the primal certificate.
inline void project_row(double alpha, double gx, double z_prev, double rho, double lo, double hi, double& z,
                        double& y, double& dy) noexcept {
  const double zr = alpha * gx + (1.0 - alpha) * z_prev;
  const double zn = std::clamp(zr + y / rho, lo, hi);
  dy = rho * (zr - zn);
  y += dy;
  z = zn;
}

/// Residuals of one ADMM iterate: unscaled (termination) and scaled (rho estimate), each with its normaliser.
struct Residuals {
  double prim = 0, prim_norm = 0, dual = 0, dual_norm = 0;      // on the problem as given
  double sprim = 0, sprim_norm = 0, sdual = 0, sdual_norm = 0;  // on the scaled problem
  double gap = 0, gap_norm = 0;  // |duality gap| and max(|w'Pw|, |q'w|, |SC(y)|), unscaled (set_duality_gap)
  [[nodiscard]] bool finite() const noexcept {
    return std::isfinite(prim) && std::isfinite(dual) && std::isfinite(prim_norm) && std::isfinite(dual_norm) &&
           std::isfinite(gap) && std::isfinite(gap_norm);
  }
  [[nodiscard]] bool converged(const AdmmSettings& s) const noexcept {
    return prim <= s.eps_abs + s.eps_rel * prim_norm && dual <= s.eps_abs + s.eps_rel * dual_norm &&
           (!s.check_dualgap || gap <= s.eps_abs + s.eps_rel * gap_norm);
  }
};

/// OSQP's rho estimate from the scaled residual ratio, clipped to [rho_min, rho_max].
inline double rho_estimate(double rho, const Residuals& r, const AdmmSettings& s) noexcept {
  const double p = r.sprim / (r.sprim_norm + kDivTol);
  const double d = r.sdual / (r.sdual_norm + kDivTol);
  const double est = rho * std::sqrt(p / (d + kDivTol));
  return std::clamp(est, s.rho_min, s.rho_max);
}

/// True when an estimate is far enough from the current rho to pay for a refactorisation.
inline bool rho_update_worth(double rho, double est, const AdmmSettings& s) noexcept {
  return est > s.adaptive_rho_tolerance * rho || est < rho / s.adaptive_rho_tolerance;
}

/// Settings outside their meaningful range make the solve an invalid input.
inline bool settings_valid(const AdmmSettings& s) noexcept {
  return s.rho > 0 && s.sigma > 0 && s.alpha > 0 && s.alpha < 2 && s.eps_abs >= 0 && s.eps_rel >= 0 &&
         s.eps_prim_inf >= 0 && s.eps_dual_inf >= 0 && s.max_iter >= 1 && s.rho_min > 0 && s.rho_max >= s.rho_min &&
         s.rho_eq_scale > 0 && s.delta > 0 && s.adaptive_rho_tolerance >= 1 && std::isfinite(s.rho) &&
         std::isfinite(s.sigma);
}

/// Polish's guess for one row: -1 lower side active, +1 upper side, 0 inactive (OSQP's rule on scaled values).
inline int guess_active(RowKind k, double z, double y, double lo, double hi) noexcept {
  if (k == RowKind::kEq) return -1;
  if (std::isfinite(lo) && z - lo < -y) return -1;
  if (std::isfinite(hi) && hi - z < y) return 1;
  return 0;
}

/// Side of [lo, hi] that a polished row value v breaks by more than rounding (-1 lower, +1 upper, 0 neither): such
/// a row joins the polish's active set for the next pass.
inline int violated_side(double v, double lo, double hi) noexcept {
  constexpr double kTol = 1e-9;
  if (std::isfinite(lo) && v < lo - kTol * (1.0 + std::abs(lo))) return -1;
  if (std::isfinite(hi) && v > hi + kTol * (1.0 + std::abs(hi))) return 1;
  return 0;
}

/// Whether a polished point replaces the ADMM one: its worse residual must improve on the ADMM point's worse one.
/// (OSQP asks both residuals to improve; on the MPC problems the polish trades a 1e-8 dual residual for a 1e-5
/// primal one, which this rule accepts.)
inline bool polish_better(const Residuals& polished, const Residuals& admm) noexcept {
  return polished.finite() && std::max(polished.prim, polished.dual) < std::max(admm.prim, admm.dual);
}

/// Multiplier increment projected onto the polar of the bounds' recession cone (OSQP's certificate test).
inline double project_certificate(double dy, double lo, double hi) noexcept {
  if (!std::isfinite(hi)) dy = std::min(dy, 0.0);
  if (!std::isfinite(lo)) dy = std::max(dy, 0.0);
  return dy;
}

/// Support function term of [lo, hi] at a projected increment (absent sides contribute nothing there).
inline double support_term(double dy, double lo, double hi) noexcept {
  return dy > 0 ? hi * dy : (dy < 0 ? lo * dy : 0.0);
}

/// True when A*dx (one row, unscaled) stays in the recession cone of [lo, hi] within tol.
inline bool in_recession_cone(double adx, double lo, double hi, double tol) noexcept {
  if (std::isfinite(hi) && adx > tol) return false;
  if (std::isfinite(lo) && adx < -tol) return false;
  return true;
}

struct Driver;

/// \brief What both ADMM solvers hold besides their problem storage: settings, the rho kept across solves and the
/// cache flags, with the accessors users see.
class SolverState {
 public:
  explicit SolverState(const AdmmSettings& s) noexcept : settings_(s), rho_(s.rho) {}
  AdmmSettings& settings() noexcept { return settings_; }
  [[nodiscard]] const AdmmSettings& settings() const noexcept { return settings_; }
  /// The rho the next warm-started solve begins with (the last adapted value).
  [[nodiscard]] double rho() const noexcept { return rho_; }
  /// The status contract's tolerances: `kkt_tol` for all four residuals (OSQP's eps_abs / eps_rel are the
  /// method's own exit test; a point that passes it but not this is kSolvedInaccurate).
  [[nodiscard]] KktTolerance kkt_tolerance() const noexcept { return KktTolerance::uniform(settings_.kkt_tol); }
  /// True when the last solve's polish was accepted.
  [[nodiscard]] bool polished() const noexcept { return polished_; }
  /// Drops the cached scaling and factorisation (the next solve sets up from scratch).
  void reset() noexcept {
    setup_valid_ = false;
    factor_valid_ = false;
    rho_ = settings_.rho;
  }

 protected:
  friend struct Driver;
  AdmmSettings settings_;
  double rho_;
  double rho_fact_ = 0.0;     // rho and sigma of the cached factorisation
  double sigma_fact_ = 0.0;
  bool setup_valid_ = false;  // scaling and scaled matrices match the matrices last seen
  bool factor_valid_ = false;
  bool kinds_valid_ = false;  // row classes have been set once
  bool polished_ = false;
};

/// \brief The solve sequence both ADMM solvers share: checks, setup when the matrices changed, rho and
/// factorisation reuse, the iteration with its periodic checks and rho adaptation, polish, output.
///
/// `Impl` befriends this struct and provides: `inputs_ok(qp, sol)`, `matrices_changed(qp)`, `copy_matrices(qp)`,
/// `convex()`, `ruiz(qp)`, `scale_matrices()`, `scale_vectors(qp)` (true when a row class changed),
/// `set_rho_vector()`, `refactor(info)`, `initialise(sol, ws)`, `admm_iteration()`, `residuals()`,
/// `primal_infeasible()`, `dual_infeasible()`, `polish(info, res)`, `write_solution(sol)`, `objective_of(qp, sol)`,
/// `kkt_of(qp, sol)` (the KKT residual, allocation-free)
/// and the members `settings_`, `rho_`, `rho_fact_`, `sigma_fact_`, `setup_valid_`, `factor_valid_`, `polished_`.
struct Driver {
  template <class Impl, class Qp, class Sol>
  static SolveInfo solve(Impl& impl, const Qp& qp, Sol& sol, WarmStart ws) noexcept {
    Stopwatch clock;
    SolveInfo info;
    const AdmmSettings& s = impl.settings_;
    impl.polished_ = false;
    auto stop = [&](Status st) {
      info.status = st;
      info.solve_time_s = clock.elapsed();
      return info;
    };
    if (!impl.inputs_ok(qp, sol) || !settings_valid(s)) return stop(Status::kInvalidInput);
    if (!impl.setup_valid_ || impl.matrices_changed(qp)) {
      impl.copy_matrices(qp);
      if (!impl.convex()) {
        impl.setup_valid_ = false;
        return stop(Status::kNotConvex);
      }
      impl.ruiz(qp);
      impl.scale_matrices();
      impl.setup_valid_ = true;
      impl.factor_valid_ = false;
    }
    const bool kinds_changed = impl.scale_vectors(qp);
    if (ws == WarmStart::kNone) impl.rho_ = std::clamp(s.rho, s.rho_min, s.rho_max);
    if (!impl.factor_valid_ || kinds_changed || impl.rho_ != impl.rho_fact_ || s.sigma != impl.sigma_fact_) {
      impl.set_rho_vector();
      // With sigma > 0 a convex problem always factorises: a failure means curvature the LDL' test missed.
      if (!impl.refactor(info)) return stop(Status::kNotConvex);
    }
    impl.initialise(sol, ws);

    Residuals res;
    Status status = Status::kMaxIterations;
    int iter = 0;
    for (iter = 1; iter <= s.max_iter; ++iter) {
      impl.admm_iteration();
      const bool last = iter == s.max_iter;
      const bool out_of_time = clock.exceeded(s.time_budget_s);
      const bool check = last || out_of_time || (s.check_termination > 0 && iter % s.check_termination == 0);
      const bool adapt = s.adaptive_rho && s.adaptive_rho_interval > 0 && iter % s.adaptive_rho_interval == 0;
      if (!check && !adapt) continue;
      res = impl.residuals();
      if (!res.finite()) {
        status = Status::kNumericalFailure;
        break;
      }
      if (check) {
        if (res.converged(s)) {
          status = Status::kSolved;
          break;
        }
        if (impl.primal_infeasible()) {
          status = Status::kPrimalInfeasible;
          break;
        }
        if (impl.dual_infeasible()) {
          status = Status::kDualInfeasible;
          break;
        }
      }
      if (out_of_time) {
        status = Status::kTimeLimit;
        break;
      }
      if (adapt) {
        const double est = rho_estimate(impl.rho_, res, s);
        if (rho_update_worth(impl.rho_, est, s)) {
          impl.rho_ = est;
          impl.set_rho_vector();
          if (!impl.refactor(info)) {
            status = Status::kNumericalFailure;
            break;
          }
        }
      }
    }
    info.iterations = std::min(iter, s.max_iter);
    if (status == Status::kSolved && s.polish) impl.polish(info, res);
    impl.write_solution(sol);
    // After a certificate or a failure the next solve restarts from settings().rho, as OSQP does.
    if (status == Status::kPrimalInfeasible || status == Status::kDualInfeasible ||
        status == Status::kNumericalFailure)
      impl.rho_ = std::clamp(s.rho, s.rho_min, s.rho_max);
    if (status == Status::kSolved && !sol.all_finite()) status = Status::kNumericalFailure;
    info.objective = impl.objective_of(qp, sol);
    info.status = status;
    apply_contract(info, impl.kkt_of(qp, sol), impl.kkt_tolerance());
    return stop(info.status);
  }
};

}  // namespace legqp::detail::admm
