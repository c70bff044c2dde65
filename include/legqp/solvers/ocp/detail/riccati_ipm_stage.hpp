#pragma once
/// \file riccati_ipm_stage.hpp
/// \brief RiccatiIpm's stage workspace and the stage-level pieces of its Newton system: the constraint rows of a
/// stage (values, transposed products; their bounds are the stage's sides, kernels/constraint_sides.hpp), the
/// barrier terms that enter the Riccati recursion's stage blocks, the reduced gradient, and the recovery of the
/// sides' step after the recursion's solve.

#include <Eigen/Core>
#include <array>
#include <type_traits>

#include "legqp/core/storage.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/kernels/riccati.hpp"
#include "legqp/solvers/ipm/ipm_core.hpp"

namespace legqp::detail {

/// Workspace of one stage of the Riccati IPM: the recursion's part (RiccatiStage: free inputs, factor, step) and
/// the IPM's: the iterate, and the stage's constraint sides with their slacks, multipliers, residuals and step
/// (IpmSides over the nh = nbu + nbx + ng rows [input boxes; state boxes; general rows], sides ordered
/// [lower (nh); upper (nh)]).
template <class Shape>
struct RiccatiIpmStage : RiccatiStage<Shape>, IpmSides<Shape::nbu, Shape::nbx, Shape::ng> {
  static constexpr int nx = Shape::nx, nu = Shape::nu, nbu = Shape::nbu, nbx = Shape::nbx, ng = Shape::ng,
                       nxn = Shape::nx_next;
  static constexpr int nh = nbu + nbx + ng, nc = 2 * nh;
  // iterate (t and lam are the sides')
  Vec<nu> u = Vec<nu>::Zero();
  Vec<nx> x = Vec<nx>::Zero();
  Vec<nxn> pi = Vec<nxn>::Zero();
  // structure: which inputs are fixed (eliminated); which sides are constraints is the sides' mask
  Vec<nu> fixed = Vec<nu>::Zero();
  Vec<nu> ufix = Vec<nu>::Zero();
  bool has_C = false;
  bool has_S = true;   // S has a nonzero (the SRBD's has none): found whenever the Hessian may have changed
  std::array<int, ng * nu> d_cols{};  // nonzero columns of each row of D (rows touch few inputs)
  std::array<int, ng> d_count{};
  // residuals: stationarity in u and x (the dynamics' is the kernel's rb; the sides' rd and rm are the sides')
  Vec<nu> ru = Vec<nu>::Zero();
  Vec<nx> rx = Vec<nx>::Zero();
  Vec<nh> gam_h = Vec<nh>::Zero();  // lam/t summed over both sides of each row
  Vec<nc> inv_t = Vec<nc>::Zero();  // mask / t, set with the barrier terms: t is fixed within an iteration

  // The Hessian blocks and fixed inputs of the last probed problem: a warm start that brings the same ones
  // skips the convexity probe (RiccatiIpm::solve).
  Mat<nx, nx> Q_seen = Mat<nx, nx>::Zero();
  BigMat<nu, nu> R_seen;
  BigMat<nu, nx> S_seen;
  Vec<nu> fixed_seen = Vec<nu>::Zero();

