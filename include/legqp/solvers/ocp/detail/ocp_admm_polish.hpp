#pragma once
/// \file ocp_admm_polish.hpp
/// \brief OcpAdmm's side of the shared polish (admm/admm_polish.hpp, allocation-free): its rows stage by stage, the
/// equality QP on the guessed active set regularised by delta and solved by the Riccati recursion with the active
/// rows' weights, and the refinement's residual and correction against the exact system with the dynamics.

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
#include "legqp/solvers/admm/admm_polish.hpp"
#include "legqp/solvers/admm_settings.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_iterate.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_riccati.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_stage.hpp"

namespace legqp::detail::ocp_admm {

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

/// Puts back the dynamics offsets bt that the refinement's solves change.
template <class Work>
void reset_dynamics_offsets(Work& work) noexcept {
  for_each_step([&](int, auto cur, auto) { std::get<0>(cur).bt = std::get<0>(cur).b; }, work);
}

/// Puts back the ADMM point the polish started from (kept in the *_prev vectors) and the dynamics offsets.
template <class Work>
void restore_admm_point(Work& work) noexcept {
  for_each_stage([](int, auto& w) { w.restore_previous(); }, work);
  reset_dynamics_offsets(work);
}

/// The shared polish's operations (admm::Polish) on OcpAdmm's stages, factorising into fac_pol.
template <class Work, class Factors, class X0>
struct PolishOps {
  static constexpr int nx0 = X0::RowsAtCompileTime;
  Work& work;
  Factors& fac_pol;
  const X0& x0;
  double c, delta;

  template <class F>
  void polish_rows(F&& f) noexcept {
    for_each_stage(
        [&](int, auto& w) {
          for (int i = 0; i < w.z.size(); ++i)
            f(detail::admm::PolishRow{w.kind[i], w.lo[i], w.hi[i], w.cx[i], w.z[i], w.y[i], w.act[i], w.target[i],
                                      w.rho_p[i]});
        },
        work);
  }
  void polish_rows_at_point() noexcept {
    for_each_stage([](int, auto& w) { rows_apply(w, w.u, w.x, w.cx); }, work);
  }
  void polish_keep() noexcept {
    for_each_stage([](int, auto& w) { w.keep_previous(); }, work);  // the ADMM point, for a possible rollback
  }
  void polish_restore() noexcept { restore_admm_point(work); }
  bool polish_factorize() noexcept {
    reset_dynamics_offsets(work);
    return factorize(work, fac_pol, delta, true);
  }
  // Regularised solve: (P + delta I + rows_a' rows_a / delta) x = -q + delta x_admm + rows_a' target / delta.
  // The proximal term is centred on the ADMM point: centred on 0 it pulls x toward the origin and the polished
  // point breaks rows that were guessed inactive.
  void polish_solve() noexcept {
    for_each_stage(
        [&](int, auto& w) {
          w.gu = w.r - delta * w.u_prev;
          w.gx = w.q - delta * w.x_prev;
          w.tmp = w.rho_p.cwiseProduct(w.target);
          rows_apply_t(w, w.tmp, -1.0, w.gu, w.gx);
        },
        work);
    kkt_solve(work, fac_pol, x0, true);
    for_each_stage(
        [&](int, auto& w) {
          w.x = w.xt;
          w.u = w.ut;
          w.pip = w.pi;
          rows_apply(w, w.u, w.x, w.cx);
          w.y = w.rho_p.cwiseProduct(w.cx - w.target);
        },
        work);
  }
  // The exact residual: stationarity -r1 in (gu, gx), r2 = target - rows x on the active rows in tmp; leaves
  // (gu, gx) = -r1 - rows_a' r2 / delta, the correction's gradient.
  double polish_residual() noexcept {
    polish_stationarity(work);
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
    return r;
  }
  // One correction: the dynamics defects as offsets, the regularised solve, the step on (u, x, pip, y).
  void polish_refine() noexcept {
    for_each_step(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          const auto& wn = std::get<0>(nxt);
          w.bt = w.b - wn.x;
          detail::gemm_add_blocked(w.bt, w.A, w.x);
          detail::gemm_add_blocked(w.bt, w.B, w.u);
        },
        work);
    kkt_solve(work, fac_pol, Vec<nx0>::Zero().eval(), true);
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
  void polish_finish() noexcept { reset_dynamics_offsets(work); }
  bool polish_finite() noexcept {
    bool finite = true;
    for_each_stage(
        [&](int, const auto& w) {
          finite = finite && legqp::all_finite(w.x) && legqp::all_finite(w.u) && legqp::all_finite(w.y);
        },
        work);
    return finite;
  }
  detail::admm::Residuals residuals() noexcept { return ocp_admm::residuals(work, c); }
};

/// OSQP's polish (admm::Polish) on the stages: works on the iterate in place, factorising into fac_pol (counted
/// in info); restores the ADMM point unless the worse of its residuals improves. True when the polished point is
/// kept (res is then its residuals).
template <class Work, class Factors, class X0>
bool polish(Work& work, Factors& fac_pol, const X0& x0, double c, const AdmmSettings& s, SolveInfo& info,
            detail::admm::Residuals& res) noexcept {
  PolishOps<Work, Factors, X0> ops{work, fac_pol, x0, c, s.delta};
  return detail::admm::Polish::run(ops, s, info, res);
}

}  // namespace legqp::detail::ocp_admm
