#pragma once
/// \file riccati_ipm_structure.hpp
/// \brief RiccatiIpm's analysis of a problem's structure before iterating: which sides are constraints, which
/// inputs are fixed (and eliminated), which general rows the fixed data determine (checked, then dropped), the
/// nonzero patterns of A and B, the stages with S = 0; and the probe's cache, which lets a warm start with the
/// Hessian blocks of the last probed problem skip its convexity probe.

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/ocp/detail/riccati_ipm_stage.hpp"

namespace legqp::detail::riccati_ipm {

/// The value of general row g of stage k when the data fix it: D ufix, plus C x_0 at stage 0 when x_0 is given.
template <class Problem, class St, class Wk>
double fixed_row_value(const Problem& qp, const St& st, const Wk& w, int g, int k) noexcept {
  double val = 0.0;
  if constexpr (St::nu > 0) val = st.D.row(g).dot(w.ufix);
  if constexpr (St::nx == Problem::nx0 && St::nx > 0) {
    if (k == 0) val += st.C.row(g).dot(qp.x0);
  }
  (void)qp;
  (void)k;
  return val;
}
/// A value the data fix lies within [lo, up] up to a relative 1e-9.
inline bool fixed_value_admissible(double val, double lo, double up) noexcept {
  const double tol = 1e-9 * (1.0 + std::abs(val));
  return !((finite_lower(lo) && val < lo - tol) || (finite_upper(up) && val > up + tol));
}

/// Marks constraint sides, fixed inputs and rows fixed by them, and counts the sides that are constraints;
/// false when fixed data contradict a bound.
template <class Problem, class Work>
bool analyse(const Problem& qp, Work& work, int& num_sides) noexcept {
  bool feasible = true;
  num_sides = 0;
  for_each_stage(
      [&](int k, const auto& st, auto& w) {
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nu = St::nu, nbu = St::nbu, nbx = St::nbx, ng = St::ng, nh = nbu + nbx + ng;
        w.has_C = ng > 0 && St::nx > 0 && st.C.cwiseAbs().maxCoeff() > 0.0;
        if constexpr (St::nx_next > 0) {
          w.a_pat.find(st.A);
          w.b_pat.find(st.B);
        }
        w.fixed.setZero();
        w.ufix.setZero();
        for (int i = 0; i < nbu; ++i) {
          const double l = st.lbu[i], u = st.ubu[i];
          if (finite_lower(l) && finite_upper(u) && u - l <= 1e-12 * (1.0 + std::abs(l))) {
            const int j = st.idxbu[i];
            if (w.fixed[j] != 0.0) {
              // Fixed twice: the values must agree.
              if (std::abs(w.ufix[j] - 0.5 * (l + u)) > 1e-9 * (1.0 + std::abs(l))) feasible = false;
            } else {
              w.fixed[j] = 1.0;
              w.ufix[j] = 0.5 * (l + u);
            }
          }
        }
        // The free inputs, then the nonzero free columns of each row of D (column by column: contiguous reads,
        // the fixed columns skipped); a general row with none and no state term is fixed by the data.
        w.nfree = 0;
        for (int j = 0; j < nu; ++j)
          if (w.fixed[j] == 0.0) w.free_idx[w.nfree++] = j;
        for (int g = 0; g < ng; ++g) w.d_count[g] = 0;
        for (int a = 0; a < w.nfree; ++a) {
          const int j = w.free_idx[a];
          for (int g = 0; g < ng; ++g)
            if (st.D(g, j) != 0.0) w.d_cols[g * nu + w.d_count[g]++] = j;
        }
        // The sides' bounds, once per analysis: the iteration reads them from here.
        w.stack(w.d, st.lbu, st.ubu, st.lbx, st.ubx, st.lg, st.ug);
        for (int i = 0; i < nh; ++i) {
          const SideRow row = w.row(i);
          bool drop = false;
          double val = 0.0;
          if (row.kind == SideRowKind::kBox0) {
            const int j = st.idxbu[row.index];
            if (w.fixed[j] != 0.0) {
              drop = true;
              val = w.ufix[j];
            }
          } else if (row.kind == SideRowKind::kGeneral) {
            if constexpr (ng > 0) {
              const int g = row.index;
              drop = w.d_count[g] == 0 && (k == 0 || !w.has_C || st.C.row(g).cwiseAbs().maxCoeff() == 0.0);
              if (drop) val = fixed_row_value(qp, st, w, g, k);
            }
          }
          if (drop) {
            if (!fixed_value_admissible(val, w.lo(i), w.up(i))) feasible = false;
            w.unmask_row(i);
          } else {
            w.mask_finite(i);
          }
        }
        num_sides += w.count();
      },
      qp.stages, work);
  return feasible;
}

/// With the matrices and bounds as analysed before, only x_0 (data) can move the value of a dropped row: the
/// general rows of stage 0 that x_0 and fixed inputs determine (see analyse).
template <class Problem, class Work>
bool dropped_rows_feasible(const Problem& qp, const Work& work) noexcept {
  if constexpr ((Problem::nx0 > 0)) {
    using St = std::remove_cvref_t<decltype(qp.stages.template stage<0>())>;
    if constexpr (St::ng > 0 && St::nx == Problem::nx0) {
      const auto& st = qp.stages.template stage<0>();
      const auto& w = work.template stage<0>();
      for (int g = 0; g < St::ng; ++g) {
        const int i = St::nbu + St::nbx + g;
        if (!w.row_unmasked(i)) continue;
        if (!fixed_value_admissible(fixed_row_value(qp, st, w, g, 0), w.lo(i), w.up(i))) return false;
      }
    }
  }
  (void)qp;
  return true;
}

/// Which stages have S = 0, so that their residuals and barrier blocks skip the products with it.
template <class Problem, class Work>
void find_zero_cross_terms(const Problem& qp, Work& work) noexcept {
  for_each_stage(
      [&](int, const auto& st, auto& w) {
        using St = std::remove_cvref_t<decltype(st)>;
        if constexpr (St::nu > 0 && St::nx > 0) {
          w.has_S = st.S.cwiseAbs().maxCoeff() > 0.0;
        } else {
          w.has_S = false;
        }
      },
      qp.stages, work);
}

/// Whether every stage's fixed inputs are those remembered with the Hessian (its blocks declared unchanged).
template <class Work>
bool same_fixed(const Work& work) noexcept {
  bool same = true;
  for_each_stage([&](int, const auto& w) { same = same && same_values(w.fixed, w.fixed_seen); }, work);
  return same;
}
/// Whether every stage's Q, R, S and fixed inputs are bitwise those remembered.
template <class Problem, class Work>
bool same_hessian(const Problem& qp, const Work& work) noexcept {
  bool same = true;
  for_each_stage(
      [&](int, const auto& st, const auto& w) {
        if (!same) return;
        using St = std::remove_cvref_t<decltype(st)>;
        if constexpr (St::nx > 0) same = same && same_values(st.Q, w.Q_seen);
        if constexpr (St::nu > 0) {
          same = same && same_values(st.R, w.R_seen);
          if constexpr (St::nx > 0) same = same && same_values(st.S, w.S_seen);
        }
      },
      qp.stages, work);
  return same && same_fixed(work);
}
/// Remembers every stage's Q, R, S and fixed inputs (the probe's cache).
template <class Problem, class Work>
void remember_hessian(const Problem& qp, Work& work) noexcept {
  for_each_stage(
      [&](int, const auto& st, auto& w) {
        w.Q_seen = st.Q;
        w.R_seen = st.R;
        w.S_seen = st.S;
        w.fixed_seen = w.fixed;
      },
      qp.stages, work);
}
/// Whether each stage block [Q S_f'; S_f R_ff] (free inputs f) is positive semidefinite to a relative 1e-9:
/// Cholesky of R_ff + eps I, then of the Schur complement Q + eps I - S_f' (R_ff + eps I)^{-1} S_f. Uses the
/// factorisation's scratch (L, Wt, Qk, P), which the next factorisation overwrites.
template <class Problem, class Work>
bool stage_blocks_psd(const Problem& qp, Work& work) noexcept {
  bool psd = true;
  for_each_stage(
      [&](int, const auto& st, auto& w) {
        if (!psd) return;
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nx = St::nx;
        const int nf = w.nfree;
        double scale = 1.0;
        for (int a = 0; a < nf; ++a) scale = std::max(scale, std::abs(st.R(w.free_idx[a], w.free_idx[a])));
        if constexpr (nx > 0) scale = std::max(scale, st.Q.diagonal().cwiseAbs().maxCoeff());
        const double eps = 1e-9 * scale;
        for (int a = 0; a < nf; ++a)
          for (int b = 0; b <= a; ++b) w.L(a, b) = st.R(w.free_idx[a], w.free_idx[b]) + (a == b ? eps : 0.0);
        if (detail::riccati_cholesky(w, nf) != detail::CholResult::kOk) {
          psd = false;
          return;
        }
        if constexpr (nx > 0) {
          for (int a = 0; a < nf; ++a) {
            w.Wt.col(a) = st.S.row(w.free_idx[a]).transpose();
            for (int b = 0; b < a; ++b) w.Wt.col(a) -= w.L(a, b) * w.Wt.col(b);
            w.Wt.col(a) *= 1.0 / w.L(a, a);
          }
          w.P = st.Q;
          w.P.diagonal().array() += eps;
          for (int a = 0; a < nf; ++a) w.P.noalias() -= w.Wt.col(a) * w.Wt.col(a).transpose();
          psd = detail::cholesky_lower(w.P, nx) == detail::CholResult::kOk;
        }
      },
      qp.stages, work);
  return psd;
}

}  // namespace legqp::detail::riccati_ipm
