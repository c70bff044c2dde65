#pragma once
/// \file ocp_admm_polish.hpp
/// \brief OcpAdmm's polish (OSQP's, allocation-free): the equality QP on the guessed active set, regularised by
/// delta and solved by the Riccati recursion with the active rows' weights, its iterative refinement against the
/// exact system, the active-set corrections, and the acceptance test against the ADMM point.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <tuple>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/admm/admm_common.hpp"
#include "legqp/solvers/admm_settings.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_iterate.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_riccati.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_stage.hpp"

namespace legqp::detail::ocp_admm {

inline constexpr int kPolishPasses = 6;       // active-set corrections of the polish
inline constexpr int kRefineGrowth = 10;      // polish refinement: at most this many times polish_refine_iter steps
inline constexpr double kRefineTol = 1e-10;   // scaled KKT residual at which refinement stops early
inline constexpr double kRefineStall = 0.95;  // and the per-step decrease below which it stops paying

/// Stationarity residual of (u, x, y, pip) into (gu, gx), including the dynamics term G' pip.
template <class Work>
void polish_stationarity(Work& work) noexcept {
  for_each_stage(
      [&](int, auto& w) {
        w.gu = w.r;
        detail::gemm_add_blocked(w.gu, w.R, w.u);
        detail::gemm_add_blocked(w.gu, w.S, w.x);
        w.gx = w.q;
        detail::gemm_add_blocked(w.gx, w.Q, w.x);
        detail::gemm_add_blocked(w.gx, w.S.transpose(), w.u);
        rows_apply_t(w, w.y, 1.0, w.gu, w.gx);
      },
      work);
  for_each_step(
      [&](int, auto cur, auto nxt) {
        auto& w = std::get<0>(cur);
        auto& wn = std::get<0>(nxt);
        detail::gemm_add_blocked(w.gu, w.B.transpose(), w.pip);
        detail::gemm_add_blocked(w.gx, w.A.transpose(), w.pip);
        wn.gx -= w.pip;
      },
      work);
}

/// Puts back the ADMM point the polish started from (kept in the *_prev vectors) and the dynamics offsets.
template <class Work>
void restore_admm_point(Work& work) noexcept {
  for_each_stage([](int, auto& w) { w.restore_previous(); }, work);
  for_each_step([&](int, auto cur, auto) { std::get<0>(cur).bt = std::get<0>(cur).b; }, work);
}

/// OSQP's polish: equality QP on the guessed active set, regularised by delta, then refined against the exact
/// system. Works on the iterate in place, factorising into fac_pol (counted in info); restores the ADMM point
/// unless the worse of its residuals improves. True when the polished point is kept (res is then its residuals).
template <class Work, class Factors, class X0>
bool polish(Work& work, Factors& fac_pol, const X0& x0, double c, const AdmmSettings& s, SolveInfo& info,
            detail::admm::Residuals& res) noexcept {
  constexpr int nx0 = X0::RowsAtCompileTime;
  const double delta = s.delta;
  for_each_stage(
      [&](int, auto& w) {
        for (int i = 0; i < w.z.size(); ++i) {
          w.act[i] = detail::admm::guess_active(w.kind[i], w.z[i], w.y[i], w.lo[i], w.hi[i]);
          w.target[i] = w.act[i] < 0 ? w.lo[i] : (w.act[i] > 0 ? w.hi[i] : 0.0);
          w.rho_p[i] = w.act[i] != 0 ? 1.0 / delta : 0.0;
        }
        w.keep_previous();  // the ADMM point, for a possible rollback
      },
      work);
  // Active-set corrections, redone until the set settles (at most kPolishPasses solves): rows whose multiplier
  // comes out with the wrong sign leave the set (dependent active rows, such as a fixed input and a friction row
  // through it, split y arbitrarily), and rows the polished point breaks join it. The latter are rows active at
  // the optimum with a tiny multiplier that the ADMM point still leaves slack: along nearly flat cost directions
  // (force distributions weighted 1e-5 in the MPC) ADMM reaches the objective long before the point, and the
  // equality QP without such a row slides past its bound (N = 20, Np = 7: one friction row, by 3e-2).
  for (int pass = 0; pass < kPolishPasses; ++pass) {
    for_each_step([&](int, auto cur, auto) { std::get<0>(cur).bt = std::get<0>(cur).b; }, work);
    ++info.factorizations;
    if (!factorize(work, fac_pol, delta, true)) {
      restore_admm_point(work);
      return false;
    }
    // Regularised solve: (P + delta I + rows_a' rows_a / delta) x = -q + delta x_admm + rows_a' target / delta.
    // The proximal term is centred on the ADMM point: centred on 0 it pulls x toward the origin and the
    // polished point breaks rows that were guessed inactive.
    for_each_stage(
        [&](int, auto& w) {
          w.gu = w.r - delta * w.u_prev;
          w.gx = w.q - delta * w.x_prev;
          w.tmp = w.rho_p.cwiseProduct(w.target);
          rows_apply_t(w, w.tmp, -1.0, w.gu, w.gx);
        },
        work);
    riccati_solve<true>(work, fac_pol, x0);
    for_each_stage(
        [&](int, auto& w) {
          w.x = w.xt;
          w.u = w.ut;
          w.pip = w.pi;
          rows_apply(w, w.u, w.x, w.cx);
          w.y = w.rho_p.cwiseProduct(w.cx - w.target);
        },
        work);
    // Refinement: OSQP's polish_refine_iter steps, then more (up to kRefineGrowth times as many) while the exact
    // residual is above kRefineTol and still falling. Each step removes only delta / (lambda + delta) of the
    // regularisation's error along a direction of curvature lambda; nearly flat directions (the MPC's force
    // distributions, weighted 1e-5) need more than three steps.
    const int min_steps = s.polish_refine_iter;
    const int max_steps = kRefineGrowth * min_steps;
    double r_prev = kInf;
    for (int j = 0; j < max_steps; ++j) {
      polish_stationarity(work);  // (gu, gx) = current stationarity residual = -r1
      double r = 0.0;
      for_each_stage(
          [&](int k, auto& w) {
            rows_apply(w, w.u, w.x, w.cx);
            w.tmp = w.target - w.cx;  // r2 on active rows (rho_p = 0 elsewhere)
            r = std::max(r, inf_norm(w.gu));
            if (k > 0) r = std::max(r, inf_norm(w.gx));
            for (int i = 0; i < w.tmp.size(); ++i)
              if (w.act[i] != 0) r = std::max(r, std::abs(w.tmp[i]));
            w.cx = w.rho_p.cwiseProduct(w.tmp);
            rows_apply_t(w, w.cx, -1.0, w.gu, w.gx);
          },
          work);
      if (j >= min_steps && (r <= kRefineTol || r > kRefineStall * r_prev)) break;
      r_prev = r;
      for_each_step(
          [&](int, auto cur, auto nxt) {
            auto& w = std::get<0>(cur);
            const auto& wn = std::get<0>(nxt);
            w.bt = w.b - wn.x;
            detail::gemm_add_blocked(w.bt, w.A, w.x);
            detail::gemm_add_blocked(w.bt, w.B, w.u);
          },
          work);
      riccati_solve<true>(work, fac_pol, Vec<nx0>::Zero().eval());
      for_each_stage(
          [&](int k, auto& w) {
            if (k > 0) w.x += w.xt;
            w.u += w.ut;
            w.pip += w.pi;
            rows_apply(w, w.ut, w.xt, w.cx);
            w.y += w.rho_p.cwiseProduct(w.cx - w.tmp);
          },
          work);
    }
    bool changed = false;
    for_each_stage(
        [&](int, auto& w) {
          rows_apply(w, w.u, w.x, w.cx);
          for (int i = 0; i < w.y.size(); ++i) {
            if (w.kind[i] != detail::admm::RowKind::kEq && w.act[i] * w.y[i] < 0.0) {
              w.act[i] = 0;
              w.rho_p[i] = w.target[i] = 0.0;
              changed = true;
            } else if (w.act[i] == 0 && w.kind[i] != detail::admm::RowKind::kLoose) {
              const int side = detail::admm::violated_side(w.cx[i], w.lo[i], w.hi[i]);
              if (side != 0) {
                w.act[i] = side;
                w.target[i] = side < 0 ? w.lo[i] : w.hi[i];
                w.rho_p[i] = 1.0 / delta;
                changed = true;
              }
            }
          }
        },
        work);
    if (!changed) break;
  }
  for_each_step([&](int, auto cur, auto) { std::get<0>(cur).bt = std::get<0>(cur).b; }, work);
  // Candidate point: z the projection of the rows, y with the sign of its active side.
  bool finite = true;
  for_each_stage(
      [&](int, auto& w) {
        rows_apply(w, w.u, w.x, w.cx);
        for (int i = 0; i < w.z.size(); ++i) {
          w.z[i] = std::clamp(w.cx[i], w.lo[i], w.hi[i]);
          if (w.act[i] == 0) w.y[i] = 0.0;
          else if (w.kind[i] != detail::admm::RowKind::kEq) w.y[i] = w.act[i] < 0 ? std::min(w.y[i], 0.0) : std::max(w.y[i], 0.0);
        }
        finite = finite && legqp::all_finite(w.x) && legqp::all_finite(w.u) && legqp::all_finite(w.y);
      },
      work);
  const detail::admm::Residuals pr = residuals(work, c);
  const bool better = finite && detail::admm::polish_better(pr, res);
  if (better) {
    res = pr;
    return true;
  }
  restore_admm_point(work);
  return false;
}

}  // namespace legqp::detail::ocp_admm
