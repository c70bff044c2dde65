#pragma once
/// \file kkt.hpp
/// \brief The one KKT residual every test and benchmark uses to judge a solution (infinity norms).
///
/// For a constraint side with finite bound, slack s >= 0 is the distance of the constraint value to it
/// and lam its multiplier. Reported:
/// - `stat`: stationarity of the Lagrangian in every decision variable;
/// - `eq`:   dynamics / equality residual;
/// - `ineq`: largest bound violation;
/// - `comp`: largest |lam * s|, largest negative multiplier, largest multiplier on an absent side.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/core/status.hpp"
#include "legqp/qp/ocp_qp.hpp"

namespace legqp {

/// \brief Infinity-norm KKT residuals of a primal-dual point.
struct KktResidual {
  double stat = 0.0;
  double eq = 0.0;
  double ineq = 0.0;
  double comp = 0.0;
  /// Largest of the four.
  [[nodiscard]] double max() const noexcept { return std::max(std::max(stat, eq), std::max(ineq, comp)); }
};

/// \brief The tolerance of each KKT residual that the status contract holds a solve to (absolute, inf-norms).
///
/// Each solver states its own from its settings (`kkt_tolerance()`); docs/status.md lists the mapping.
struct KktTolerance {
  double stat = 1e-6;
  double eq = 1e-6;
  double ineq = 1e-6;
  double comp = 1e-6;
  /// The same tolerance for all four residuals.
  [[nodiscard]] static constexpr KktTolerance uniform(double t) noexcept { return {t, t, t, t}; }
  /// Every residual within its tolerance (false for NaN).
  [[nodiscard]] constexpr bool admits(const KktResidual& r) const noexcept {
    return r.stat <= stat && r.eq <= eq && r.ineq <= ineq && r.comp <= comp;
  }
};

/// A point whose method says solved but whose KKT residual is more than this many times a tolerance is no
/// inaccurate solution (a row violated by 1e299 after rounding fooled an exit test): a numerical failure.
inline constexpr double kInaccurateLimit = 1e6;

/// \brief The status contract in one place: writes `r` into `info.res_*` and keeps `kSolved` only when `tol` admits
/// `r`; otherwise `kSolvedInaccurate`, or `kNumericalFailure` for a non-finite residual or one beyond
/// `kInaccurateLimit` times its tolerance. Other statuses pass through.
inline void apply_contract(SolveInfo& info, const KktResidual& r, const KktTolerance& tol) noexcept {
  info.res_stat = r.stat;
  info.res_eq = r.eq;
  info.res_ineq = r.ineq;
  info.res_comp = r.comp;
  if (info.status != Status::kSolved && info.status != Status::kSolvedInaccurate) return;
  const KktTolerance far{kInaccurateLimit * tol.stat, kInaccurateLimit * tol.eq, kInaccurateLimit * tol.ineq,
                         kInaccurateLimit * tol.comp};
  if (!std::isfinite(r.stat) || !std::isfinite(r.eq) || !std::isfinite(r.ineq) || !std::isfinite(r.comp) ||
      !far.admits(r)) {
    info.status = Status::kNumericalFailure;  // no near-solution: the method's own test was fooled by rounding
  } else {
    info.status = tol.admits(r) ? Status::kSolved : Status::kSolvedInaccurate;
  }
}

namespace detail {
// Accumulates violation, complementarity and dual-sign terms for l <= v <= u with multipliers lam_l, lam_u.
template <class V, class L, class U, class ML, class MU>
inline void accumulate_bounds(const V& v, const L& l, const U& u, const ML& lam_l, const MU& lam_u,
                              KktResidual& res) noexcept {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double vi = v[i];
    if (finite_lower(l[i])) {
      const double s = vi - l[i];
      res.ineq = std::max(res.ineq, -s);
      res.comp = std::max(res.comp, std::abs(lam_l[i] * s));
    } else {
      res.comp = std::max(res.comp, std::abs(lam_l[i]));
    }
    if (finite_upper(u[i])) {
      const double s = u[i] - vi;
      res.ineq = std::max(res.ineq, -s);
      res.comp = std::max(res.comp, std::abs(lam_u[i] * s));
    } else {
      res.comp = std::max(res.comp, std::abs(lam_u[i]));
    }
    res.comp = std::max(res.comp, std::max(-lam_l[i], -lam_u[i]));
    if (std::isnan(vi) || std::isnan(lam_l[i]) || std::isnan(lam_u[i])) res.ineq = res.comp = kInf;
  }
}

inline double nan_to_inf(double v) noexcept { return std::isnan(v) ? kInf : v; }
}  // namespace detail

