#pragma once
/// \file riccati_ipm_iterate.hpp
/// \brief RiccatiIpm's iterate on the stage structure: its cold and warm starts (slacks and multipliers by
/// HPIPM's rules), the residuals of the KKT system at it, and the solution it stands for in the original problem.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/ipm/ipm_core.hpp"
#include "legqp/solvers/ocp/detail/riccati_ipm_stage.hpp"

namespace legqp::detail::riccati_ipm {

/// x_0 of the iterate = the given state, when the first stage has states.
template <class Problem, class Wk>
void set_x0(const Problem& qp, Wk& w) noexcept {
  if constexpr (Wk::nx == Problem::nx0 && Wk::nx > 0) w.x = qp.x0;
}

/// x_0 of a solution = the given state, when the first stage has states.
template <class Problem, class S>
void set_x0_sol(const Problem& qp, S& s) noexcept {
  if constexpr (S::nx == Problem::nx0 && S::nx > 0) s.x = qp.x0;
}

/// The zero point (fixed inputs at their values, x_0 given), no multipliers, unit slacks, no step.
template <class Problem, class Work>
void set_point_zero(const Problem& qp, Work& work) noexcept {
  for_each_stage(
      [&](int k, auto& w) {
        w.u = w.ufix;
        w.x.setZero();
        if (k == 0) set_x0(qp, w);
        w.pi.setZero();
        w.reset();
      },
      work);
}

/// Slacks from the primal point; boxes are pushed inside by thr first (HPIPM's t0_init = 2 rule).
template <class Problem, class Work>
void init_slacks(const Problem& qp, Work& work, double mu0, bool keep_dual) noexcept {
  constexpr double thr = 0.1;
  for_each_stage(
      [&](int k, const auto& st, auto& w) {
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nbu = St::nbu, nbx = St::nbx, nh = St::nbu + St::nbx + St::ng;
        // Push boxed variables inside their boxes (not x_0, which is given).
        for (int i = 0; i < nbu + nbx; ++i) {
          if (w.row_unmasked(i) || (i >= nbu && k == 0)) continue;
          const SideRow row = w.row(i);
          double& z = row.kind == SideRowKind::kBox0 ? w.u[st.idxbu[row.index]] : w.x[st.idxbx[row.index]];
          w.push_inside(i, z, thr);
        }
        Vec<nh> v;
        detail::constraint_values(st, w, w.u, w.x, v);
        w.init(v, thr, mu0, keep_dual);
      },
      qp.stages, work);
}

/// The warm point from `sol`: its u, x (fixed inputs at their values), with `dual` its pi and multipliers, then
/// the slacks from the primal point; non-finite warm data is replaced by the cold point.
template <class Problem, class Work, class Solution>
void load_warm(const Problem& qp, Work& work, const Solution& sol, bool dual, double mu0, double floor_t) noexcept {
  for_each_stage(
      [&](int k, auto& w, const auto& s) {
        using Wk = std::remove_cvref_t<decltype(w)>;
        for (int j = 0; j < Wk::nu; ++j) w.u[j] = w.fixed[j] != 0.0 ? w.ufix[j] : s.u[j];
        w.x = s.x;
        if (k == 0) set_x0(qp, w);
        if (dual) {
          w.pi = s.pi;
          w.stack(w.lam, s.lam_lbu, s.lam_ubu, s.lam_lbx, s.lam_ubx, s.lam_lg, s.lam_ug);
        } else {
          w.pi.setZero();
        }
        // Non-finite warm data is replaced by a cold value.
        if (!legqp::all_finite(w.u) || !legqp::all_finite(w.x) || !legqp::all_finite(w.pi) ||
            !legqp::all_finite(w.lam)) {
          w.u = w.ufix;
          w.x.setZero();
          if (k == 0) set_x0(qp, w);
          w.pi.setZero();
          w.lam.setZero();
        }
      },
      work, sol.stages);
  if (!dual) {
    init_slacks(qp, work, mu0, false);
    return;
  }
  // Hot start: slacks from the primal point, both kept off zero so the first step can move.
  for_each_stage(
      [&](int, const auto& st, auto& w) {
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nh = St::nbu + St::nbx + St::ng;
        Vec<nh> v;
        detail::constraint_values(st, w, w.u, w.x, v);
        w.init(v, floor_t, 0.0, true);
      },
      qp.stages, work);
}

/// Computes every residual at the current point, their norms, and returns mu (mean complementarity).
template <class Problem, class Work>
double compute_residuals(const Problem& qp, Work& work, bool with_ineq, int num_sides, IpmResidualNorms& res) noexcept {
  double stat = 0.0, eq = 0.0, ineq = 0.0, comp = 0.0, sum_comp = 0.0;
  for_each_stage(
      [&](int k, const auto& st, auto& w) {
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nh = St::nbu + St::nbx + St::ng;
        detail::gemm_set(w.ru, st.R, w.u);
        if (w.has_S) detail::gemm_add(w.ru, st.S, w.x);
        w.ru += st.r;
        detail::gemm_set(w.rx, st.Q, w.x);
        if (w.has_S) detail::gemm_add(w.rx, st.S.transpose(), w.u);
        w.rx += st.q;
        if constexpr (St::nx_next > 0) {
          detail::pat_add_tmul(w.b_pat, st.B, w.pi, w.ru);
          detail::pat_add_tmul(w.a_pat, st.A, w.pi, w.rx);
        }
        if (with_ineq) {
          Vec<nh> v;
          detail::constraint_values(st, w, w.u, w.x, v);
          w.residuals(v);
          const Vec<nh> y = w.lam.template tail<nh>() - w.lam.template head<nh>();
          detail::add_jt(st, w, y, w.ru, w.rx);
          if constexpr (nh > 0) {
            // rd is 0 on masked sides; the mask keeps their lam t out of the sums.
            ineq = std::max(ineq, w.rd.cwiseAbs().maxCoeff());
            const Vec<2 * nh> c = w.lam.cwiseProduct(w.t).cwiseProduct(w.mask);
            comp = std::max(comp, c.maxCoeff());
            sum_comp += c.sum();
          }
        } else {
          w.rd.setZero();
        }
        for (int j = 0; j < St::nu; ++j) {
          if (w.fixed[j] != 0.0) w.ru[j] = 0.0;
          stat = std::max(stat, std::abs(w.ru[j]));
        }
        (void)k;
      },
      qp.stages, work);
  for_each_step(
      [&](int, auto cur, auto nxt) {
        const auto& [st, w] = cur;
        auto& [stn, wn] = nxt;
        (void)stn;
        w.rb = st.b - wn.x;
        detail::pat_add_mul(w.a_pat, st.A, w.x, w.rb);
        detail::pat_add_mul(w.b_pat, st.B, w.u, w.rb);
        wn.rx -= w.pi;
        eq = std::max(eq, w.rb.template lpNorm<Eigen::Infinity>());
        stat = std::max(stat, wn.rx.template lpNorm<Eigen::Infinity>());
      },
      qp.stages, work);
  res.stat = stat;
  res.eq = eq;
  res.ineq = ineq;
  res.comp = comp;
  return num_sides > 0 ? sum_comp / num_sides : 0.0;
}

/// The iterate as a solution of the original problem, the multipliers of eliminated bounds recovered from
/// stationarity.
template <class Problem, class Work, class Solution>
void write_solution(const Problem& qp, Work& work, Solution& sol) noexcept {
  for_each_stage(
      [&](int k, const auto& st, auto& w, auto& s) {
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nbu = St::nbu, nbx = St::nbx, ng = St::ng, nh = nbu + nbx + ng;
        s.u = w.u;
        s.x = w.x;
        if (k == 0) set_x0_sol(qp, s);
        s.pi = w.pi;
        const Vec<2 * nh> lam = w.lam.cwiseProduct(w.mask);
        w.unstack(lam, s.lam_lbu, s.lam_ubu, s.lam_lbx, s.lam_ubx, s.lam_lg, s.lam_ug);
        if (w.fixed.sum() == 0.0) return;
        // Multipliers of eliminated bounds: the stationarity residual of a fixed input goes to its box.
        Vec<St::nu> gu = st.r;
        detail::gemm_add(gu, st.R, s.u);
        detail::gemm_add(gu, st.S, s.x);
        detail::gemm_add(gu, st.D.transpose(), s.lam_ug - s.lam_lg);
        detail::gemm_add(gu, st.B.transpose(), s.pi);
        for (int i = 0; i < nbu; ++i) gu[st.idxbu[i]] += s.lam_ubu[i] - s.lam_lbu[i];
        for (int i = 0; i < nbu; ++i) {
          const int j = st.idxbu[i];
          if (w.fixed[j] == 0.0 || w.mask[i] != 0.0 || w.mask[nh + i] != 0.0) continue;
          if (gu[j] > 0.0) {
            s.lam_lbu[i] += gu[j];
          } else {
            s.lam_ubu[i] -= gu[j];
          }
          gu[j] = 0.0;
        }
      },
      qp.stages, work, sol.stages);
}



}  // namespace legqp::detail::riccati_ipm
