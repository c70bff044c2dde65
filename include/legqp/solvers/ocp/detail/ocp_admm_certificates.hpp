#pragma once
/// \file ocp_admm_certificates.hpp
/// \brief OcpAdmm's infeasibility certificates: OSQP's tests on the last dual increment (primal infeasibility,
/// extended by the dynamics multipliers) and on the last primal increment (dual infeasibility).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <tuple>
#include <type_traits>

#include "legqp/core/storage.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/admm/admm_common.hpp"
#include "legqp/solvers/admm/admm_termination.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_iterate.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_stage.hpp"

namespace legqp::detail::ocp_admm {

/// OSQP's certificate (admm::PrimalCertificate) from the last dual increment dy, extended by the dynamics
/// multipliers that cancel the free states' rows: support(dy) - b'pi < -eps |dy| and |rows' dy + G' pi| < eps |dy|
/// on the inputs, with eps = eps_prim_inf.
template <class Work>
bool primal_infeasible(Work& work, double eps_prim_inf) noexcept {
  detail::admm::PrimalCertificate cert(eps_prim_inf);
  for_each_stage(
      [&](int k, auto& w) {
        using W = std::remove_cvref_t<decltype(w)>;
        for (int i = 0; i < W::m; ++i) w.tmp[i] = cert.row(w.dy[i], w.lo[i], w.hi[i], w.e[i]);
        w.gu.setZero();
        w.gx.setZero();
        rows_apply_t(w, w.tmp, 1.0, w.gu, w.gx);
        if (k == 0) {  // x_0 is data: its part of the rows shifts the bounds
          if constexpr (W::ng > 0 && W::nx > 0) {
            Vec<W::ng> c0 = Vec<W::ng>::Zero();
            detail::gemm_add_blocked(c0, w.C, w.x);
            cert.support -= c0.dot(w.tmp.template tail<W::ng>());
          }
        }
      },
      work);
  if (cert.vanished()) return false;
  double sres = 0.0;
  const double res = dynamics_multipliers(work, sres);
  for_each_step(
      [&](int k, auto cur, auto) {
        auto& w = std::get<0>(cur);
        cert.support -= w.b.dot(w.pi);
        if (k == 0) {
          using W = std::remove_cvref_t<decltype(w)>;
          if constexpr (W::nx > 0) {
            Vec<W::nx_next> a0 = Vec<W::nx_next>::Zero();
            detail::gemm_add_blocked(a0, w.A, w.x);
            cert.support -= a0.dot(w.pi);
          }
        }
      },
      work);
  return cert.holds(res);
}

/// OSQP's certificate (admm::DualCertificate) from the last primal increment dx: q'dx < 0, P dx ~ 0, rows * dx
/// in the recession cone, with eps = eps_dual_inf and the cost factor c.
template <class Work>
bool dual_infeasible(Work& work, double eps_dual_inf, double c) noexcept {
  detail::admm::DualCertificate cert(eps_dual_inf);
  double qdx = 0.0, pdx = 0.0;
  for_each_stage(
      [&](int k, auto& w) {
        using W = std::remove_cvref_t<decltype(w)>;
        const Vec<W::nu> du = w.u - w.u_prev;
        Vec<W::nx> dxk = w.x - w.x_prev;
        if (k == 0) dxk.setZero();
        for (int i = 0; i < W::nu; ++i) cert.variable(du[i], w.du[i]);
        for (int i = 0; i < W::nx; ++i) cert.variable(dxk[i], w.dx[i]);
        qdx += w.r.dot(du) + w.q.dot(dxk);
        Vec<W::nu> pu = Vec<W::nu>::Zero();
        detail::gemm_add_blocked(pu, w.R, du);
        detail::gemm_add_blocked(pu, w.S, dxk);
        Vec<W::nx> pxk = Vec<W::nx>::Zero();
        detail::gemm_add_blocked(pxk, w.Q, dxk);
        detail::gemm_add_blocked(pxk, w.S.transpose(), du);
        for (int i = 0; i < W::nu; ++i) pdx = std::max(pdx, std::abs(pu[i]) / w.du[i]);
        if (k > 0)
          for (int i = 0; i < W::nx; ++i) pdx = std::max(pdx, std::abs(pxk[i]) / w.dx[i]);
        rows_apply(w, du, dxk, w.tmp);
      },
      work);
  if (cert.vanished() || !cert.cost_ok(qdx, pdx, c)) return false;
  const double eps = cert.tol();
  bool cone = true;
  for_each_stage(
      [&](int, const auto& w) {
        for (int i = 0; i < w.tmp.size(); ++i)
          cone = cone && detail::admm::in_recession_cone(w.tmp[i] / w.e[i], w.lo[i], w.hi[i], eps);
      },
      work);
  return cone;
}

}  // namespace legqp::detail::ocp_admm
