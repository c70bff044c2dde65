#pragma once
/// \file oas_factor.hpp
/// \brief OnlineActiveSet's factorisations of one working set W (null-space method, as qpOASES's TQ / R): an
/// orthogonal Q = [Z Y] with G_W Z = 0 and G_W Y = T lower triangular, and the Cholesky factor R of the projected
/// Hessian Z'(H + eps_reg I)Z. Adding or removing a row of G_W updates Q, T and R with Givens rotations in O(n^2).
///
/// Layout: the first `null_dim` columns of Q are Z; working-set position j is Q column n-1-j (row j of T).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/storage.hpp"
#include "legqp/kernels/cholesky.hpp"
#include "legqp/solvers/dense/detail/oas_parts.hpp"

namespace legqp::detail::oas {

/// Givens rotation (c, s) with c a + s b = h, -s a + c b = 0.
inline void givens(double a, double b, double& c, double& s, double& h) noexcept {
  if (b == 0.0) {
    c = 1.0;
    s = 0.0;
    h = a;
    return;
  }
  h = std::hypot(a, b);
  c = a / h;
  s = b / h;
}

/// \brief The TQ factor of W's rows, the Cholesky factor R of the projected Hessian, the regularisation they are
/// taken with, and the scratch of their updates.
template <int NV>
struct Factors {
  BigMat<NV, NV> Q;           ///< orthogonal [Z Y]
  BigMat<NV, NV> T;           ///< G_W Y, lower triangular in its leading size x size block
  BigMat<NV, NV> R;           ///< upper Cholesky factor of Z'(H + eps_reg I)Z in its leading null_dim block
  int null_dim = 0;           ///< columns of Z: n - |W|
  double eps_reg = 0.0;       ///< regularisation of H in use (0: none)
  double hessian_norm = 0.0;  ///< |H|_F: the scale of the curvature tests and of eps_reg
  int factorizations = 0;     ///< full factorisations of Z'HZ in this solve
  BigVec<NV> hq;              ///< H q for a column q of Q
  BigVec<NV> qr;              ///< Q' r_i of the item being added, rotated as it is absorbed
  BigVec<NV> r_col;           ///< new last column of R when a column joins Z
  BigVec<NV> coef;            ///< coefficients of a dependent row r_i = G_W' coef

  /// Sizes every member (the only allocation).
  void allocate_for(int n) {
    allocate(Q, n, n);
    allocate(T, n, n);
    allocate(R, n, n);
    for (auto* v : {&hq, &qr, &r_col, &coef}) allocate(*v, n);
  }

  /// Factors of an empty working set of n variables: Q = I, Z = all of it.
  void reset(int n) noexcept {
    Q.setIdentity();
    T.setZero();
    R.setZero();
    null_dim = n;
  }

  /// out = (H + eps_reg I) v
  template <class Cache, class V, class O>
  void hess_mul(const Cache& problem, const V& v, O& out) const noexcept {
    out.noalias() = problem.H * v;
    if (eps_reg > 0.0) out += eps_reg * v;
  }
  /// out = Q' r_i
  template <class Cache, class V>
  void qt_row(const Cache& problem, int i, V& out) const noexcept {
    const int neq = problem.neq, nin = problem.nin;
    if constexpr (Cache::kHasEq) {
      if (i < neq) {
        out.noalias() = Q.transpose() * problem.A.row(i).transpose();
        return;
      }
    }
    if constexpr (Cache::kHasIneq) {
      if (i < neq + nin) {
        out.noalias() = Q.transpose() * problem.C.row(i - neq).transpose();
        return;
      }
    }
    out = Q.row(i - neq - nin).transpose();
  }

  /// A pivot of Z'HZ this far below zero is negative curvature, which regularisation must not hide.
  [[nodiscard]] bool negative_curvature(double d, double eps_nzc) const noexcept {
    return d < -eps_nzc * std::max(1.0, hessian_norm);
  }
  /// Pivots of Z'HZ at or below this are zero curvature.
  [[nodiscard]] double curvature_tol(double eps_nzc) const noexcept {
    return eps_reg > 0.0 ? 0.5 * eps_reg : eps_nzc * std::max(1.0, hessian_norm);
  }

  /// Cholesky R'R = Z'(H + eps I)Z of the current null space, in place; false on a non-positive pivot.
  template <class Cache>
  bool factor_projected_hessian(const Cache& problem, double eps_nzc) noexcept {
    const int nz = null_dim;
    for (int c = 0; c < nz; ++c) {
      hess_mul(problem, Q.col(c), hq);
      R.col(c).head(c + 1).noalias() = Q.leftCols(c + 1).transpose() * hq;
    }
    // A zero pivot is refused unregularised; regularised, it is eps_reg in exact arithmetic.
    const auto pivot = [&](double& d) {
      if (negative_curvature(d, eps_nzc)) return CholResult::kIndefinite;
      if (eps_reg == 0.0) return CholResult::kSingular;
      d = std::max(d, eps_reg);
      return CholResult::kOk;
    };
    if (cholesky_upper_inplace(R, nz, curvature_tol(eps_nzc), pivot) != CholResult::kOk) return false;
    ++factorizations;
    return true;
  }

