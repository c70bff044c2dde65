#pragma once
/// \file ocp_admm_iterate.hpp
/// \brief OcpAdmm's iterate: its cold and warm starts, OSQP's ADMM step on it (x-update by the cached Riccati
/// factorisation, over-relaxation, projection, dual update), its residuals with the dynamics multipliers and
/// OSQP 1.x's duality gap, and the solution it stands for in the unscaled problem.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <tuple>
#include <type_traits>

#include "legqp/core/solver.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/kernels/constraint_sides.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/admm/admm_common.hpp"
#include "legqp/solvers/admm/admm_termination.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_riccati.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_stage.hpp"

namespace legqp::detail::ocp_admm {

/// The starting iterate: zero for `kNone`, else sol's u, x scaled (and for `kPrimalDual` its multipliers, as
/// y = c (lam_upper - lam_lower) ./ e), with x_0 the given state and z the rows at the start.
template <class Work, class Sol, class X0>
void initialise(Work& work, const Sol& sol, WarmStart ws, const X0& x0, double c) noexcept {
  constexpr int nx0 = X0::RowsAtCompileTime;
  for_each_stage(
      [&](int k, auto& w, const auto& ss) {
        using W = std::remove_cvref_t<decltype(w)>;
        constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
        if (ws == WarmStart::kNone) {
          w.x.setZero();
          w.u.setZero();
          w.z.setZero();
          w.y.setZero();
        } else {
          w.x = ss.x.cwiseQuotient(w.dx);
          w.u = ss.u.cwiseQuotient(w.du);
          if (ws == WarmStart::kPrimalDual) {
            // y = c * (lam_upper - lam_lower) ./ e
            w.y.template head<nbu>() = ss.lam_ubu - ss.lam_lbu;
            w.y.template segment<nbx>(nbu) = ss.lam_ubx - ss.lam_lbx;
            w.y.template tail<ng>() = ss.lam_ug - ss.lam_lg;
            w.y = c * w.y.cwiseQuotient(w.e);
          } else {
            w.y.setZero();
          }
        }
        if (k == 0) {
          if constexpr (nx0 > 0) w.x = x0;
        }
        if (ws != WarmStart::kNone) rows_apply(w, w.u, w.x, w.z);
      },
      work, sol.stages);
}

/// One ADMM iteration (OSQP's): x-update with the factorisation F, over-relaxation by alpha, projection of the
/// rows onto their bounds, dual update; dy keeps the dual increment for the certificates.
template <class Work, class Factors, class X0>
void admm_iteration(Work& work, Factors& F, const X0& x0, double sigma, double alpha) noexcept {
  for_each_stage(
      [&](int, auto& w) {
        w.keep_previous();
        w.gu = w.r - sigma * w.u_prev;
        w.gx = w.q - sigma * w.x_prev;
        w.tmp = w.rho.cwiseProduct(w.z_prev) - w.y;
        rows_apply_t(w, w.tmp, -1.0, w.gu, w.gx);
      },
      work);
  kkt_solve(work, F, x0, false);
  for_each_stage(
      [&](int, auto& w) {
        rows_apply(w, w.ut, w.xt, w.cx);
        w.x = alpha * w.xt + (1.0 - alpha) * w.x_prev;
        w.u = alpha * w.ut + (1.0 - alpha) * w.u_prev;
        for (int i = 0; i < w.z.size(); ++i)
          detail::admm::project_row(alpha, w.cx[i], w.z_prev[i], w.rho[i], w.lo[i], w.hi[i], w.z[i], w.y[i], w.dy[i]);
      },
      work);
}

/// Multipliers of the dynamics that make every free state's stationarity row exact, for the gradient held in
/// (gu, gx); returns max |u-row residual ./ du| and writes the scaled residual norm to sres.
template <class Work>
double dynamics_multipliers(Work& work, double& sres) noexcept {
  for_each_step_reverse(
      [&](int, auto cur, auto nxt) {
        auto& w = std::get<0>(cur);
        const auto& wn = std::get<0>(nxt);
        w.pi = wn.gx;
        detail::gemm_add_blocked(w.pi, wn.A.transpose(), wn.pi);
      },
      work);
  double res = 0.0;
  sres = 0.0;
  for_each_stage(
      [&](int, auto& w) {
        using W = std::remove_cvref_t<decltype(w)>;
        Vec<W::nu> ru = w.gu;
        detail::gemm_add_blocked(ru, w.B.transpose(), w.pi);
        for (int i = 0; i < W::nu; ++i) {
          sres = std::max(sres, std::abs(ru[i]));
          res = std::max(res, std::abs(ru[i]) / w.du[i]);
        }
      },
      work);
  return res;
}

/// OSQP 1.x's duality gap w'Pw + q'w + SC(y) of the full problem (rows and dynamics), as admm::set_duality_gap
/// defines it: the sums r'w + y'(z - G w) + y_dyn'(b - E w), w'Pw and q'w; the dynamics' term keeps x_0's data
/// terms out. Needs the gradient in (gu, gx) and pi from residuals().
template <class Work>
void duality_gap(Work& work, double c, detail::admm::Residuals& r) noexcept {
  double gap = 0.0, wpw = 0.0, qw = 0.0;
  for_each_stage(
      [&](int k, auto& w) {
        using W = std::remove_cvref_t<decltype(w)>;
        Vec<W::nu> ru = w.gu;
        detail::gemm_add_blocked(ru, w.B.transpose(), w.pi);
        gap += ru.dot(w.u);
        gap += w.y.dot(w.z - w.cx);
        Vec<W::nu> pu = Vec<W::nu>::Zero();
        detail::gemm_add_blocked(pu, w.R, w.u);
        wpw += w.u.dot(pu);
        qw += w.r.dot(w.u);
        if (k > 0) {
          Vec<W::nx> pxk = Vec<W::nx>::Zero();
          detail::gemm_add_blocked(pxk, w.Q, w.x);
          detail::gemm_add_blocked(pu.setZero(), w.S, w.x);
          wpw += w.x.dot(pxk) + 2.0 * w.u.dot(pu);
          qw += w.q.dot(w.x);
        } else if constexpr (W::nx > 0) {  // x_0 is data: S_0 x_0 is a linear term
          detail::gemm_add_blocked(pu.setZero(), w.S, w.x);
          qw += w.u.dot(pu);
        }
      },
      work);
  for_each_step(
      [&](int, auto cur, auto nxt) {
        auto& w = std::get<0>(cur);
        const auto& wn = std::get<0>(nxt);
        auto defect = (w.b - wn.x).eval();  // A x + B u + b - x_next
        detail::gemm_add_blocked(defect, w.A, w.x);
        detail::gemm_add_blocked(defect, w.B, w.u);
        gap -= w.pi.dot(defect);
      },
      work);
  detail::admm::set_duality_gap(r, gap, wpw, qw, c);
}

/// Residuals of the current (u, x, z, y). Leaves the full gradient in (gu, gx) and the multipliers in pi.
template <class Work>
detail::admm::Residuals residuals(Work& work, double c) noexcept {
  detail::admm::Residuals r;
  detail::admm::DualNorms norms;
  for_each_stage(
      [&](int k, auto& w) {
        using W = std::remove_cvref_t<decltype(w)>;
        constexpr int nu = W::nu, nx = W::nx;
        rows_apply(w, w.u, w.x, w.cx);
        for (int i = 0; i < W::m; ++i) detail::admm::fold_primal_row(r, w.cx[i], w.z[i], w.e[i]);
        Vec<nu> pu = Vec<nu>::Zero();
        detail::gemm_add_blocked(pu, w.R, w.u);
        detail::gemm_add_blocked(pu, w.S, w.x);
        Vec<nx> pxk = Vec<nx>::Zero();
        detail::gemm_add_blocked(pxk, w.Q, w.x);
        detail::gemm_add_blocked(pxk, w.S.transpose(), w.u);
        Vec<nu> cu = Vec<nu>::Zero();
        Vec<nx> cxk = Vec<nx>::Zero();
        rows_apply_t(w, w.y, 1.0, cu, cxk);
        // Unscaled norms divide by c .* d; the state of stage 0 is data and has no row.
        auto fold = [&](const auto& pv, const auto& cv, const auto& qv, const auto& dv) {
          for (int i = 0; i < pv.size(); ++i) norms.fold(pv[i], cv[i], qv[i], 1.0 / (c * dv[i]));
        };
        fold(pu, cu, w.r, w.du);
        if (k > 0) fold(pxk, cxk, w.q, w.dx);
        w.gu = pu + w.r + cu;
        w.gx = pxk + w.q + cxk;
      },
      work);
  double sres = 0.0;
  r.dual = dynamics_multipliers(work, sres) / c;
  r.sdual = sres;
  norms.finish(r);
  duality_gap(work, c, r);
  return r;
}

/// The unscaled solution of the final iterate: u, x (x_0 the given state), the bound multipliers with HPIPM's
/// signs (lam_u = max(y, 0), lam_l = max(-y, 0)) and pi from the exact state stationarity rows.
template <class Work, class Sol, class X0>
void write_solution(Work& work, Sol& sol, const X0& x0, double c) noexcept {
  constexpr int nx0 = X0::RowsAtCompileTime;
  residuals(work, c);  // gradient and pi of the final point
  for_each_stage(
      [&](int k, const auto& w, auto& ss) {
        using W = std::remove_cvref_t<decltype(w)>;
        ss.u = w.du.cwiseProduct(w.u);
        ss.x = w.dx.cwiseProduct(w.x);
        if (k == 0) {
          if constexpr (nx0 > 0) ss.x = x0;
        }
        // y's positive part on the upper sides, its negative part on the lower ones; the rows' blocks are the
        // kernel's one row order [u boxes; x boxes; general rows].
        Vec<W::m> up, lw;
        for (int i = 0; i < W::m; ++i) {
          const double yi = w.e[i] * w.y[i] / c;
          up[i] = std::max(yi, 0.0);
          lw[i] = std::max(-yi, 0.0);
        }
        using Sides = ConstraintSides<W::nbu, W::nbx, W::ng>;
        Sides::split_rows(up, ss.lam_ubu, ss.lam_ubx, ss.lam_ug);
        Sides::split_rows(lw, ss.lam_lbu, ss.lam_lbx, ss.lam_lg);
      },
      work, sol.stages);
  for_each_step(
      [&](int, auto cur, auto nxt) {
        const auto& w = std::get<0>(cur);
        auto& ss = std::get<1>(cur);
        const auto& wn = std::get<0>(nxt);
        ss.pi = w.pi.cwiseQuotient(wn.dx) / c;
      },
      work, sol.stages);
}

}  // namespace legqp::detail::ocp_admm
