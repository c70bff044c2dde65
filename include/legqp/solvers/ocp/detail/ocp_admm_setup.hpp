#pragma once
/// \file ocp_admm_setup.hpp
/// \brief OcpAdmm's setup: detection of changed matrices, the convexity test, OSQP's modified Ruiz equilibration
/// with cost scaling, and the scaled problem it yields (matrices, then the vectors and row classes of each solve).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <tuple>
#include <type_traits>

#include "legqp/core/storage.hpp"
#include "legqp/kernels/cholesky.hpp"
#include "legqp/qp/equilibration.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/admm/admm_common.hpp"
#include "legqp/solvers/admm_settings.hpp"
#include "legqp/solvers/ocp/detail/ocp_admm_stage.hpp"

namespace legqp::detail::ocp_admm {

/// Largest |f rs_i cs_j m(i, j)| of each column folded into col_out: the norms of a diagonally scaled block
/// without forming it (a condensed block can be over the fixed-size limit).
template <class M, class VR, class VC, class OC>
inline void fold_scaled_cols(const M& m, double f, const VR& rs, const VC& cs, OC& col_out) noexcept {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) col_out[j] = std::max(col_out[j], std::abs(f * rs[i] * cs[j] * m(i, j)));
}
/// As fold_scaled_cols, and the largest of each row folded into row_out.
template <class M, class VR, class VC, class OC, class OR>
inline void fold_scaled_both(const M& m, double f, const VR& rs, const VC& cs, OC& col_out, OR& row_out) noexcept {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double v = std::abs(f * rs[i] * cs[j] * m(i, j));
      col_out[j] = std::max(col_out[j], v);
      row_out[i] = std::max(row_out[i], v);
    }
}
/// dst = f diag(rs) src diag(cs), coefficient by coefficient (no temporary on heap blocks).
template <class D, class M, class VR, class VC>
inline void scale_block(D& dst, double f, const VR& rs, const M& src, const VC& cs) noexcept {
  for (Eigen::Index j = 0; j < src.cols(); ++j)
    for (Eigen::Index i = 0; i < src.rows(); ++i) dst(i, j) = f * rs[i] * cs[j] * src(i, j);
}

/// True when a matrix or box index of qp differs from the cached ones of the last setup.
template <class Problem, class Work>
bool matrices_changed(const Problem& qp, const Work& work) noexcept {
  bool changed = false;
  for_each_stage(
      [&](int, const auto& st, const auto& w) {
        changed = changed || st.A != w.A0 || st.B != w.B0 || st.Q != w.Q0 || st.S != w.S0 || st.R != w.R0 ||
                  st.C != w.C0 || st.D != w.D0 || st.idxbu != w.idxbu || st.idxbx != w.idxbx;
      },
      qp.stages, work);
  return changed;
}

/// Caches qp's matrices and box indices (the setup scales from these).
template <class Problem, class Work>
void copy_matrices(const Problem& qp, Work& work) noexcept {
  for_each_stage(
      [&](int, const auto& st, auto& w) {
        w.A0 = st.A;
        w.B0 = st.B;
        w.Q0 = st.Q;
        w.S0 = st.S;
        w.R0 = st.R;
        w.C0 = st.C;
        w.D0 = st.D;
        w.idxbu = st.idxbu;
        w.idxbx = st.idxbx;
      },
      qp.stages, work);
}

/// Each stage's Hessian [R S; S' Q] must be positive semidefinite (on u alone where x_0 is data).
template <class Work>
bool convex(Work& work) noexcept {
  bool ok = true;
  for_each_stage(
      [&](int k, auto& w) {
        using W = std::remove_cvref_t<decltype(w)>;
        constexpr int nx = W::nx, nu = W::nu, n = nx + nu;
        if constexpr (n > 0 && W::nh_big == 0) {
          Mat<n, n> H;
          H.template topLeftCorner<nu, nu>() = w.R0;
          H.template topRightCorner<nu, nx>() = w.S0;
          H.template bottomLeftCorner<nx, nu>() = w.S0.transpose();
          H.template bottomRightCorner<nx, nx>() = w.Q0;
          if (k == 0) {  // x_0 is data: only R_0 matters
            H.template topRightCorner<nu, nx>().setZero();
            H.template bottomLeftCorner<nx, nu>().setZero();
            H.template bottomRightCorner<nx, nx>().setZero();
          }
          const double tol = 1e-9 * (1.0 + H.cwiseAbs().maxCoeff());
          Eigen::LDLT<Mat<n, n>> ldlt(n);
          ok = ok && detail::semidefinite_ldlt(ldlt, H, n, tol);
        } else if constexpr (n > 0) {
          // Heap block: an LDLT there would allocate, so test H + tol I > 0 by an in-place Cholesky instead
          // (the same criterion up to the tolerance: no eigenvalue below -tol).
          auto& H = w.H;
          H.topLeftCorner(nu, nu) = w.R0;
          H.topRightCorner(nu, nx) = w.S0;
          H.bottomLeftCorner(nx, nu) = w.S0.transpose();
          H.bottomRightCorner(nx, nx) = w.Q0;
          if (k == 0) {
            H.topRightCorner(nu, nx).setZero();
            H.bottomLeftCorner(nx, nu).setZero();
            H.bottomRightCorner(nx, nx).setZero();
          }
          double hmax = 0.0;
          for (Eigen::Index j = 0; j < n; ++j)
            for (Eigen::Index i = 0; i < n; ++i) hmax = std::max(hmax, std::abs(H(i, j)));
          const double tol = 1e-9 * (1.0 + hmax);
          H.diagonal().array() += tol;
          ok = ok && detail::cholesky_lower_cols(H, n, 0.0, 0.0) == detail::CholResult::kOk;
        }
      },
      work);
  return ok;
}