  RiccatiIpmStage() {
    allocate(R_seen, nu, nu);
    allocate(S_seen, nu, nx);
  }
};

/// v = [u(idxbu); x(idxbx); C x + D u].
template <class St, class Wk, class VU, class VX, class Out>
inline void constraint_values(const St& st, const Wk& wk, const VU& u, const VX& x, Out& v) noexcept {
  constexpr int nbu = St::nbu, nbx = St::nbx, ng = St::ng;
  for (int i = 0; i < nbu; ++i) v[i] = u[st.idxbu[i]];
  for (int i = 0; i < nbx; ++i) v[nbu + i] = x[st.idxbx[i]];
  if constexpr (ng > 0) {
    detail::gemm_set(v.template segment<ng>(nbu + nbx), st.D, u);
    if (wk.has_C) detail::gemm_add(v.template segment<ng>(nbu + nbx), st.C, x);
  }
}

/// gu += J_u' y, gx += J_x' y for a row-space vector y (nh).
template <class St, class Wk, class Y, class GU, class GX>
inline void add_jt(const St& st, const Wk& wk, const Y& y, GU& gu, GX& gx) noexcept {
  constexpr int nbu = St::nbu, nbx = St::nbx, ng = St::ng;
  for (int i = 0; i < nbu; ++i) gu[st.idxbu[i]] += y[i];
  for (int i = 0; i < nbx; ++i) gx[st.idxbx[i]] += y[nbu + i];
  if constexpr (ng > 0) {
    detail::gemm_add(gu, st.D.transpose(), y.template segment<ng>(nbu + nbx));
    if (wk.has_C) detail::gemm_add(gx, st.C.transpose(), y.template segment<ng>(nbu + nbx));
  }
}

/// \brief A stage's blocks of the Newton system with the barrier terms (the Riccati recursion's stage-block
/// callback): Rt = R + reg + J_u'GJ_u, St = S + D'G C, Qt = Q + reg + J_x'GJ_x with G = diag(lam / t) over both
/// sides of each row; without `barrier` (the convexity probe) only the regularisation. Sets w.inv_t = mask / t
/// for the iteration's Newton solves (a masked side has t = 1 and mask 0, so every term it enters vanishes).
/// Returns whether St was written: S + D'G C is identically zero where S = 0 and C = 0 (the SRBD's stages).
template <class St, class Wk, class MR, class MS, class MQ>
inline bool ipm_barrier_blocks(const St& st, Wk& w, double reg, bool barrier, MR& Rt, MS& Stt, MQ& Qt) noexcept {
  constexpr int nbu = St::nbu, nbx = St::nbx, ng = St::ng, nh = nbu + nbx + ng;
  Rt = st.R;
  Rt.diagonal().array() += reg;
  const bool st_written = w.has_S || w.has_C;
  if (st_written) Stt = st.S;
  Qt = st.Q;
  Qt.diagonal().array() += reg;
  if (!barrier) {
    w.gam_h.setZero();
    return st_written;
  }
  // One division per side and iteration: the Newton solves of the iteration multiply by it.
  w.inv_t = w.mask.cwiseQuotient(w.t);
  w.gam_h = w.lam.template head<nh>().cwiseProduct(w.inv_t.template head<nh>()) +
            w.lam.template tail<nh>().cwiseProduct(w.inv_t.template tail<nh>());
  for (int i = 0; i < nbu; ++i) Rt(st.idxbu[i], st.idxbu[i]) += w.gam_h[i];
  for (int i = 0; i < nbx; ++i) Qt(st.idxbx[i], st.idxbx[i]) += w.gam_h[nbu + i];
  if constexpr (ng > 0) {
    // D' G D as rank-one terms over the nonzero (free) columns of each row.
    for (int g = 0; g < ng; ++g) {
      const double gam = w.gam_h[nbu + nbx + g];
      if (gam == 0.0) continue;
      const int cnt = w.d_count[g];
      for (int a = 0; a < cnt; ++a) {
        const int ja = w.d_cols[g * St::nu + a];
        const double da = gam * st.D(g, ja);
        for (int b = 0; b < cnt; ++b) {
          const int jb = w.d_cols[g * St::nu + b];
          Rt(ja, jb) += da * st.D(g, jb);
        }
        if constexpr (St::nx > 0) {
          if (w.has_C) Stt.row(ja) += da * st.C.row(g);
        }
      }
      if constexpr (St::nx > 0) {
        if (w.has_C) Qt.noalias() += (gam * st.C.row(g).transpose()).lazyProduct(st.C.row(g));
      }
    }
  }
  return st_written;
}

/// A stage's reduced gradient (the recursion's gradient callback): the stationarity residual plus
/// J'(gam_l - gam_u) with gam = (rm + lam rd) / t; the residual alone without `barrier`.
template <class St, class Wk, class GU, class GX>
inline void ipm_reduced_gradient(const St& st, const Wk& w, bool barrier, GU& gu, GX& gx) noexcept {
  constexpr int nh = St::nbu + St::nbx + St::ng;
  gu = w.ru;
  gx = w.rx;
  if (!barrier) return;
  // rm, lam and rd are 0 on masked sides, and so is inv_t.
  const Vec<2 * nh> g = (w.rm + w.lam.cwiseProduct(w.rd)).cwiseProduct(w.inv_t);
  const Vec<nh> y = g.template head<nh>() - g.template tail<nh>();
  add_jt(st, w, y, gu, gx);
}

/// The sides' step from the recursion's (du, dx): dt = +-J d + rd, dlam = -(rm + lam dt) / t; masked sides get
/// dt = dlam = 0 (mask and inv_t are 0 there).
template <class St, class Wk>
inline void ipm_side_step(const St& st, Wk& w) noexcept {
  constexpr int nh = St::nbu + St::nbx + St::ng;
  Vec<nh> dv;
  constraint_values(st, w, w.du, w.dx, dv);
  w.dt.template head<nh>() = (dv + w.rd.template head<nh>()).cwiseProduct(w.mask.template head<nh>());
  w.dt.template tail<nh>() = (w.rd.template tail<nh>() - dv).cwiseProduct(w.mask.template tail<nh>());
  w.dlam = -(w.rm + w.lam.cwiseProduct(w.dt)).cwiseProduct(w.inv_t);
}

}  // namespace legqp::detail
