#pragma once
/// \file cholesky.hpp
/// \brief The kernel layer's Cholesky factorisations, with one result type: small fixed blocks (row-oriented
/// loops), large heap blocks (right-looking column axpys), and the upper factor with floored pivots the dual
/// active-set solvers take. All classify a failed pivot the same way: clearly negative (the matrix is not
/// positive semidefinite) or merely singular to working precision. No allocation: they write only to the
/// storage given.
/// Also the online active set's two: its in-place upper factor of the projected Hessian, whose zero pivots a
/// caller's policy handles (regularisation, negative-curvature test), and its whole-H semidefiniteness test; and,
/// for the dense solvers that factor one whole matrix many times (DenseAdmm's KKT matrix, ProxAlm's primal Newton
/// matrix), the blocked factor they hold (`BlockedCholesky`) and the pivoted LDL' test of a Hessian's convexity
/// (`semidefinite_ldlt`).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/core/storage.hpp"

namespace legqp::detail {

/// Outcome of a Cholesky attempt.
enum class CholResult { kOk, kSingular, kIndefinite };

/// The scale the pivots are judged against: the largest diagonal magnitude of the leading n x n block, at least 1.
template <class M>
double pivot_scale(const M& m, Eigen::Index n) noexcept {
  double scale = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) scale = std::max(scale, std::abs(m(j, j)));
  return scale;
}

/// A pivot d that is no pivot (at most tiny * scale): kIndefinite below -neg_tol * scale or NaN, else kSingular.
inline CholResult failed_pivot(double d, double scale, double neg_tol) noexcept {
  return d < -neg_tol * scale || std::isnan(d) ? CholResult::kIndefinite : CholResult::kSingular;
}

/// \brief In-place lower Cholesky of the leading n x n block of M (upper triangle left untouched).
///
/// Pivots below `-neg_tol * scale` mean the matrix is indefinite (not convex); pivots in
/// [-neg_tol, tiny] * scale mean it is singular to working precision. `scale` is the largest diagonal
/// entry (at least 1). On kOk the lower triangle holds L with M = L L'.
template <class Derived>
CholResult cholesky_lower(Eigen::MatrixBase<Derived>& M, Eigen::Index n, double neg_tol = 1e-9,
                          double tiny = 1e-14) noexcept {
  const double scale = pivot_scale(M, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = M(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= M(j, k) * M(j, k);
    if (!(d > tiny * scale)) return failed_pivot(d, scale, neg_tol);
    d = std::sqrt(d);
    M(j, j) = d;
    const double inv = 1.0 / d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = M(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= M(i, k) * M(j, k);
      M(i, j) = s * inv;
    }
  }
  return CholResult::kOk;
}

/// \brief Right-looking lower Cholesky of the leading n x n block, column by column (vectorised axpys, no
/// temporaries: suitable for large heap matrices). Same pivot classification as `cholesky_lower`.
template <class Derived>
CholResult cholesky_lower_cols(Eigen::MatrixBase<Derived>& M, Eigen::Index n, double neg_tol = 1e-9,
                               double tiny = 1e-14) noexcept {
  const double scale = pivot_scale(M, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double d = M(j, j);
    if (!(d > tiny * scale)) return failed_pivot(d, scale, neg_tol);
    const double l = std::sqrt(d);
    M(j, j) = l;
    const Eigen::Index m = n - j - 1;
    if (m == 0) break;
    M.col(j).segment(j + 1, m) *= 1.0 / l;
    for (Eigen::Index k = j + 1; k < n; ++k) {
      const double f = M(k, j);
      if (f != 0.0) M.col(k).segment(k, n - k) -= f * M.col(j).segment(k, n - k);
    }
  }
  return CholResult::kOk;
}

/// \brief Upper Cholesky factor R (H = R'R) of the leading n x n block of `H` (+ shift I), written to `R` (the
/// dual active-set solvers' factor; H itself is left as it is). Returns kSingular when a pivot falls below `sing_rel * max(1, max H_ii)` but not below minus that, kIndefinite
/// when it is clearly negative. No allocation: column dot products on fixed storage.
template <class MH, class MR>
CholResult cholesky_upper_floored(const MH& H, double shift, int n, double sing_rel, MR& R) noexcept {
  double dmax = 1.0;
  for (int j = 0; j < n; ++j) dmax = std::max(dmax, std::abs(H(j, j)) + shift);
  const double thr = sing_rel * dmax;
  CholResult result = CholResult::kOk;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      const double s = H(i, j) - R.col(i).head(i).dot(R.col(j).head(i));
      R(i, j) = s / R(i, i);
    }
    const double p = H(j, j) + shift - R.col(j).head(j).squaredNorm();
    if (p < -thr) return CholResult::kIndefinite;
    if (p <= thr) {
      result = CholResult::kSingular;
      R(j, j) = std::sqrt(thr);  // keeps going so that an indefinite block further down is still seen
    } else {
      R(j, j) = std::sqrt(p);
    }
    R.col(j).tail(R.rows() - j - 1).setZero();
  }
  return result;
}

