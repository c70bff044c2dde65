#pragma once
/// \file ipm_core.hpp
/// \brief Pieces shared by the interior-point solvers (RiccatiIpm, DenseIpm): the slack/multiplier
/// bookkeeping of one block of constraint sides, the ratio test and the Mehrotra centring rule. Their
/// factorisations are the kernel layer's (kernels/cholesky.hpp, kernels/triangular.hpp).
///
/// Every inequality side i of a problem has a slack t_i >= 0 and a multiplier lam_i >= 0 with
/// complementarity lam_i t_i = 0. A side whose `mask` entry is 0 is no constraint (an infinite bound,
/// or a side eliminated by the structure analysis): its lam and t stay at 0 and 1 and take no step.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>

#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/numeric.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/kernels/cholesky.hpp"
#include "legqp/kernels/constraint_sides.hpp"
#include "legqp/kernels/triangular.hpp"
#include "legqp/solvers/ipm_settings.hpp"

namespace legqp::detail {

/// The residual norms of an IPM iterate (infinity norms: stationarity, equalities, inequalities, and the largest
/// complementarity product), as the exit test reads them.
struct IpmResidualNorms {
  double stat = 0.0, eq = 0.0, ineq = 0.0, comp = 0.0;
};

/// The exit test of both IPMs. The absolute form (speed_abs) stops on mu as HPIPM does, and on stationarity too:
/// after shortened steps (a warm start far from the new solution) the iterate can reach a small mu away from
/// stationarity. `mu` is in the units of tol_comp.
inline bool ipm_converged(const IpmSettings& s, const IpmResidualNorms& r, double mu) noexcept {
  if (s.abs_form)
    return mu <= s.tol_comp && r.eq <= s.tol_stat && r.ineq <= s.tol_stat && r.stat <= s.tol_stat &&
           r.comp <= s.tol_comp;
  return r.stat <= s.tol_stat && r.eq <= s.tol_eq && r.ineq <= s.tol_ineq && r.comp <= s.tol_comp;
}

/// Starts one side: slack t = max(slack, tmin); multiplier lam = mu0 / t (HPIPM's cold rule), or the kept one
/// floored at tmin (`keep_dual`). A masked side (mask 0) is no constraint: t = 1, lam = 0.
inline void init_side(double mask, double& t, double& lam, double slack, double tmin, double mu0,
                      bool keep_dual) noexcept {
  if (mask == 0.0) {
    t = 1.0;
    lam = 0.0;
    return;
  }
  t = std::max(slack, tmin);
  lam = keep_dual ? std::max(lam, tmin) : mu0 / t;
}

/// Diverging multipliers (the largest unmasked one, `lam_max`, at 1e6 or more) while the primal residual stalls
/// above 1e-6: the constraints contradict each other. Read after a solve that did not converge.
inline bool diverging_multipliers(const IpmResidualNorms& r, double lam_max) noexcept {
  if (r.eq <= 1e-6 && r.ineq <= 1e-6) return false;
  return !(lam_max < 1e6);
}

/// Largest alpha in (0, 1] with v + alpha dv >= 0 on the unmasked entries.
template <class V, class DV, class M>
inline double max_step(const V& v, const DV& dv, const M& mask, double alpha) noexcept {
  if (v.size() == 0) return alpha;
  // As the largest rate -dv_i / v_i at which a side closes, in one vectorised pass without branches (a masked
  // side counts as v = 1, dv = 0, so its rate is 0).
  const double rate = ((-dv.array()).max(0.0) * mask.array() / (v.array() + (1.0 - mask.array()))).maxCoeff();
  return rate * alpha > 1.0 ? 1.0 / rate : alpha;
}

/// HPIPM's fraction to the boundary: about 0.99 of a short step, nearly all of a full one.
inline double damp_step(double alpha) noexcept {
  return alpha < 1.0 ? alpha * ((1.0 - alpha) * 0.99 + alpha * 0.9999999) : 1.0;
}

/// Sum of lam_i (t_i + a_p dt_i)(...) over unmasked sides after a trial step (for Mehrotra's mu_aff).
template <class V>
inline double trial_comp_sum(const V& lam, const V& dlam, const V& t, const V& dt, const V& mask, double ap,
                             double ad) noexcept {
  if (lam.size() == 0) return 0.0;
  return ((lam.array() + ad * dlam.array()) * (t.array() + ap * dt.array()) * mask.array()).sum();
}

/// Mehrotra's centring parameter sigma = (mu_aff / mu)^3, clipped to [0, 1].
inline double mehrotra_sigma(double mu_aff, double mu) noexcept {
  if (!(mu > 0.0)) return 0.0;
  const double r = std::clamp(mu_aff / mu, 0.0, 1.0);
  return r * r * r;
}

/// Smallest value a slack or multiplier keeps after an update (HPIPM lam_min / t_min).
inline constexpr double kIpmFloor = 1e-16;

/// \brief A block of constraint sides (kernels/constraint_sides.hpp: bounds d, mask, the row-to-side map) with
/// the IPM's slack t and multiplier lam of each side, the sides' residual rd (v - lo - t on a lower side, up - v - t
/// on an upper one), the complementarity right-hand side rm, the Newton step (dt, dlam) and the affine step's
/// second-order term corr, all in the sides' order; and the operations on them that are the same in both IPMs.
/// RiccatiIpm has one per stage (rows [u(idxbu); x(idxbx); C x + D u]), DenseIpm one ([x; C x]).
template <int NB0, int NB1, int NG>
struct IpmSides : ConstraintSides<NB0, NB1, NG> {
  using Sides = ConstraintSides<NB0, NB1, NG>;
  using Sides::NC, Sides::d, Sides::mask, Sides::rows, Sides::upper;

