#pragma once
/// \file cholesky.hpp
/// \brief The kernel layer's Cholesky factorisations, with one result type: small fixed blocks (row-oriented
/// loops), large heap blocks (right-looking column axpys), and the upper factor with floored pivots the dual
/// active-set solvers take. All classify a failed pivot the same way: clearly negative (the matrix is not
/// positive semidefinite) or merely singular to working precision. No allocation: they write only to the
/// storage given.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace legqp::detail {

/// Outcome of a Cholesky attempt.
enum class CholResult { kOk, kSingular, kIndefinite };

/// \brief In-place lower Cholesky of the leading n x n block of M (upper triangle left untouched).
///
/// Pivots below `-neg_tol * scale` mean the matrix is indefinite (not convex); pivots in
/// [-neg_tol, tiny] * scale mean it is singular to working precision. `scale` is the largest diagonal
/// entry (at least 1). On kOk the lower triangle holds L with M = L L'.
template <class Derived>
CholResult cholesky_lower(Eigen::MatrixBase<Derived>& M, Eigen::Index n, double neg_tol = 1e-9,
                          double tiny = 1e-14) noexcept {
  double scale = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) scale = std::max(scale, std::abs(M(j, j)));
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = M(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= M(j, k) * M(j, k);
    if (!(d > tiny * scale)) return d < -neg_tol * scale || std::isnan(d) ? CholResult::kIndefinite : CholResult::kSingular;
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
  double scale = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) scale = std::max(scale, std::abs(M(j, j)));
  for (Eigen::Index j = 0; j < n; ++j) {
    const double d = M(j, j);
    if (!(d > tiny * scale)) return d < -neg_tol * scale || std::isnan(d) ? CholResult::kIndefinite : CholResult::kSingular;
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

}  // namespace legqp::detail
