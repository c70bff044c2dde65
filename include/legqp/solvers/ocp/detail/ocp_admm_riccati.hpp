#pragma once
/// \file ocp_admm_riccati.hpp
/// \brief OcpAdmm's x-update: the backward Riccati factorisation of the stage-wise KKT system with the rows'
/// weights (rho for the ADMM, 1/delta on the active rows for the polish), and its solve for a right-hand side.
///
/// This is deliberately not the kernel layer's recursion (kernels/riccati.hpp, the square-root form
/// P = Qt + A'P A - Wt Wt' with Wt = (St + B'P A)' L^{-T}): it keeps the explicit gain K = -Rb^{-1} Sb and
/// P = Q + A'P A + Sb' K of every stage, so that one factorisation serves the many solves of the iterations and of
/// later solves with the same matrices and rho at the cost of a matrix-vector product per stage. The two forms
/// round differently: merging them would change OcpAdmm's results.

#include <Eigen/Core>
#include <tuple>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/kernels/cholesky.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/kernels/triangular.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_stage.hpp"

namespace legqp::detail::ocp_admm {

/// Stage Hessian of the x-update: [R S; S' Q] + sigma I + rows' * diag(weights) * rows, into the stage's Ru, Sx
/// and Qx.
template <class W, class V, class MQ>
void stage_hessian(W& w, const V& wt, double sigma, MQ& Qx) noexcept {
  constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
  auto& Ru = w.Ru;
  auto& Sx = w.Sx;
  Ru = w.R;
  Ru.diagonal().array() += sigma;
  Qx = w.Q;
  Qx.diagonal().array() += sigma;
  Sx = w.S;
  for (int i = 0; i < nbu; ++i) Ru(w.idxbu[i], w.idxbu[i]) += wt[i] * w.abu[i] * w.abu[i];
  for (int i = 0; i < nbx; ++i) Qx(w.idxbx[i], w.idxbx[i]) += wt[nbu + i] * w.abx[i] * w.abx[i];
  if constexpr (ng > 0) {
    const Vec<ng> wg = wt.template tail<ng>();
    w.WD.noalias() = wg.asDiagonal() * w.D;
    w.WC.noalias() = wg.asDiagonal() * w.C;
    detail::gemm_add_blocked(Ru, w.D.transpose(), w.WD);
    detail::gemm_add_blocked(Sx, w.WD.transpose(), w.C);
    detail::gemm_add_blocked(Qx, w.C.transpose(), w.WC);
  }
}

/// Cholesky of the stage's reduced input Hessian into f: Eigen's LLT on fixed blocks, the in-place column
/// kernel on heap blocks (Eigen's blocked LLT would take heap scratch there). False on a non-positive pivot.
template <class F, class M>
bool factor_inputs(F& f, const M& Rb) noexcept {
  if constexpr (F::kLarge) {
    f.L = Rb;
    return detail::cholesky_lower_cols(f.L, F::nu, 0.0, 0.0) == detail::CholResult::kOk;
  } else {
    f.llt.compute(Rb);
    return f.llt.info() == Eigen::Success && f.llt.matrixLLT().diagonal().minCoeff() > 0.0;
  }
}

/// X <- Rb^{-1} X, column by column, with the factor of factor_inputs.
template <class F, class X>
void solve_inputs(const F& f, X& X_) noexcept {
  if constexpr (F::kLarge) {
    if constexpr (X::ColsAtCompileTime != 0)  // (a first stage with x_0 eliminated has K of 0 columns)
      for (Eigen::Index j = 0; j < X_.cols(); ++j) {
        detail::solve_lower_cols(f.L, F::nu, X_.col(j));
        detail::solve_lower_transpose_cols(f.L, F::nu, X_.col(j));
      }
  } else if constexpr (X::ColsAtCompileTime != 0) {  // (zero columns: Eigen would bind a null reference)
    f.llt.solveInPlace(X_);
  }
}

/// True when every stage's P and K are finite.
template <class Factors>
bool all_finite_factor(const Factors& F) noexcept {
  bool ok = true;
  for_each_stage([&](int, const auto& f) { ok = ok && legqp::all_finite(f.P) && legqp::all_finite(f.K); }, F);
  return ok;
}

/// Backward Riccati factorisation into F with row weights rho (ADMM) or rho_p (polish). False on a non-positive
/// pivot or a non-finite factor.
template <class Work, class Factors>
bool factorize(Work& work, Factors& F, double sigma, bool for_polish) noexcept {
  bool ok = true;
  {
    auto& w = work.terminal();
    using W = std::remove_cvref_t<decltype(w)>;
    Mat<W::nx, W::nx> Qx;
    stage_hessian(w, for_polish ? w.rho_p : w.rho, sigma, Qx);
    F.terminal().P = Qx;
  }
  for_each_step_reverse(
      [&](int, auto cur, auto nxt) {
        auto& w = std::get<0>(cur);
        auto& f = std::get<1>(cur);
        const auto& fn = std::get<1>(nxt);
        using W = std::remove_cvref_t<decltype(w)>;
        constexpr int nu = W::nu, nx = W::nx;
        Mat<nx, nx> Qx;
        stage_hessian(w, for_polish ? w.rho_p : w.rho, sigma, Qx);
        Mat<W::nx_next, nx> PA = Mat<W::nx_next, nx>::Zero();
        detail::gemm_add_blocked(PA, fn.P, w.A);
        Mat<nx, nx> Pk = Qx;
        detail::gemm_add_blocked(Pk, w.A.transpose(), PA);
        if constexpr (nu > 0) {
          // Rb = Ru + B'PB and Sb = Sx + B'PA, accumulated in place.
          w.BP.setZero();
          detail::gemm_add_blocked(w.BP, w.B.transpose(), fn.P);
          detail::gemm_add_blocked(w.Ru, w.BP, w.B);
          detail::gemm_add_blocked(w.Sx, w.BP, w.A);
          if (!factor_inputs(f, w.Ru)) {
            ok = false;
            return;
          }
          f.K = w.Sx;
          solve_inputs(f, f.K);
          f.K = -f.K;
          detail::gemm_add_blocked(Pk, w.Sx.transpose(), f.K);
        }
        f.P = 0.5 * (Pk + Pk.transpose());
      },
      work, F);
  return ok && all_finite_factor(F);
}

/// Solves min sum 1/2 z'H z + [gu; gx]'z subject to x_{k+1} = A x_k + B u_k + bt_k, x_0 = x_init, with the
/// factorisation F. Result in ut, xt (and pi when WithPi).
template <bool WithPi, class Work, class Factors, class X0>
void riccati_solve(Work& work, Factors& F, const X0& x_init) noexcept {
  F.terminal().p = work.terminal().gx;
  for_each_step_reverse(
      [&](int, auto cur, auto nxt) {
        auto& w = std::get<0>(cur);
        auto& f = std::get<1>(cur);
        const auto& fn = std::get<1>(nxt);
        using W = std::remove_cvref_t<decltype(w)>;
        Vec<W::nx_next> h = fn.p;
        detail::gemm_add_blocked(h, fn.P, w.bt);
        f.p = w.gx;
        detail::gemm_add_blocked(f.p, w.A.transpose(), h);
        if constexpr (W::nu > 0) {
          Vec<W::nu> rb = w.gu;
          detail::gemm_add_blocked(rb, w.B.transpose(), h);
          f.kv = rb;
          solve_inputs(f, f.kv);
          f.kv = -f.kv;
          detail::gemm_add_blocked(f.p, f.K.transpose(), rb);
        }
      },
      work, F);
  work.template stage<0>().xt = x_init;
  for_each_step(
      [&](int, auto cur, auto nxt) {
        auto& w = std::get<0>(cur);
        const auto& f = std::get<1>(cur);
        auto& wn = std::get<0>(nxt);
        const auto& fn = std::get<1>(nxt);
        w.ut = f.kv;
        detail::gemm_add_blocked(w.ut, f.K, w.xt);
        wn.xt = w.bt;
        detail::gemm_add_blocked(wn.xt, w.A, w.xt);
        detail::gemm_add_blocked(wn.xt, w.B, w.ut);
        if constexpr (WithPi) {
          w.pi = fn.p;
          detail::gemm_add_blocked(w.pi, fn.P, wn.xt);
        }
      },
      work, F);
}

}  // namespace legqp::detail::ocp_admm
