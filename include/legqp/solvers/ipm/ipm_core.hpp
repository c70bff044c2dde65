#pragma once
/// \file ipm_core.hpp
/// \brief Pieces shared by the interior-point solvers (RiccatiIpm, DenseIpm): the slack/multiplier
/// bookkeeping of one block of constraint sides, the ratio test, the Mehrotra centring rule and a
/// small Cholesky that tells an indefinite matrix from a merely singular one.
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
#include "legqp/core/timer.hpp"
#include "legqp/solvers/ipm_settings.hpp"

namespace legqp::detail {

/// Outcome of a Cholesky attempt.
enum class CholResult { kOk, kSingular, kIndefinite };

/// \brief In-place lower Cholesky of the leading n x n block of M (upper triangle left untouched).
///
/// Pivots below `-neg_tol * scale` mean the matrix is indefinite (not convex); pivots in
/// [-neg_tol, tiny] * scale mean it is singular to working precision. `scale` is the largest diagonal
/// entry (at least 1). On kOk the lower triangle holds L with M = L L'.
template <class Derived>
CholResult cholesky_lower(Eigen::MatrixBase<Derived>& M, Eigen::Index n, double neg_tol = 1e-9,
                          double tiny = 1e-14) noexcept {
  double scale = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) scale = std::max(scale, std::abs(M(j, j)));
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = M(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= M(j, k) * M(j, k);
    if (!(d > tiny * scale)) return d < -neg_tol * scale || std::isnan(d) ? CholResult::kIndefinite : CholResult::kSingular;
    d = std::sqrt(d);
    M(j, j) = d;
    const double inv = 1.0 / d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = M(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= M(i, k) * M(j, k);
      M(i, j) = s * inv;
    }
  }
  return CholResult::kOk;
}

/// X <- L^{-1} X for the leading n x n lower factor L of `cholesky_lower` (plain loops: small fixed sizes).
template <class ML, class MX>
inline void solve_lower(const ML& L, MX& X, Eigen::Index n = -1) noexcept {
  if (n < 0) n = L.rows();
  for (Eigen::Index c = 0; c < X.cols(); ++c)
    for (Eigen::Index i = 0; i < n; ++i) {
      double s = X(i, c);
      for (Eigen::Index k = 0; k < i; ++k) s -= L(i, k) * X(k, c);
      X(i, c) = s / L(i, i);
    }
}

/// x <- L^{-T} x for the leading n x n lower factor L.
template <class ML, class V>
inline void solve_lower_transpose(const ML& L, V& x, Eigen::Index n = -1) noexcept {
  if (n < 0) n = L.rows();
  // n never exceeds a fixed x's size; saying so keeps GCC's -Warray-bounds quiet on 1-element vectors.
  if constexpr (V::SizeAtCompileTime != Eigen::Dynamic) n = std::min<Eigen::Index>(n, V::SizeAtCompileTime);
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (Eigen::Index k = i + 1; k < n; ++k) s -= L(k, i) * x[k];
    x[i] = s / L(i, i);
  }
}

/// x <- L^{-1} x with the reciprocals of L's diagonal given (`dinv`): the solves of an interior-point iteration
/// share one factor, so its divisions, a dependent chain down the triangle, are done once per factorisation.
template <class ML, class D, class V>
inline void solve_lower_dinv(const ML& L, const D& dinv, V& x, Eigen::Index n) noexcept {
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = x[i];
    for (Eigen::Index k = 0; k < i; ++k) s -= L(i, k) * x[k];
    x[i] = s * dinv[i];
  }
}

/// x <- L^{-T} x with the reciprocals of L's diagonal given (see `solve_lower_dinv`).
template <class ML, class D, class V>
inline void solve_lower_transpose_dinv(const ML& L, const D& dinv, V& x, Eigen::Index n) noexcept {
  if constexpr (V::SizeAtCompileTime != Eigen::Dynamic) n = std::min<Eigen::Index>(n, V::SizeAtCompileTime);
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (Eigen::Index k = i + 1; k < n; ++k) s -= L(k, i) * x[k];
    x[i] = s * dinv[i];
  }
}

/// \brief Right-looking lower Cholesky of the leading n x n block, column by column (vectorised axpys, no
/// temporaries: suitable for large heap matrices). Same pivot classification as `cholesky_lower`.
template <class Derived>
CholResult cholesky_lower_cols(Eigen::MatrixBase<Derived>& M, Eigen::Index n, double neg_tol = 1e-9,
                               double tiny = 1e-14) noexcept {
  double scale = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) scale = std::max(scale, std::abs(M(j, j)));
  for (Eigen::Index j = 0; j < n; ++j) {
    const double d = M(j, j);
    if (!(d > tiny * scale)) return d < -neg_tol * scale || std::isnan(d) ? CholResult::kIndefinite : CholResult::kSingular;
    const double l = std::sqrt(d);
    M(j, j) = l;
    const Eigen::Index m = n - j - 1;
    if (m == 0) break;
    M.col(j).segment(j + 1, m) *= 1.0 / l;
    for (Eigen::Index k = j + 1; k < n; ++k) {
      const double f = M(k, j);
      if (f != 0.0) M.col(k).segment(k, n - k) -= f * M.col(j).segment(k, n - k);
    }
  }
  return CholResult::kOk;
}

/// x <- L^{-1} x, column-oriented (for large factors).
template <class ML, class V>
inline void solve_lower_cols(const ML& L, Eigen::Index n, V&& x) noexcept {
  for (Eigen::Index k = 0; k < n; ++k) {
    x[k] /= L(k, k);
    const double f = x[k];
    if (f != 0.0 && k + 1 < n) x.segment(k + 1, n - k - 1) -= f * L.col(k).segment(k + 1, n - k - 1);
  }
}

/// x <- L^{-T} x, using dot products down the columns of L (for large factors).
template <class ML, class V>
inline void solve_lower_transpose_cols(const ML& L, Eigen::Index n, V&& x) noexcept {
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double s = x[i];
    if (i + 1 < n) s -= L.col(i).segment(i + 1, n - i - 1).dot(x.segment(i + 1, n - i - 1));
    x[i] = s / L(i, i);
  }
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