  BigVec<NC> t, lam, rd, rm, dt, dlam, corr;

  explicit IpmSides(int nb0 = NB0, int nb1 = NB1, int ng = NG) : Sides(nb0, nb1, ng) {
    for (auto* p : {&t, &lam, &rd, &rm, &dt, &dlam, &corr}) allocate(*p, 2 * rows());
    t.setOnes();
  }

  /// No multipliers, unit slacks, no step (the zero point's sides).
  void reset() noexcept {
    lam.setZero();
    t.setOnes();
    dt.setZero();
    dlam.setZero();
  }

  /// Moves box variable z of row i inside its box by thr (HPIPM's t0_init = 2 rule): to the middle of a box
  /// narrower than 2 thr, else at least thr off each finite side.
  void push_inside(int i, double& z, double thr) const noexcept {
    const double lo = d[i], up = d[upper(i)];
    const bool hl = mask[i] != 0.0, hu = mask[upper(i)] != 0.0;
    if (hl && hu && up - lo < 2.0 * thr) {
      z = 0.5 * (lo + up);
    } else {
      if (hl && z < lo + thr) z = lo + thr;
      if (hu && z > up - thr) z = up - thr;
    }
  }

  /// Starts every side from the row values v (init_side: slack v - lo or up - v, floored at tmin).
  template <class V>
  void init(const V& v, double tmin, double mu0, bool keep_dual) noexcept {
    const int h = rows();
    for (int i = 0; i < h; ++i) {
      init_side(mask[i], t[i], lam[i], v[i] - d[i], tmin, mu0, keep_dual);
      init_side(mask[h + i], t[h + i], lam[h + i], d[h + i] - v[i], tmin, mu0, keep_dual);
    }
  }

  /// rd from the row values v: v - lo - t on lower sides, up - v - t on upper ones, 0 where no constraint.
  template <class V>
  void residuals(const V& v) noexcept {
    const int h = rows();
    for (int i = 0; i < h; ++i) {
      const int u = h + i;
      rd[i] = mask[i] != 0.0 ? v[i] - d[i] - t[i] : 0.0;
      rd[u] = mask[u] != 0.0 ? d[u] - v[i] - t[u] : 0.0;
    }
  }

