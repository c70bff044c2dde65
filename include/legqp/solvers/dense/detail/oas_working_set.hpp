#pragma once
/// \file oas_working_set.hpp
/// \brief OnlineActiveSet's working-set changes with their factor updates: building the factors of a given W,
/// adding a primal-blocking item (exchanging it with an active one when it depends on W, qpOASES's ensureLI),
/// removing an active item (switching to a regularised H at a zero curvature), and the hot-start test.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/core/status.hpp"
#include "legqp/solvers/dense/detail/oas_factor.hpp"
#include "legqp/solvers/dense/detail/oas_parts.hpp"

namespace legqp::detail::oas {

/// H -> H + eps I; the current gradient data absorb the change so that the current point stays optimal.
template <class Settings, int NV, int NM>
void switch_to_regularised(const Settings& s, Factors<NV>& factor, Path<NV, NM>& path,
                           const Iterate<NV>& iterate) noexcept {
  factor.eps_reg = s.eps_regularisation * std::max(factor.hessian_norm, 1.0);
  path.g -= factor.eps_reg * iterate.x;
}

/// Removes working-set position p from the factors (its item's status already set by the caller); false on zero
/// curvature that cannot be regularised.
template <class Settings, class Cache, int NV, int NM>
bool remove_active(const Settings& s, const Cache& problem, WorkingSet<NV, NM>& ws, Iterate<NV>& iterate,
                   Factors<NV>& factor, Path<NV, NM>& path, int p) noexcept {
  double d = factor.remove(problem, ws, iterate.lam, p);
  if (!(d > factor.curvature_tol(s.eps_nzc_tests))) {
    // Negative curvature is not regularised away: the problem is not convex.
    if (!s.enable_regularisation || factor.negative_curvature(d, s.eps_nzc_tests)) return false;
    if (factor.eps_reg == 0.0) {
      switch_to_regularised(s, factor, path, iterate);
      return factor.factor_projected_hessian(problem, s.eps_nzc_tests);
    }
    d = std::max(d, factor.eps_reg);
  }
  factor.set_last_pivot(d);
  return true;
}

/// Builds Q, T, R for the items of ws.active [0, count) (dropping dependent ones) with multipliers iterate.lam.
template <class Settings, class Cache, int NV, int NM>
Status build(const Settings& s, const Cache& problem, WorkingSet<NV, NM>& ws, Iterate<NV>& iterate,
             Factors<NV>& factor, int count) noexcept {
  factor.reset(problem.n);
  ws.size = 0;
  int kept = 0;
  for (int j = 0; j < count; ++j) {
    const int i = ws.active[j];
    const double lj = iterate.lam[j];
    const int sj = ws.status[i];
    ws.status[i] = kInactive;
    // ws.active[j] may be overwritten by add (position kept <= j), so read first.
    if (factor.add(problem, ws, i, false, s.eps_li_tests)) {
      iterate.lam[kept++] = lj;
      ws.status[i] = sj;
    }
  }
  if (!factor.factor_projected_hessian(problem, s.eps_nzc_tests)) {
    if (!s.enable_regularisation) return Status::kNotConvex;
    factor.eps_reg = s.eps_regularisation * std::max(factor.hessian_norm, 1.0);
    // H + eps I still not positive definite on the null space: negative curvature, not a numerical accident.
    if (!factor.factor_projected_hessian(problem, s.eps_nzc_tests)) return Status::kNotConvex;
  }
  return Status::kSolved;
}

/// Adds a primal-blocking item i at `side`; a dependent one is exchanged with the active item whose multiplier
/// vanishes first. Each exchange counts as a working-set change in `iterations`.
template <class Settings, class Cache, int NV, int NM>
Status add_blocking(const Settings& s, const Cache& problem, WorkingSet<NV, NM>& ws, Iterate<NV>& iterate,
                    Factors<NV>& factor, Path<NV, NM>& path, int& iterations, int i, int side) noexcept {
  const int n = problem.n;
  double pending_lam = 0.0;  // multiplier of i built up by the exchanges
  const int new_status = (path.equality_type[i] && path.lower[i] == path.upper[i]) ? kFixed : side;
  auto& alpha = factor.coef;
  for (int attempt = 0; attempt <= n; ++attempt) {
    if (ws.size < n && factor.add(problem, ws, i, true, s.eps_li_tests)) {
      ws.status[i] = new_status;
      // add stored i at position size-1; its multiplier starts where the exchange left it.
      iterate.lam[ws.size - 1] = pending_lam;
      return Status::kSolved;
    }
    // r_i = G_W' alpha: alpha = T^{-T} (Y' r_i); qr holds Q' r_i from the failed add.
    factor.qt_row(problem, i, factor.qr);
    for (int j = 0; j < ws.size; ++j) alpha[j] = factor.qr[n - 1 - j];
    factor.T.topLeftCorner(ws.size, ws.size).template triangularView<Eigen::Lower>().transpose().solveInPlace(
        alpha.head(ws.size));
    const double sigma = side == kUpper ? 1.0 : -1.0;
    double tbest = kInf;
    int pbest = -1;
    const double tol = s.eps_den * (1.0 + alpha.head(ws.size).template lpNorm<Eigen::Infinity>());
    for (int j = 0; j < ws.size; ++j) {
      const int it = ws.active[j];
      const double a = sigma * alpha[j];
      double t = kInf;
      if (ws.status[it] == kUpper && a > tol) t = std::max(iterate.lam[j], 0.0) / a;
      if (ws.status[it] == kLower && a < -tol) t = std::min(iterate.lam[j], 0.0) / a;
      if (t < tbest) {
        tbest = t;
        pbest = j;
      }
    }
    if (pbest < 0) return Status::kPrimalInfeasible;
    iterate.lam.head(ws.size) -= (sigma * tbest) * alpha.head(ws.size);
    pending_lam += sigma * tbest;
    iterate.lam[pbest] = 0.0;
    ws.status[ws.active[pbest]] = kInactive;
    if (!remove_active(s, problem, ws, iterate, factor, path, pbest)) return Status::kNotConvex;
    ++iterations;
  }
  return Status::kNumericalFailure;
}

/// A hot start needs the previous equality-type items to still be equalities and vice versa, and the same sides
/// finite.
template <int NV, int NM>
[[nodiscard]] bool consistent_hot_start(const WorkingSet<NV, NM>& ws, const Path<NV, NM>& path) noexcept {
  for (int i = 0; i < ws.status.size(); ++i) {
    const int st = ws.status[i];
    if (st == kFixed && !path.equality_type[i]) return false;
    if (path.equality_type[i] && st != kFixed && !(st == kInactive && path.lower[i] == path.upper[i])) return false;
    if (std::isfinite(path.lower[i]) != std::isfinite(path.lower_target[i]) ||
        std::isfinite(path.upper[i]) != std::isfinite(path.upper_target[i]))
      return false;
  }
  return true;
}

}  // namespace legqp::detail::oas
