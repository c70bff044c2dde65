#pragma once
/// \file riccati.hpp
/// \brief The kernel layer's Riccati recursion on a stage array: the backward factorisation of a stage-wise
/// KKT system and its forward-backward solve, on the free inputs only.
///
/// The system is that of min sum_k 1/2 [u;x]'[Rt St; St' Qt][u;x] + [gu;gx]'[u;x] subject to
/// x_{k+1} = A_k x_k + B_k u_k + b_k, with the stage blocks (Rt, St, Qt) and gradients (gu, gx) supplied by the
/// method: an interior-point method adds its barrier terms, a penalty method its penalties. Inputs that the
/// method fixes are eliminated exactly: only the `nfree` inputs listed in `free_idx` enter the factorisation,
/// and their step is zero. In the classical form: L L' = Rt_ff + B_f'P B_f, Wt = (St_f + B_f'P A)' L^{-T},
/// P = Qt + A'P A - Wt Wt' (P_{k+1} of the next stage), with products through the nonzero patterns of A and B
/// (kernels/col_pattern.hpp) where they are sparse.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "legqp/core/storage.hpp"
#include "legqp/kernels/cholesky.hpp"
#include "legqp/kernels/col_pattern.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/kernels/triangular.hpp"
#include "legqp/qp/ocp_layout.hpp"

namespace legqp::detail {

/// \brief What the Riccati recursion keeps per stage: the free inputs, the patterns of A and B, the factor
/// (L, its reciprocal pivots, Wt, P), the solve's right-hand side `rb` (dynamics) and its step (du, dx, dpi).
///
/// A method's stage workspace derives from it and adds its own state. Blocks over Eigen's fixed-size limit (a
/// condensed stage with 240 inputs) are heap-allocated once, in the constructor.
template <class Shape>
struct RiccatiStage {
  static constexpr int nx = Shape::nx, nu = Shape::nu, nxn = Shape::nx_next;
  /// Large input blocks use the column-oriented (vectorised) Cholesky and triangular kernels.
  static constexpr bool kLarge = !kFitsFixed<nu, nu>;

  // structure: the free inputs and the nonzeros of A and B (found by the method's analysis)
  std::array<int, nu> free_idx{};
  int nfree = 0;
  ColPattern<nxn, nx> a_pat;
  ColPattern<nxn, nu> b_pat;
  // factor on the free inputs (leading nfree rows and columns of L), and the cost-to-go P, p of this stage
  BigMat<nu, nu> L;
  Vec<nu> Ldinv = Vec<nu>::Zero();  // 1 / diag(L) on the free inputs
  BigMat<nx, nu> Wt;
  Mat<nx, nx> P = Mat<nx, nx>::Zero();
  Vec<nx> p = Vec<nx>::Zero();
  Vec<nu> w = Vec<nu>::Zero();
  // dynamics right-hand side and the step the solve returns
  Vec<nxn> rb = Vec<nxn>::Zero();
  Vec<nu> du = Vec<nu>::Zero();
  Vec<nx> dx = Vec<nx>::Zero();
  Vec<nxn> dpi = Vec<nxn>::Zero();
  // Scratch of the factorisation, kept here rather than on the stack: a condensed stage (N = 20, Np = 1:
  // 240 inputs) is over Eigen's fixed-size limit, and its blocks must be taken once, at construction.
  BigMat<nu, nu> Rk, Rc;  // Rt; its free-input part plus B'PB
  BigMat<nu, nx> Sk;      // St
  Mat<nx, nx> Qk = Mat<nx, nx>::Zero();
  BigMat<nxn, nu> PB;     // column a: P_{k+1} B e_{free a}
  Mat<nx, nxn> AtP = Mat<nx, nxn>::Zero();
  Mat<nxn, nx> PA = Mat<nxn, nx>::Zero();  // P_{k+1} A, when A is sparse