  /// rm = lam t (+ dt_aff dlam_aff with `second_order`) - target on the constraint sides, 0 elsewhere.
  void comp_rhs(double target, bool second_order) noexcept {
    for (int i = 0; i < 2 * rows(); ++i)
      rm[i] = mask[i] != 0.0 ? lam[i] * t[i] - target + (second_order ? corr[i] : 0.0) : 0.0;
  }

  /// Keeps the affine step's second-order term dt dlam for the corrector.
  void store_corr() noexcept { corr = dt.cwiseProduct(dlam); }

  /// The ratio test on this block: ap, ad shortened so that t + ap dt >= 0 and lam + ad dlam >= 0.
  void step_lengths(double& ap, double& ad) const noexcept {
    ap = max_step(t, dt, mask, ap);
    ad = max_step(lam, dlam, mask, ad);
  }

  /// Sum of the complementarity products after a trial step (ap on t, ad on lam).
  [[nodiscard]] double trial_comp(double ap, double ad) const noexcept {
    return trial_comp_sum(lam, dlam, t, dt, mask, ap, ad);
  }

  /// t += a dt on the constraint sides, floored at kIpmFloor.
  void step_slacks(double a) noexcept {
    for (int i = 0; i < 2 * rows(); ++i)
      if (mask[i] != 0.0) t[i] = std::max(t[i] + a * dt[i], kIpmFloor);
  }
  /// lam += a dlam on the constraint sides, floored at kIpmFloor.
  void step_multipliers(double a) noexcept {
    for (int i = 0; i < 2 * rows(); ++i)
      if (mask[i] != 0.0) lam[i] = std::max(lam[i] + a * dlam[i], kIpmFloor);
  }

  /// Whether every slack and multiplier is finite.
  [[nodiscard]] bool finite() const noexcept { return legqp::all_finite(lam) && legqp::all_finite(t); }

  /// The largest multiplier of a side that is a constraint (0 when none is).
  [[nodiscard]] double largest_multiplier() const noexcept {
    double m = 0.0;
    for (int i = 0; i < 2 * rows(); ++i) m = std::max(m, mask[i] * lam[i]);
    return m;
  }

  // ---- the infeasibility certificates' pieces --------------------------------------------------------------
  /// The multipliers' part of a primal infeasibility ray: y_i = lam_u - lam_l of each row (what J' maps to the
  /// variables), and cut += lo'lam_l - up'lam_u over the constraint sides.
  template <class Y>
  void ray_multipliers(Y& y, double& cut) const noexcept {
    const int h = rows();
    for (int i = 0; i < h; ++i) {
      const double ll = mask[i] * lam[i], lu = mask[h + i] * lam[h + i];
      y[i] = lu - ll;
      if (ll != 0.0) cut += d[i] * ll;
      if (lu != 0.0) cut -= d[h + i] * lu;
    }
  }

