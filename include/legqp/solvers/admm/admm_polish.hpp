#pragma once
/// \file admm_polish.hpp
/// \brief The polish both ADMM solvers run after a solved exit, written once: the active-set guess from the
/// multipliers, the equality QP of that set regularised by delta, its iterative refinement, the active-set
/// corrections, and the acceptance test against the ADMM point. What differs between the solvers (the linear
/// algebra: DenseAdmm's dense Cholesky, OcpAdmm's stage-wise Riccati; their row storage) is the `Ops` argument.

#include <algorithm>

#include "legqp/core/numeric.hpp"
#include "legqp/core/status.hpp"
#include "legqp/solvers/admm/admm_common.hpp"
#include "legqp/solvers/admm_settings.hpp"

namespace legqp::detail::admm {

inline constexpr int kPolishPasses = 6;       // active-set corrections of the polish
inline constexpr int kRefineGrowth = 10;      // refinement: at most this many times polish_refine_iter steps
inline constexpr double kRefineTol = 1e-10;   // scaled KKT residual at which refinement stops early
inline constexpr double kRefineStall = 0.95;  // and the per-step decrease below which it stops paying

/// One constraint row as the polish sees it: its class and scaled bounds, its value `v` at the current point
/// (the rows applied to x), the iterate's z and y, and the polish's active side, target value and weight.
struct PolishRow {
  RowKind kind;
  double lo, hi, v;
  double& z;
  double& y;
  int& act;
  double& target;
  double& rho_p;
};

/// The guess of one row from the ADMM point: its side (guess_active), the bound it is held at, weight 1/delta.
inline void polish_guess(const PolishRow& r, double delta) noexcept {
  r.act = guess_active(r.kind, r.z, r.y, r.lo, r.hi);
  r.target = r.act < 0 ? r.lo : (r.act > 0 ? r.hi : 0.0);
  r.rho_p = r.act != 0 ? 1.0 / delta : 0.0;
}

/// The correction of one row after a polish pass; true when its side changed. An inequality row whose multiplier
/// came out with the wrong sign leaves the set (dependent active rows, such as a fixed input and a friction row
/// through it, split y arbitrarily); a row the polished point breaks joins it. The latter are rows active at the
/// optimum with a tiny multiplier that the ADMM point still leaves slack: along nearly flat cost directions (force
/// distributions weighted 1e-5 in the MPC) ADMM reaches the objective long before the point, and the equality QP
/// without such a row slides past its bound (N = 20, Np = 7: one friction row, by 3e-2).
inline bool polish_correct(const PolishRow& r, double delta) noexcept {
  if (r.kind != RowKind::kEq && r.act * r.y < 0.0) {
    r.act = 0;
    r.rho_p = r.target = 0.0;
    return true;
  }
  if (r.act == 0 && r.kind != RowKind::kLoose) {
    const int side = violated_side(r.v, r.lo, r.hi);
    if (side != 0) {
      r.act = side;
      r.target = side < 0 ? r.lo : r.hi;
      r.rho_p = 1.0 / delta;
      return true;
    }
  }
  return false;
}

/// The candidate point's row: z the projection of the row value, y zero when inactive and with the sign of its
/// active side otherwise (equalities keep theirs).
inline void polish_candidate(const PolishRow& r) noexcept {
  r.z = std::clamp(r.v, r.lo, r.hi);
  if (r.act == 0)
    r.y = 0.0;
  else if (r.kind != RowKind::kEq)
    r.y = r.act < 0 ? std::min(r.y, 0.0) : std::max(r.y, 0.0);
}

/// \brief OSQP's polish with legqp's two extensions (docs/admm.md): active-set passes that add rows as well as
/// drop them, and refinement that goes on while it pays.
///
/// `Ops` provides, on the solver's scaled iterate: `polish_rows(f)` (calls f(PolishRow) for every row, with v
/// the rows at the current point), `polish_rows_at_point()` (recomputes those row values), `polish_keep()` and
/// `polish_restore()` (the ADMM point, for the rollback), `polish_factorize()` (the regularised KKT matrix with
/// weights rho_p and delta, into a factorisation other than the ADMM's; false on failure), `polish_solve()` (the
/// regularised solve: x from (P + delta I + G_a' G_a / delta) x = -q + delta x_admm + G_a' target / delta, then
/// y = rho_p .* (G x - target)), `polish_residual()` (the unregularised KKT residual's inf-norm, leaving the
/// correction's right-hand side ready), `polish_refine()` (one correction solve with the regularised factor,
/// applied to x and y), `polish_finish()` (whatever the solver reset for the polish's solves), `polish_finite()`
/// and `residuals()`.
struct Polish {
  /// Runs the polish; true when the polished point is kept (res then holds its residuals), else the ADMM point
  /// is restored. Each factorisation is counted in info.
  template <class Ops>
  static bool run(Ops& ops, const AdmmSettings& s, SolveInfo& info, Residuals& res) noexcept {
    const double delta = s.delta;
    ops.polish_rows([&](const PolishRow& r) { polish_guess(r, delta); });
    ops.polish_keep();
    // Passes until the active set settles (at most kPolishPasses solves).
    for (int pass = 0; pass < kPolishPasses; ++pass) {
      ++info.factorizations;
      if (!ops.polish_factorize()) {
        ops.polish_restore();
        return false;
      }
      ops.polish_solve();
      // Refinement: OSQP's polish_refine_iter steps, then more (up to kRefineGrowth times as many) while the
      // exact residual is above kRefineTol and still falling. Each step removes only delta / (lambda + delta) of
      // the regularisation's error along a direction of curvature lambda; nearly flat directions (the MPC's
      // force distributions, weighted 1e-5) need more than three steps.
      const int min_steps = s.polish_refine_iter;
      const int max_steps = kRefineGrowth * min_steps;
      double r_prev = kInf;
      for (int j = 0; j < max_steps; ++j) {
        const double r = ops.polish_residual();
        if (j >= min_steps && (r <= kRefineTol || r > kRefineStall * r_prev)) break;
        r_prev = r;
        ops.polish_refine();
      }
      ops.polish_rows_at_point();
      bool changed = false;
      ops.polish_rows([&](const PolishRow& r) { changed = polish_correct(r, delta) || changed; });
      if (!changed) break;
    }
    ops.polish_finish();
    ops.polish_rows_at_point();
    ops.polish_rows([](const PolishRow& r) { polish_candidate(r); });
    const bool finite = ops.polish_finite();
    const Residuals pr = ops.residuals();
    if (finite && polish_better(pr, res)) {
      res = pr;
      return true;
    }
    ops.polish_restore();
    return false;
  }
};

}  // namespace legqp::detail::admm