  RiccatiStage() {
    allocate(L, nu, nu);
    allocate(Wt, nx, nu);
    allocate(Rk, nu, nu);
    allocate(Rc, nu, nu);
    allocate(Sk, nu, nx);
    allocate(PB, nxn, nu);
  }
};

/// The pivot classification of the recursion's Cholesky (see cholesky_lower): an IPM keeps the defaults, which
/// regularise a pivot singular to working precision; a method that must fail on any non-positive pivot sets both
/// to 0.
struct RiccatiPivots {
  double neg_tol = 1e-9;
  double tiny = 1e-14;
};

/// Cholesky of the leading nf x nf block of w.L: row-oriented loops for small fixed blocks, column axpys for
/// large heap blocks (same pivot classification).
template <class Wk>
CholResult riccati_cholesky(Wk& w, int nf, RiccatiPivots piv = {}) noexcept {
  if constexpr (Wk::kLarge) {
    return cholesky_lower_cols(w.L, nf, piv.neg_tol, piv.tiny);
  } else {
    return cholesky_lower(w.L, nf, piv.neg_tol, piv.tiny);
  }
}

/// \brief Backward factorisation over the stages (`stages[k]` has A, B; `work[k]` derives from RiccatiStage).
///
/// `blocks(st, w, Rt, St, Qt)` writes a stage's blocks and returns whether it wrote St (false: St = 0, not read);
/// at the terminal stage Qt is its P. Returns kIndefinite at the first stage whose reduced input Hessian is clearly not positive definite;
/// kSingular when one was singular to working precision and was factorised with a relative 1e-8 added to its
/// diagonal (the caller may retry with a larger regularisation); kOk otherwise. `piv` sets the pivot tolerances.
template <class Stages, class Work, class Blocks>
CholResult riccati_factorize(const Stages& stages, Work& work, Blocks&& blocks, RiccatiPivots piv = {}) noexcept {
  CholResult result = CholResult::kOk;
  {
    const auto& st = stages.terminal();
    auto& w = work.terminal();
    blocks(st, w, w.Rk, w.Sk, w.P);
  }
  for_each_step_reverse(
      [&](int, auto cur, auto nxt) {
        if (result == CholResult::kIndefinite) return;
        const auto& [st, w] = cur;  // w: the tuple holds a non-const reference
        const auto& [stn, wn] = nxt;
        (void)stn;
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nx = St::nx;
        auto& Rk = w.Rk;
        auto& Sk = w.Sk;
        auto& PB = w.PB;
        auto& Rc = w.Rc;
        auto& Qk = w.Qk;
        const bool st_written = blocks(st, w, Rk, Sk, Qk);
        // Only the free inputs enter the recursion: the fixed ones are eliminated exactly.
        const int nf = w.nfree;
        if (w.b_pat.sparse) {
          for (int a = 0; a < nf; ++a) w.b_pat.mul_col(wn.P, st.B, w.free_idx[a], PB.col(a));
          for (int a = 0; a < nf; ++a)
            for (int b = 0; b <= a; ++b)
              Rc(a, b) = Rk(w.free_idx[a], w.free_idx[b]) + w.b_pat.col_dot(st.B, w.free_idx[b], PB.col(a));
        } else {
          for (int a = 0; a < nf; ++a) PB.col(a).noalias() = wn.P.lazyProduct(st.B.col(w.free_idx[a]));
          for (int a = 0; a < nf; ++a)
            for (int b = 0; b <= a; ++b)
              Rc(a, b) = Rk(w.free_idx[a], w.free_idx[b]) + PB.col(a).dot(st.B.col(w.free_idx[b]));
        }
        w.L = Rc;
        const CholResult r = riccati_cholesky(w, nf, piv);
        if (r == CholResult::kIndefinite) {
          result = r;
          return;
        }
        if (r == CholResult::kSingular) {
          // Singular to working precision: continue on a regularised copy (a convexity probe classifies every
          // stage; an IPM retries with a larger regularisation).
          result = CholResult::kSingular;
          w.L = Rc;
          double dmax = 1.0;
          for (int a = 0; a < nf; ++a) dmax = std::max(dmax, std::abs(Rc(a, a)));
          for (int a = 0; a < nf; ++a) w.L(a, a) += 1e-8 * dmax;
          if (riccati_cholesky(w, nf, piv) != CholResult::kOk) {
            result = CholResult::kIndefinite;
            return;
          }
        }
        for (int a = 0; a < nf; ++a) w.Ldinv[a] = 1.0 / w.L(a, a);
        if constexpr (nx > 0) {
          // With a sparse A, A'P = (P A)' first (P A by axpys over A's nonzeros); then the columns of A'P B
          // and of A'P A are sums over the nonzeros of B's and A's columns.
          const bool sparse_a = w.a_pat.sparse;
          if (sparse_a) {
            for (int c = 0; c < nx; ++c) w.a_pat.mul_col(wn.P, st.A, c, w.PA.col(c));
            w.AtP = w.PA.transpose();
          }
          // Each column is accumulated in a local (registers, for the SRBD's 13 states) and stored once.
          for (int a = 0; a < nf; ++a) {
            const int ja = w.free_idx[a];
            Vec<nx> wa = st_written ? Vec<nx>(Sk.row(ja).transpose()) : Vec<nx>::Zero();
            if (sparse_a && w.b_pat.sparse) {
              for (int i = w.b_pat.start[ja]; i < w.b_pat.start[ja + 1]; ++i)
                axpy(st.B(w.b_pat.rows[i], ja), w.AtP.col(w.b_pat.rows[i]), wa);
            } else {
              wa.noalias() += st.A.transpose().lazyProduct(PB.col(a));
            }
            for (int b = 0; b < a; ++b) axpy(-w.L(a, b), w.Wt.col(b), wa);
            w.Wt.col(a) = wa * w.Ldinv[a];
          }
          if (!sparse_a) gemm_set(w.AtP, st.A.transpose(), wn.P);
          // P = Qk + A'P A - Wt Wt', column j as Qk.col(j) + sum A(r, j) (A'P).col(r) - sum Wt(j, a) Wt.col(a).
          for (int j = 0; j < nx; ++j) {
            Vec<nx> pj = Qk.col(j);
            if (sparse_a) {
              for (int i = w.a_pat.start[j]; i < w.a_pat.start[j + 1]; ++i)
                axpy(st.A(w.a_pat.rows[i], j), w.AtP.col(w.a_pat.rows[i]), pj);
            } else {
              gemm_add(pj, w.AtP, st.A.col(j));
            }
            for (int a = 0; a < nf; ++a) axpy(-w.Wt(j, a), w.Wt.col(a), pj);
            w.P.col(j) = pj;
          }
        }
      },
      stages, work);
  return result;
}

/// \brief Solves the factorised system for the gradients `gradient(st, w, gu, gx)` supplies and the dynamics
/// right-hand sides `w.rb`: fills every stage's du (zero on fixed inputs), dx (dx_0 = 0) and, with `with_dpi`, dpi.
///
/// A stage's `w.rb` is first read after `gradient` has been called for that stage, so the callback may set it.
template <class Stages, class Work, class Gradient>
void riccati_solve(const Stages& stages, Work& work, Gradient&& gradient, bool with_dpi = true) noexcept {
  {
    const auto& st = stages.terminal();
    auto& w = work.terminal();
    using St = std::remove_cvref_t<decltype(st)>;
    Vec<St::nu> gu;
    gradient(st, w, gu, w.p);
  }
  for_each_step_reverse(
      [&](int, auto cur, auto nxt) {
        const auto& [st, w] = cur;  // w: the tuple holds a non-const reference
        const auto& [stn, wn] = nxt;
        (void)stn;
        using St = std::remove_cvref_t<decltype(st)>;
        constexpr int nx = St::nx, nu = St::nu, nxn = St::nx_next;
        Vec<nu> gu;
        Vec<nx> gx;
        gradient(st, w, gu, gx);
        Vec<nxn> pc = wn.p;
        gemm_add(pc, wn.P, w.rb);
        const int nf = w.nfree;
        if (w.b_pat.sparse) {
          for (int a = 0; a < nf; ++a) w.w[a] = gu[w.free_idx[a]] + w.b_pat.col_dot(st.B, w.free_idx[a], pc);
        } else {
          for (int a = 0; a < nf; ++a) w.w[a] = gu[w.free_idx[a]] + st.B.col(w.free_idx[a]).dot(pc);
        }
        if constexpr (std::remove_cvref_t<decltype(w)>::kLarge) {
          solve_lower_cols(w.L, nf, w.w);
        } else {
          solve_lower_dinv(w.L, w.Ldinv, w.w, nf);
        }
        if constexpr (nx > 0) {
          w.p = gx;
          pat_add_tmul(w.a_pat, st.A, pc, w.p);
          for (int a = 0; a < nf; ++a) axpy(-w.w[a], w.Wt.col(a), w.p);
        }
      },
      stages, work);
  for_each_step(
      [&](int k, auto cur, auto nxt) {
        const auto& [st, w] = cur;  // w: the tuple holds a non-const reference
        const auto& [stn, wn] = nxt;
        (void)stn;
        if (k == 0) w.dx.setZero();
        const int nf = w.nfree;
        using Wk = std::remove_cvref_t<decltype(w)>;
        Vec<Wk::nu> c;
        for (int a = 0; a < nf; ++a) {
          c[a] = w.w[a];
          if constexpr (Wk::nx > 0) c[a] += w.Wt.col(a).dot(w.dx);
        }
        if constexpr (Wk::kLarge) {
          solve_lower_transpose_cols(w.L, nf, c);
        } else {
          solve_lower_transpose_dinv(w.L, w.Ldinv, c, nf);
        }
        w.du.setZero();
        for (int a = 0; a < nf; ++a) w.du[w.free_idx[a]] = -c[a];
        wn.dx = w.rb;
        pat_add_mul(w.a_pat, st.A, w.dx, wn.dx);
        pat_add_mul(w.b_pat, st.B, w.du, wn.dx);
        if (with_dpi) {  // (a runtime flag: one instantiation serves both uses)
          w.dpi = wn.p;
          gemm_add(w.dpi, wn.P, wn.dx);
        }
      },
      stages, work);
}

}  // namespace legqp::detail
