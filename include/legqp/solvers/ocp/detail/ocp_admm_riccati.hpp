#pragma once
/// \file ocp_admm_riccati.hpp
/// \brief OcpAdmm's x-update on the kernel layer's Riccati recursion (kernels/riccati.hpp): the stage blocks
/// with the rows' weights (rho for the ADMM, 1/delta on the active rows for the polish), and the solve for
/// absolute (u, x) with x_0 given.
///
/// The kernel solves for a step from dx_0 = 0; OcpAdmm's x_0 is data, so its solve folds x_0 into stage 0:
/// rb_0 = A_0 x_0 + bt_0 and gu_0 += St_0 x_0, after which x_k = dx_k for k > 0. Its factor (L, Wt, P) stays in
/// the factor stages, so one factorisation serves the many solves of the iterations.

#include <Eigen/Core>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/kernels/cholesky.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/kernels/riccati.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_stage.hpp"

namespace legqp::detail::ocp_admm {

/// Stage blocks of the x-update (the kernel's stage-block callback): [R S; S' Q] + sigma I + rows' diag(wt) rows,
/// into (Rt, St, Qt); f holds the weighted rows. Always writes St.
template <class W, class F, class V, class MR, class MS, class MQ>
bool stage_blocks(const W& w, F& f, const V& wt, double sigma, MR& Rt, MS& St, MQ& Qt) noexcept {
  constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
  Rt = w.R;
  Rt.diagonal().array() += sigma;
  Qt = w.Q;
  Qt.diagonal().array() += sigma;
  St = w.S;
  for (int i = 0; i < nbu; ++i) Rt(w.idxbu[i], w.idxbu[i]) += wt[i] * w.abu[i] * w.abu[i];
  for (int i = 0; i < nbx; ++i) Qt(w.idxbx[i], w.idxbx[i]) += wt[nbu + i] * w.abx[i] * w.abx[i];
  if constexpr (ng > 0) {
    const Vec<ng> wg = wt.template tail<ng>();
    f.WD.noalias() = wg.asDiagonal() * w.D;
    f.WC.noalias() = wg.asDiagonal() * w.C;
    detail::gemm_add_blocked(Rt, w.D.transpose(), f.WD);
    detail::gemm_add_blocked(St, f.WD.transpose(), w.C);
    detail::gemm_add_blocked(Qt, w.C.transpose(), f.WC);
  }
  return true;
}

/// True when every stage's factor (L's pivots, Wt, P) is finite.
template <class Factors>
bool all_finite_factor(const Factors& F) noexcept {
  bool ok = true;
  for_each_stage(
      [&](int, const auto& f) {
        ok = ok && legqp::all_finite(f.P) && legqp::all_finite(f.Wt) && legqp::all_finite(f.Ldinv);
      },
      F);
  return ok;
}

/// Backward Riccati factorisation into F with row weights rho (ADMM) or rho_p (polish). False on a non-positive
/// pivot (no regularised retry: the ADMM's sigma keeps the blocks definite) or a non-finite factor.
template <class Work, class Factors>
bool factorize(Work& work, Factors& F, double sigma, bool for_polish) noexcept {
  // The patterns of the scaled A and B (those of the given ones): cheap beside the factorisation, and found here
  // so that the two factor arrays need no setup of their own.
  for_each_stage(
      [&](int k, const auto& w, auto& f) {
        using W = std::remove_cvref_t<decltype(w)>;
        f.x0_stage = k == 0 && W::nx > 0;
        if constexpr (W::nx_next > 0) {
          f.a_pat.find(w.A);
          f.b_pat.find(w.B);
        }
      },
      work, F);
  const CholResult r = detail::riccati_factorize(
      work, F,
      [&](const auto& w, auto& f, auto& Rt, auto& St, auto& Qt) {
        return stage_blocks(w, f, for_polish ? w.rho_p : w.rho, sigma, Rt, St, Qt);
      },
      RiccatiPivots{0.0, 0.0});
  return r == CholResult::kOk && all_finite_factor(F);
}

/// Solves min sum 1/2 z'H z + [gu; gx]'z subject to x_{k+1} = A x_k + B u_k + bt_k, x_0 = x_init, with the
/// factorisation F. Result in ut, xt (and pi when with_pi: the polish; one instantiation serves both).
template <class Work, class Factors, class X0>
void kkt_solve(Work& work, Factors& F, const X0& x_init, bool with_pi) noexcept {
  constexpr int nx0 = X0::RowsAtCompileTime;
  detail::riccati_solve(work, F, [&](const auto& w, auto& f, auto& gu, auto& gx) {
    using W = std::remove_cvref_t<decltype(w)>;
    gu = w.gu;
    gx = w.gx;
    if constexpr (W::nx_next > 0) f.rb = w.bt;
    if constexpr (nx0 > 0 && W::nx == nx0 && W::nx_next > 0) {
      if (f.x0_stage) {
        detail::gemm_add_blocked(gu, f.Sk, x_init);
        detail::gemm_add_blocked(f.rb, w.A, x_init);
      }
    }
  }, with_pi);
  for_each_stage(
      [&](int k, auto& w, const auto& f) {
        using W = std::remove_cvref_t<decltype(w)>;
        w.ut = f.du;
        w.xt = f.dx;
        if constexpr (nx0 > 0 && W::nx == nx0) {
          if (k == 0) w.xt = x_init;
        }
        if (with_pi) w.pi = f.dpi;
      },
      work, F);
}

}  // namespace legqp::detail::ocp_admm