/// KKT residual of `sol` in the OCP QP `qp` (sign convention of `OcpStageSolution`). NaN anywhere gives Inf.
template <class Layout>
KktResidual kkt_residual(const OcpQp<Layout>& qp, const OcpSolution<Layout>& sol) noexcept {
  KktResidual res;
  // Stationarity and inequalities per stage; the -pi_{k-1} term is added by the step loop below.
  for_each_stage(
      [&](int, const auto& st, const auto& s) {
        using St = std::remove_cv_t<std::remove_reference_t<decltype(st)>>;
        constexpr int nu = St::nu;
        // Accumulated in place: a product of a heap block (over the fixed-size limit) inside a larger expression
        // would take a heap temporary, and kkt_residual runs inside solvers' solve().
        Vec<nu> gu = st.r;
        detail::gemm_add(gu, st.R, s.u);
        detail::gemm_add(gu, st.S, s.x);
        detail::gemm_add(gu, st.B.transpose(), s.pi);
        // One product with D' (and C' below) of the multipliers' difference, not one per side.
        const Vec<St::ng> dlam_g = s.lam_ug - s.lam_lg;
        detail::gemm_add(gu, st.D.transpose(), dlam_g);
        for (int i = 0; i < St::nbu; ++i) gu[st.idxbu[i]] += s.lam_ubu[i] - s.lam_lbu[i];
        res.stat = std::max(res.stat, detail::nan_to_inf(gu.template lpNorm<Eigen::Infinity>()));
        Vec<St::nbu> ub;
        for (int i = 0; i < St::nbu; ++i) ub[i] = s.u[st.idxbu[i]];
        detail::accumulate_bounds(ub, st.lbu, st.ubu, s.lam_lbu, s.lam_ubu, res);
        Vec<St::nbx> xb;
        for (int i = 0; i < St::nbx; ++i) xb[i] = s.x[st.idxbx[i]];
        detail::accumulate_bounds(xb, st.lbx, st.ubx, s.lam_lbx, s.lam_ubx, res);
        Vec<St::ng> g;
        detail::gemm_set(g, st.C, s.x);
        detail::gemm_add(g, st.D, s.u);
        detail::accumulate_bounds(g, st.lg, st.ug, s.lam_lg, s.lam_ug, res);
      },
      qp.stages, sol.stages);
  // State stationarity (k >= 1) and dynamics residuals couple consecutive stages.
  for_each_step(
      [&](int, auto cur, auto nxt) {
        const auto& [s, st] = cur;
        const auto& [sn, stn] = nxt;
        using Sn = std::remove_cv_t<std::remove_reference_t<decltype(stn)>>;
        Vec<Sn::nx> dyn = sn.x - st.b;
        detail::gemm_sub(dyn, st.A, s.x);
        detail::gemm_sub(dyn, st.B, s.u);
        res.eq = std::max(res.eq, detail::nan_to_inf(dyn.template lpNorm<Eigen::Infinity>()));
        Vec<Sn::nx> gx = stn.q - s.pi;
        detail::gemm_add(gx, stn.Q, sn.x);
        detail::gemm_add(gx, stn.S.transpose(), sn.u);
        detail::gemm_add(gx, stn.A.transpose(), sn.pi);
        const Vec<Sn::ng> dlam_g = sn.lam_ug - sn.lam_lg;
        detail::gemm_add(gx, stn.C.transpose(), dlam_g);
        for (int i = 0; i < Sn::nbx; ++i) gx[stn.idxbx[i]] += sn.lam_ubx[i] - sn.lam_lbx[i];
        res.stat = std::max(res.stat, detail::nan_to_inf(gx.template lpNorm<Eigen::Infinity>()));
      },
      sol.stages, qp.stages);
  return res;
}

}  // namespace legqp
