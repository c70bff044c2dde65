#pragma once
/// \file admm_termination.hpp
/// \brief What both ADMM solvers' termination tests compute, written once: the residuals' folds with their
/// normalisers, OSQP 1.x's duality gap from its sums, and the folds and tests of the two infeasibility
/// certificates. Each solver supplies the sums over its own storage (dense rows, or stages with dynamics).

#include <algorithm>
#include <cmath>

#include "legqp/solvers/admm/admm_common.hpp"

namespace legqp::detail::admm {

/// Folds one row into the primal residual |G x - z| and its normaliser max(|G x|, |z|), scaled and unscaled
/// (row scaling e).
inline void fold_primal_row(Residuals& r, double gx, double z, double e) noexcept {
  const double d = std::abs(gx - z);
  r.sprim = std::max(r.sprim, d);
  r.prim = std::max(r.prim, d / e);
  const double n = std::max(std::abs(gx), std::abs(z));
  r.sprim_norm = std::max(r.sprim_norm, n);
  r.prim_norm = std::max(r.prim_norm, n / e);
}

/// The dual residual's normaliser max(|P x|, |G' y|, |q|), scaled and unscaled, folded one variable at a time.
struct DualNorms {
  double px = 0, spx = 0, aty = 0, saty = 0, qn = 0, sqn = 0;
  /// Folds one variable's P x, G' y and q entries; `unscale` is 1 / (c d) of the variable.
  void fold(double p, double a, double q, double unscale) noexcept {
    spx = std::max(spx, std::abs(p));
    px = std::max(px, std::abs(p) * unscale);
    saty = std::max(saty, std::abs(a));
    aty = std::max(aty, std::abs(a) * unscale);
    sqn = std::max(sqn, std::abs(q));
    qn = std::max(qn, std::abs(q) * unscale);
  }
  /// Writes the normalisers into r.
  void finish(Residuals& r) const noexcept {
    r.dual_norm = std::max(px, std::max(aty, qn));
    r.sdual_norm = std::max(spx, std::max(saty, sqn));
  }
};

/// OSQP 1.x's duality gap |w'Pw + q'w + SC(y)| and its normaliser max(|w'Pw|, |q'w|, |SC(y)|), unscaled, from
/// scaled sums over the solver's variables: `gap` = r'w + y'(z - G w) (+ the dynamics' y_dyn'(b - E w) where
/// there are dynamics), r the stationarity residual, which equals w'Pw + q'w + SC(y) for y in the normal cone at z
/// (true after every projection) and, being a sum of residual-sized terms near a solution, does not cancel large
/// ones; `wpw` = w'Pw, `qw` = q'w. Every term is a primal-dual product, so the unscaled value is the scaled over c.
inline void set_duality_gap(Residuals& r, double gap, double wpw, double qw, double c) noexcept {
  r.gap = std::abs(gap) / c;
  // SC = gap - w'Pw - q'w.
  r.gap_norm = std::max({std::abs(wpw), std::abs(qw), std::abs(gap - wpw - qw)}) / c;
}

/// OSQP's primal-infeasibility certificate from the last dual increment dy: fold every row with `row`, add the
/// solver's own support terms to `support`, then `holds(res)` with res = max |G' dy_projected| unscaled.
struct PrimalCertificate {
  double norm = 0.0;     // max |dy_projected| unscaled
  double support = 0.0;  // support function of the bounds at dy_projected
  double eps = 0.0;      // eps_prim_inf

  explicit PrimalCertificate(double eps_prim_inf) noexcept : eps(eps_prim_inf) {}
  /// Projects one row's increment onto the polar of the bounds' recession cone, folds it, returns it.
  double row(double dy, double lo, double hi, double e) noexcept {
    const double t = project_certificate(dy, lo, hi);
    norm = std::max(norm, std::abs(t) * e);
    support += support_term(t, lo, hi);
    return t;
  }
  /// True when the increment vanished (no certificate to test).
  [[nodiscard]] bool vanished() const noexcept { return norm <= kDivTol; }
  /// support < -eps |dy| and res < eps |dy|.
  [[nodiscard]] bool holds(double res) const noexcept {
    const double tol = eps * norm;
    return support < -tol && res < tol;
  }
};

/// OSQP's dual-infeasibility certificate from the last primal increment dx: fold every variable's increment with
/// `variable`, then test q'dx < -c eps |dx| and max |P dx| < c eps |dx| (`cost_ok`) and the rows' recession cone
/// with `tol()`.
struct DualCertificate {
  double norm = 0.0;  // max |dx| unscaled
  double eps = 0.0;   // eps_dual_inf

  explicit DualCertificate(double eps_dual_inf) noexcept : eps(eps_dual_inf) {}
  /// Folds one scaled increment with its variable scaling d.
  void variable(double dx, double d) noexcept { norm = std::max(norm, std::abs(dx) * d); }
  /// True when the increment vanished (no certificate to test).
  [[nodiscard]] bool vanished() const noexcept { return norm <= kDivTol; }
  /// The tolerance of the cone test on the unscaled rows, eps |dx|.
  [[nodiscard]] double tol() const noexcept { return eps * norm; }
  /// q'dx < -c eps |dx| (a descent direction) and max |P dx| (unscaled) < c eps |dx| (of no curvature), c the
  /// cost scaling.
  [[nodiscard]] bool cost_ok(double qdx, double pdx, double c) const noexcept {
    return qdx < -c * tol() && pdx < c * tol();
  }
};

}  // namespace legqp::detail::admm