  /// Whether the row values v of a direction lie in the recession cone of the constraint sides (to tol): no
  /// lower side below -tol, no upper side above tol.
  template <class V>
  [[nodiscard]] bool in_recession_cone(const V& v, double tol) const noexcept {
    const int h = rows();
    for (int i = 0; i < h; ++i) {
      if (mask[i] != 0.0 && v[i] < -tol) return false;
      if (mask[h + i] != 0.0 && v[i] > tol) return false;
    }
    return true;
  }
};

/// The primal infeasibility test of both IPMs on a diverging multiplier iterate of size nd (sj, sb: the scales of
/// the rows and of the right-hand sides): w, the multipliers' part of stationarity, vanishes on the free variables
/// (|w_free| = wfree) while cut, what w'x - (bounds and right-hand sides)'(multipliers) would be at every feasible x
/// with the sign turned, is positive by a margin: then no feasible x exists.
inline bool primal_ray(double wfree, double cut, double nd, double sj, double sb) noexcept {
  return wfree <= 1e-9 * sj * nd && cut > 1e-6 * sb * nd;
}

/// The relative tolerance of the dual (unboundedness) test of both IPMs: along the direction d the cost descends
/// (g'd < -kRayTol |g|), H d, the equalities' A d and the sides' recession cone hold to kRayTol of their scales.
inline constexpr double kRayTol = 1e-6;

/// \brief The Mehrotra predictor-corrector iteration shared by the IPM solvers (HPIPM's delta form with the
/// conditional corrector and its step rule). `E` supplies the structure-specific pieces:
/// `ipm_residuals()` (returns mu), `ipm_converged(mu)`, `ipm_finite()`, `ipm_factorize()`, `ipm_raise_reg()`,
/// `ipm_comp_rhs(target, second_order)`, `ipm_newton()`, `ipm_step_lengths(ap, ad)`, `ipm_trial_mu(ap, ad)`,
/// `ipm_store_corr()`, `ipm_update(ap, ad)`. Returns the exit status; counts iterations and factorisations.
template <class E>
Status mehrotra_loop(E& e, const IpmSettings& s, const Stopwatch& clock, SolveInfo& info) noexcept {
  double mu = e.ipm_residuals();
  double alpha_p = 1.0, alpha_d = 1.0;
  int it = 0;
  Status st = Status::kMaxIterations;
  while (true) {
    if (!e.ipm_finite()) {
      st = Status::kNumericalFailure;
      break;
    }
    if (e.ipm_converged(mu)) {
      st = Status::kSolved;
      break;
    }
    // Optional certificate check (a solver that supplies `ipm_infeasibility()`): kPrimalInfeasible or
    // kDualInfeasible once the diverging iterate is a certificate, nothing otherwise.
    if constexpr (requires { e.ipm_infeasibility(); }) {
      if (const std::optional<Status> inf = e.ipm_infeasibility()) {
        st = *inf;
        break;
      }
    }
    if (it >= s.max_iter) break;
    // A vanishing step means the iterate has stalled (typically at a tolerance below what the data's
    // conditioning allows): the point is finite and as good as the last ones, so stop at the iteration
    // limit's status rather than report a numerical failure.
    if (alpha_p < s.alpha_min || alpha_d < s.alpha_min) break;
    if (clock.exceeded(s.time_budget_s)) {
      st = Status::kTimeLimit;
      break;
    }
    // Factorise with the barrier terms; a breakdown is retried with a growing regularisation.
    bool ok = e.ipm_factorize();
    ++info.factorizations;
    for (int retry = 0; !ok && retry < 5; ++retry) {
      e.ipm_raise_reg();
      ok = e.ipm_factorize();
      ++info.factorizations;
    }
    // A breakdown of a convex (already probed) system at a finite iterate is a stall near the solution, where
    // the barrier terms span more than the working precision: keep the iterate and report the iteration limit.
    if (!ok) break;
    // Predictor (affine scaling).
    e.ipm_comp_rhs(0.0, false);
    e.ipm_newton();
    double ap = 1.0, ad = 1.0;
    e.ipm_step_lengths(ap, ad);
    const double mu_aff = e.ipm_trial_mu(ap, ad);
    const double target = std::max(mehrotra_sigma(mu_aff, mu) * mu, kIpmFloor);
    // Corrector: second-order term of the affine step plus centring; without the second-order term when
    // it makes the step worse (conditional corrector).
    e.ipm_store_corr();
    e.ipm_comp_rhs(target, true);
    e.ipm_newton();
    e.ipm_step_lengths(ap, ad);
    if (s.cond_pred_corr && e.ipm_trial_mu(ap, ad) > 2.0 * mu_aff) {
      e.ipm_comp_rhs(target, false);
      e.ipm_newton();
      e.ipm_step_lengths(ap, ad);
    }
    alpha_p = damp_step(ap);
    alpha_d = damp_step(ad);
    if (!s.split_step) alpha_p = alpha_d = std::min(alpha_p, alpha_d);
    e.ipm_update(alpha_p, alpha_d);
    ++it;
    mu = e.ipm_residuals();
  }
  info.iterations = it;
  return st;
}

}  // namespace legqp::detail