/// OSQP's modified Ruiz equilibration of [[P, A'], [A, 0]] with A = [ADMM rows; dynamics rows], plus cost scaling:
/// `passes` passes over the cached matrices set each stage's scaling and the cost factor c.
template <class Problem, class Work>
void ruiz(const Problem& qp, Work& work, int passes, double& c) noexcept {
  c = 1.0;
  for_each_stage(
      [](int, auto& w) {
        w.dx.setOnes();
        w.du.setOnes();
        w.e.setOnes();
        w.edyn.setOnes();
      },
      work);
  for (int it = 0; it < passes; ++it) {
    // Column norms of the scaled [P; A] and row norms of the scaled A.
    for_each_stage(
        [&](int k, auto& w) {
          using W = std::remove_cvref_t<decltype(w)>;
          constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
          w.ncu.setZero();
          w.ncx.setZero();
          w.nrow.setZero();
          w.ndyn.setZero();
          const bool free_x = k > 0;
          fold_scaled_cols(w.R0, c, w.du, w.du, w.ncu);
          if (free_x) {
            fold_scaled_cols(w.Q0, c, w.dx, w.dx, w.ncx);
            fold_scaled_both(w.S0, c, w.du, w.dx, w.ncx, w.ncu);
          }
          for (int i = 0; i < nbu; ++i) {
            const double v = w.e[i] * w.du[w.idxbu[i]];
            w.ncu[w.idxbu[i]] = std::max(w.ncu[w.idxbu[i]], v);
            w.nrow[i] = v;
          }
          for (int i = 0; i < nbx; ++i) {
            const double v = w.e[nbu + i] * w.dx[w.idxbx[i]];
            w.ncx[w.idxbx[i]] = std::max(w.ncx[w.idxbx[i]], v);
            w.nrow[nbu + i] = v;
          }
          if constexpr (ng > 0) {
            const Vec<ng> eg = w.e.template tail<ng>();
            Vec<ng> rn = Vec<ng>::Zero();
            fold_scaled_both(w.D0, 1.0, eg, w.du, w.ncu, rn);
            if (free_x) fold_scaled_both(w.C0, 1.0, eg, w.dx, w.ncx, rn);
            w.nrow.template tail<ng>() = rn;
          }
          fold_scaled_both(w.B0, 1.0, w.edyn, w.du, w.ncu, w.ndyn);
          if (free_x) fold_scaled_both(w.A0, 1.0, w.edyn, w.dx, w.ncx, w.ndyn);
        },
        work);
    // The -I of row k on x_{k+1}.
    for_each_step(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          auto& wn = std::get<0>(nxt);
          for (int i = 0; i < w.edyn.size(); ++i) {
            const double v = w.edyn[i] * wn.dx[i];
            w.ndyn[i] = std::max(w.ndyn[i], v);
            wn.ncx[i] = std::max(wn.ncx[i], v);
          }
        },
        work);
    for_each_stage(
        [&](int k, auto& w) {
          for (int i = 0; i < w.du.size(); ++i) w.du[i] /= std::sqrt(ruiz_limit(w.ncu[i]));
          if (k > 0)
            for (int i = 0; i < w.dx.size(); ++i) w.dx[i] /= std::sqrt(ruiz_limit(w.ncx[i]));
          for (int i = 0; i < w.e.size(); ++i) w.e[i] /= std::sqrt(ruiz_limit(w.nrow[i]));
          for (int i = 0; i < w.edyn.size(); ++i) w.edyn[i] /= std::sqrt(ruiz_limit(w.ndyn[i]));
        },
        work);
    // Cost scaling: mean column norm of the scaled P against the scaled gradient.
    double sum = 0.0, qn = 0.0;
    int count = 0;
    for_each_stage(
        [&](int k, auto& w, const auto& st) {
          using W = std::remove_cvref_t<decltype(w)>;
          w.ncu.setZero();
          w.ncx.setZero();
          fold_scaled_cols(w.R0, c, w.du, w.du, w.ncu);
          qn = std::max(qn, inf_norm((c * w.du.cwiseProduct(st.r)).eval()));
          if (k > 0) {
            fold_scaled_cols(w.Q0, c, w.dx, w.dx, w.ncx);
            fold_scaled_both(w.S0, c, w.du, w.dx, w.ncx, w.ncu);
            sum += w.ncx.sum();
            count += W::nx;
            qn = std::max(qn, inf_norm((c * w.dx.cwiseProduct(st.q)).eval()));
          }
          sum += w.ncu.sum();
          count += W::nu;
        },
        work, qp.stages);
    const double mean = count > 0 ? sum / count : 1.0;
    const double measure = ruiz_limit(std::max(mean, ruiz_limit(qn)));
    c /= measure;
  }
}