/// \brief In-place upper Cholesky R'R = M of the leading n x n block of `R`, whose upper triangle (diagonal
/// included) holds M on entry; below the diagonal, each factored column is zeroed down to `R.rows()`.
///
/// Row-oriented: row j is reduced by one product with the rows above it, then scaled by its pivot. A pivot d
/// not above `tol` goes to `pivot(d)` (the caller's policy: a regularisation, a negative-curvature test), which
/// returns kOk with d replaced by the pivot to use, or the result to stop with (R then holds a partial factor).
/// The online active set's factor of its projected Hessian Z'HZ. No allocation.
template <class MR, class PivotPolicy>
CholResult cholesky_upper_inplace(MR& R, int n, double tol, PivotPolicy&& pivot) noexcept {
  for (int j = 0; j < n; ++j) {
    double d = R(j, j);
    if (j > 0) d -= R.col(j).head(j).squaredNorm();
    if (!(d > tol)) {
      const CholResult r = pivot(d);
      if (r != CholResult::kOk) return r;
    }
    d = std::sqrt(d);
    R(j, j) = d;
    const int rest = n - j - 1;
    if (rest > 0) {
      if (j > 0) R.row(j).segment(j + 1, rest).noalias() -= R.col(j).head(j).transpose() * R.block(0, j + 1, j, rest);
      R.row(j).segment(j + 1, rest) /= d;
    }
    R.col(j).segment(j + 1, R.rows() - j - 1).setZero();
  }
  return CholResult::kOk;
}

/// \brief Positive-semidefiniteness test of the leading n x n block of M, which it overwrites: a right-looking
/// lower Cholesky of M + shift_rel * scale I (scale = max(1, max |M_jj|) before the shift) that steps over a zero
/// pivot (at most zero_rel * scale) instead of stopping, as a semidefinite matrix has them.
///
/// kIndefinite at the first pivot below -neg_rel * scale (NaN too); otherwise kSingular when a zero pivot was
/// stepped over, kOk when none was. No allocation.
template <class Derived>
CholResult cholesky_semidefinite_test(Eigen::MatrixBase<Derived>& M, int n, double shift_rel, double neg_rel,
                                      double zero_rel) noexcept {
  double scale = 1.0;
  for (int j = 0; j < n; ++j) scale = std::max(scale, std::abs(M(j, j)));
  M.diagonal().head(n).array() += shift_rel * scale;
  const double neg = neg_rel * scale;
  CholResult result = CholResult::kOk;
  for (int j = 0; j < n; ++j) {
    const double d = M(j, j);
    if (!(d >= -neg)) return CholResult::kIndefinite;  // NaN too
    const int r = n - j - 1;
    if (d <= zero_rel * scale) {  // a zero direction of a semidefinite matrix: nothing to eliminate
      result = CholResult::kSingular;
      continue;
    }
    if (r == 0) continue;
    M.col(j).segment(j + 1, r) /= std::sqrt(d);
    for (int c = 0; c < r; ++c)
      M.col(j + 1 + c).segment(j + 1 + c, r - c) -= M(j + 1 + c, j) * M.col(j).segment(j + 1 + c, r - c);
  }
  return result;
}

/// \brief A whole dense matrix's Cholesky factor, held for repeated solves: Eigen's blocked LLT, whose vectorised
/// panels beat column axpys on the 100-300 variable matrices of the condensed MPC. Its memory is taken in the
/// constructor (heap-allocated once above Eigen's fixed-size limit); `factor` and `solve_in_place` allocate nothing.
template <int N>
class BlockedCholesky {
 public:
  explicit BlockedCholesky(int n = N) : llt_(n) {}

  /// Factors the lower triangle of K. kOk when every pivot was positive and the factor is finite; kIndefinite
  /// when a pivot was not positive, kSingular when a non-finite entry got through (NaN is no failed pivot).
  template <class M>
  CholResult factor(const M& K) noexcept {
    llt_.compute(K);
    if (llt_.info() != Eigen::Success) return CholResult::kIndefinite;
    return legqp::all_finite(llt_.matrixLLT()) ? CholResult::kOk : CholResult::kSingular;
  }
  /// v <- K^{-1} v with the last factor.
  template <class V>
  void solve_in_place(V& v) const noexcept {
    llt_.solveInPlace(v);
  }

 private:
  Eigen::LLT<BigMat<N, N>> llt_;
};

/// \brief The convexity test of a symmetric Hessian by a pivoted LDL' (Eigen's, diagonal pivoting): true when no
/// pivot of D is below -tol. Needs no positive pivots, so it accepts semidefinite H. `ldlt` is the caller's,
/// sized once (an LDLT of a heap block allocates when it is constructed, not when it computes).
template <class Ldlt, class M>
bool semidefinite_ldlt(Ldlt& ldlt, const M& H, int n, double tol) noexcept {
  ldlt.compute(H);
  for (int i = 0; i < n; ++i)
    if (!(ldlt.vectorD()[i] >= -tol)) return false;
  return true;
}

}  // namespace legqp::detail
