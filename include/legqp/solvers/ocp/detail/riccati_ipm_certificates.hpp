#pragma once
/// \file riccati_ipm_certificates.hpp
/// \brief RiccatiIpm's infeasibility and unboundedness certificates, read off a diverging iterate on the stage
/// structure (the shared Mehrotra loop's `ipm_infeasibility` hook), and the largest multiplier that the
/// after-the-fact test for contradictory constraints reads.

#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>

#include "legqp/core/status.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/ocp/detail/riccati_ipm_stage.hpp"

namespace legqp::detail::riccati_ipm {

/// Largest magnitude in m (0 when m is empty).
template <class M>
double max_abs(const M& m) noexcept {
  return m.size() > 0 ? m.cwiseAbs().maxCoeff() : 0.0;
}

/// The primal test of `certificate` (nd: the size of the multipliers; sj, sb: scales of the rows and bounds).
template <class Problem, class Work>
bool primal_certificate(const Problem& qp, Work& work, double nd, double sj, double sb) noexcept {
  double cut = 0.0;
  for_each_stage(
      [&](int, const auto& st, auto& w) {
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nh = St::nbu + St::nbx + St::ng;
        w.du.setZero();
        w.dx.setZero();
        if constexpr (St::nx_next > 0) {
          detail::pat_add_tmul(w.b_pat, st.B, w.pi, w.du);
          detail::pat_add_tmul(w.a_pat, st.A, w.pi, w.dx);
          cut += st.b.dot(w.pi);
        }
        Vec<nh> y;
        w.ray_multipliers(y, cut);
        detail::add_jt(st, w, y, w.du, w.dx);
      },
      qp.stages, work);
  for_each_step(
      [&](int, auto cur, auto nxt) {
        const auto& [st, w] = cur;
        auto& [stn, wn] = nxt;
        (void)st;
        (void)stn;
        wn.dx -= w.pi;
      },
      qp.stages, work);
  double wfree = 0.0;
  for_each_stage(
      [&](int k, auto& w) {
        using Wk = std::remove_cvref_t<decltype(w)>;
        for (int j = 0; j < Wk::nu; ++j) {
          if (w.fixed[j] != 0.0) cut += w.ufix[j] * w.du[j];
          else wfree = std::max(wfree, std::abs(w.du[j]));
        }
        if (k == 0 && (Problem::nx0 > 0)) {
          if constexpr (Wk::nx == Problem::nx0 && Wk::nx > 0) cut += qp.x0.dot(w.dx);
        } else {
          wfree = std::max(wfree, max_abs(w.dx));
        }
      },
      work);
  return primal_ray(wfree, cut, nd, sj, sb);
}

/// The dual test of `certificate` (nz: the size of the primal iterate; sj, sg: scales of the rows and gradient).
template <class Problem, class Work>
bool dual_certificate(const Problem& qp, Work& work, double nz, double sj, double sg) noexcept {
  constexpr double eps = kRayTol;
  double gd = 0.0, hd = 0.0, eq = 0.0, hscale = 1.0;
  bool in_cone = true;
  // The direction: free inputs and the states that are variables, scaled to unit norm.
  for_each_stage(
      [&](int k, auto& w) {
        using Wk = std::remove_cvref_t<decltype(w)>;
        for (int j = 0; j < Wk::nu; ++j) w.du[j] = w.fixed[j] != 0.0 ? 0.0 : w.u[j] / nz;
        if (k == 0 && (Problem::nx0 > 0)) w.dx.setZero();
        else w.dx = w.x / nz;
      },
      work);
  for_each_stage(
      [&](int, const auto& st, auto& w) {
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nh = St::nbu + St::nbx + St::ng;
        gd += st.r.dot(w.du) + st.q.dot(w.dx);
        hscale = std::max({hscale, 1.0 + max_abs(st.R), 1.0 + max_abs(st.Q), 1.0 + max_abs(st.S)});
        Vec<St::nu> hu;
        Vec<St::nx> hx;
        detail::gemm_set(hu, st.R, w.du);
        detail::gemm_add(hu, st.S, w.dx);
        detail::gemm_set(hx, st.Q, w.dx);
        detail::gemm_add(hx, st.S.transpose(), w.du);
        for (int j = 0; j < St::nu; ++j)
          if (w.fixed[j] == 0.0) hd = std::max(hd, std::abs(hu[j]));
        hd = std::max(hd, max_abs(hx));
        Vec<nh> v;
        detail::constraint_values(st, w, w.du, w.dx, v);
        if (!w.in_recession_cone(v, eps * sj)) in_cone = false;
      },
      qp.stages, work);
  if (!in_cone || !(gd < -eps * sg)) return false;
  for_each_step(
      [&](int, auto cur, auto nxt) {
        const auto& [st, w] = cur;
        auto& [stn, wn] = nxt;
        (void)stn;
        w.dpi = -wn.dx;
        detail::pat_add_mul(w.a_pat, st.A, w.dx, w.dpi);
        detail::pat_add_mul(w.b_pat, st.B, w.du, w.dpi);
        eq = std::max(eq, max_abs(w.dpi));
      },
      qp.stages, work);
  return hd <= eps * hscale && eq <= eps * sj;
}

/// The largest multiplier of a side that is a constraint (the divergence test's, `diverging_multipliers`).
template <class Work>
double largest_multiplier(const Work& work) noexcept {
  double lam_max = 0.0;
  // A stage without constraint rows (the terminal one of an MPC) has no multiplier: maxCoeff() of an empty
  // vector is undefined (an assertion in a build with them).
  for_each_stage(
      [&](int, const auto& w) {
        if (w.lam.size() > 0) lam_max = std::max(lam_max, w.lam.cwiseProduct(w.mask).maxCoeff());
      },
      work);
  return lam_max;
}

/// \brief The certificate test of the loop's hook: kPrimalInfeasible or kDualInfeasible once the iterate is
/// one, nothing otherwise. Read off a diverging iterate, as DenseIpm does on its dense rows, here on the stage structure (tolerances
/// relative to the size of the data; the primal cut far tighter than its margin, so that a feasible problem
/// cannot pass it). With w = the multiplier part of stationarity (B'pi_k + J_u'(lam_u - lam_l) in u,
/// A'pi_k - pi_{k-1} + J_x'(lam_u - lam_l) in x):
///  primal: w ~ 0 on the free variables and b'pi + lo'lam_l - up'lam_u + (x0, ufix)'w > 0: for every feasible
///          point that sum would be <= 0, so none exists;
///  dual:   a direction d = (u, x) / |(u, x)| of the free variables with H d ~ 0, the dynamics homogeneous in d,
///          J d inside the recession cone of the finite sides and r'u + q'x < 0 along it: the cost is unbounded.
/// The stage workspaces' step vectors (du, dx, dpi) serve as scratch: the next Newton solve overwrites them.
template <class Problem, class Work>
std::optional<Status> certificate(const Problem& qp, Work& work) noexcept {
  // The size of the iterate first: the data scales are read only when it diverges (every iteration calls this).
  double nd = 0.0, nz = 0.0;
  for_each_stage(
      [&](int k, auto& w) {
        using Wk = std::remove_cvref_t<decltype(w)>;
        if constexpr (Wk::nxn > 0) nd = std::max(nd, w.pi.template lpNorm<Eigen::Infinity>());
        nd = std::max(nd, w.largest_multiplier());
        for (int j = 0; j < Wk::nu; ++j)
          if (w.fixed[j] == 0.0) nz = std::max(nz, std::abs(w.u[j]));
        if (k > 0 || !(Problem::nx0 > 0)) nz = std::max(nz, max_abs(w.x));
      },
      work);
  // Both tests below need nd > 1e6 or nz > 1e6 sb with sb >= 1.
  if (!(nd > 1e6) && !(nz > 1e6)) return std::nullopt;
  double sj = 1.0, sb = 1.0, sg = 1.0;
  for_each_stage(
      [&](int, const auto& st, auto& w) {
        using St = std::remove_cvref_t<decltype(st)>;
        if constexpr (St::nx_next > 0) {
          sj = std::max(sj, 1.0 + std::max(max_abs(st.A), max_abs(st.B)));
          sb = std::max(sb, 1.0 + st.b.template lpNorm<Eigen::Infinity>());
        }
        if constexpr (St::ng > 0) sj = std::max(sj, 1.0 + std::max(max_abs(st.C), max_abs(st.D)));
        sb = std::max(sb, 1.0 + w.largest_bound());
        for (int j = 0; j < St::nu; ++j) sg = std::max(sg, 1.0 + std::abs(st.r[j]));
        for (int j = 0; j < St::nx; ++j) sg = std::max(sg, 1.0 + std::abs(st.q[j]));
      },
      qp.stages, work);
  if (nd > 1e6 && primal_certificate(qp, work, nd, sj, sb)) return Status::kPrimalInfeasible;
  if (nz > 1e6 * sb && dual_certificate(qp, work, nz, sj, sg)) return Status::kDualInfeasible;
  return std::nullopt;
}

}  // namespace legqp::detail::riccati_ipm