  /// Appends item i to Q and T (and updates R when `with_r`) as working-set position ws.size; false if r_i depends
  /// on the working set (|Z' r_i| at most eps_li |r_i|_1).
  template <class Cache, class WS>
  bool add(const Cache& problem, WS& ws, int i, bool with_r, double eps_li) noexcept {
    const int n = problem.n, k = ws.size, nz = null_dim;
    qt_row(problem, i, qr);
    const double wz = nz > 0 ? qr.head(nz).norm() : 0.0;
    if (!(wz > eps_li * problem.row_norm[i])) return false;
    for (int j = 0; j + 1 < nz; ++j) {
      if (qr[j] == 0.0) continue;
      double c, s, h;
      givens(qr[j + 1], qr[j], c, s, h);
      // Columns (j, j+1) of Z: q_j' = c q_j - s q_{j+1}, q_{j+1}' = s q_j + c q_{j+1} zeroes qr_j.
      for (int r = 0; r < n; ++r) {
        const double a = Q(r, j), b = Q(r, j + 1);
        Q(r, j) = c * a - s * b;
        Q(r, j + 1) = s * a + c * b;
      }
      qr[j] = 0.0;
      qr[j + 1] = h;
      if (with_r) {
        for (int r = 0; r <= j + 1; ++r) {
          const double a = R(r, j), b = R(r, j + 1);
          R(r, j) = c * a - s * b;
          R(r, j + 1) = s * a + c * b;
        }
        // Restore triangularity with a row rotation on rows (j, j+1).
        double c2, s2, h2;
        givens(R(j, j), R(j + 1, j), c2, s2, h2);
        for (int col = j; col < nz; ++col) {
          const double a = R(j, col), b = R(j + 1, col);
          R(j, col) = c2 * a + s2 * b;
          R(j + 1, col) = -s2 * a + c2 * b;
        }
        R(j + 1, j) = 0.0;
      }
    }
    // Last null-space column becomes the Y column of working-set position k (Q column n-1-k = nz-1).
    for (int j = 0; j < k; ++j) T(k, j) = qr[n - 1 - j];
    T(k, k) = qr[nz - 1];
    for (int j = k + 1; j < n; ++j) T(k, j) = 0.0;
    // Keeps fixed variables exactly fixed.
    if (problem.is_bound(i)) Q.row(i - problem.neq - problem.nin).head(nz - 1).setZero();
    ws.active[k] = i;
    ++ws.size;
    --null_dim;
    return true;
  }

  /// Removes working-set position p from Q and T (shifting W's list and the multipliers `lam` with it) and
  /// appends the freed column to Z and R up to its diagonal; returns that column's pivot (the new curvature), for
  /// the caller to test and place with `set_last_pivot`.
  template <class Cache, class WS>
  double remove(const Cache& problem, WS& ws, BigVec<NV>& lam, int p) noexcept {
    const int n = problem.n, k = ws.size;
    for (int r = p; r + 1 < k; ++r) {
      T.row(r).head(k) = T.row(r + 1).head(k);
      ws.active[r] = ws.active[r + 1];
      lam[r] = lam[r + 1];
    }
    T.row(k - 1).head(k).setZero();
    // Row c of the shifted T has an entry at column c+1: rotate columns (c, c+1) of T (Q columns n-1-c, n-2-c).
    for (int c = p; c + 1 < k; ++c) {
      double cs, sn, h;
      givens(T(c, c), T(c, c + 1), cs, sn, h);
      for (int r = c; r + 1 < k; ++r) {
        const double a = T(r, c), b = T(r, c + 1);
        T(r, c) = cs * a + sn * b;
        T(r, c + 1) = -sn * a + cs * b;
      }
      T(c, c + 1) = 0.0;
      const int qa = n - 1 - c, qb = n - 2 - c;
      for (int r = 0; r < n; ++r) {
        const double a = Q(r, qa), b = Q(r, qb);
        Q(r, qa) = cs * a + sn * b;
        Q(r, qb) = -sn * a + cs * b;
      }
    }
    --ws.size;
    // Q column n-1-(k-1) = nz is the new null-space column: append it to R.
    const int nz = null_dim;
    hess_mul(problem, Q.col(nz), hq);
    r_col.head(nz + 1).noalias() = Q.leftCols(nz + 1).transpose() * hq;
    if (nz > 0)
      R.topLeftCorner(nz, nz).template triangularView<Eigen::Upper>().transpose().solveInPlace(r_col.head(nz));
    const double d = r_col[nz] - (nz > 0 ? r_col.head(nz).squaredNorm() : 0.0);
    ++null_dim;
    R.col(nz).head(nz) = r_col.head(nz);
    R.row(nz).head(nz).setZero();
    return d;
  }
  /// Places the pivot d (tested by the caller) as the last diagonal entry of R.
  void set_last_pivot(double d) noexcept { R(null_dim - 1, null_dim - 1) = std::sqrt(d); }
};

}  // namespace legqp::detail::oas