/// The scaled matrices of every stage from the cached ones, the scaling and the cost factor c.
template <class Work>
void scale_matrices(Work& work, double c) noexcept {
  for_each_stage(
      [&](int, auto& w) {
        using W = std::remove_cvref_t<decltype(w)>;
        constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
        scale_block(w.R, c, w.du, w.R0, w.du);
        scale_block(w.S, c, w.du, w.S0, w.dx);
        scale_block(w.Q, c, w.dx, w.Q0, w.dx);
        if constexpr (ng > 0) {
          const Vec<ng> eg = w.e.template tail<ng>();
          scale_block(w.C, 1.0, eg, w.C0, w.dx);
          scale_block(w.D, 1.0, eg, w.D0, w.du);
        }
        for (int i = 0; i < nbu; ++i) w.abu[i] = w.e[i] * w.du[w.idxbu[i]];
        for (int i = 0; i < nbx; ++i) w.abx[i] = w.e[nbu + i] * w.dx[w.idxbx[i]];
      },
      work);
  // Dynamics in the scaled variables: x_hat_{k+1} = (A x_k + B u_k + b) ./ dx_{k+1}.
  for_each_step(
      [&](int, auto cur, auto nxt) {
        auto& w = std::get<0>(cur);
        auto& wn = std::get<0>(nxt);
        const auto inv = wn.dx.cwiseInverse().eval();
        scale_block(w.A, 1.0, inv, w.A0, w.dx);
        scale_block(w.B, 1.0, inv, w.B0, w.du);
      },
      work);
}

/// Scales gradients, offsets and bounds; classifies rows. True when a row changed class.
template <class Problem, class Work>
bool scale_vectors(const Problem& qp, Work& work, double c) noexcept {
  bool changed = false;
  for_each_stage(
      [&](int, auto& w, const auto& st) {
        using W = std::remove_cvref_t<decltype(w)>;
        constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
        w.r = c * w.du.cwiseProduct(st.r);
        w.q = c * w.dx.cwiseProduct(st.q);
        for (int i = 0; i < nbu; ++i) {
          w.lo[i] = detail::admm::scaled_lower(st.lbu[i], w.e[i]);
          w.hi[i] = detail::admm::scaled_upper(st.ubu[i], w.e[i]);
        }
        for (int i = 0; i < nbx; ++i) {
          w.lo[nbu + i] = detail::admm::scaled_lower(st.lbx[i], w.e[nbu + i]);
          w.hi[nbu + i] = detail::admm::scaled_upper(st.ubx[i], w.e[nbu + i]);
        }
        for (int i = 0; i < ng; ++i) {
          w.lo[nbu + nbx + i] = detail::admm::scaled_lower(st.lg[i], w.e[nbu + nbx + i]);
          w.hi[nbu + nbx + i] = detail::admm::scaled_upper(st.ug[i], w.e[nbu + nbx + i]);
        }
        for (int i = 0; i < W::m; ++i) {
          const detail::admm::RowKind kd = detail::admm::classify_row(w.lo[i], w.hi[i]);
          changed = changed || kd != w.kind[i];
          w.kind[i] = kd;
        }
      },
      work, qp.stages);
  for_each_step(
      [&](int, auto cur, auto nxt) {
        auto& w = std::get<0>(cur);
        const auto& st = std::get<1>(cur);
        auto& wn = std::get<0>(nxt);
        w.b = st.b.cwiseQuotient(wn.dx);
        w.bt = w.b;
      },
      work, qp.stages);
  return changed;
}

/// Each row's rho from its class and the current rho (OSQP's rho_eq on equality rows).
template <class Work>
void set_rho_vector(Work& work, double rho, const AdmmSettings& s) noexcept {
  for_each_stage(
      [&](int, auto& w) {
        for (int i = 0; i < w.rho.size(); ++i) w.rho[i] = detail::admm::row_rho(w.kind[i], rho, s);
      },
      work);
}

}  // namespace legqp::detail::ocp_admm
