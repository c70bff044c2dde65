#pragma once
/// \file triangular.hpp
/// \brief The kernel layer's triangular solves with the lower factors of kernels/cholesky.hpp: row-oriented
/// plain loops for small fixed factors (with the reciprocal pivots given, for the interior-point iterations that
/// reuse one factor), column-oriented axpys and dot products for large heap factors.

#include <Eigen/Core>
#include <algorithm>

namespace legqp::detail {

/// X <- L^{-1} X for the leading n x n lower factor L of `cholesky_lower` (plain loops: small fixed sizes).
template <class ML, class MX>
inline void solve_lower(const ML& L, MX& X, Eigen::Index n = -1) noexcept {
  if (n < 0) n = L.rows();
  for (Eigen::Index c = 0; c < X.cols(); ++c)
    for (Eigen::Index i = 0; i < n; ++i) {
      double s = X(i, c);
      for (Eigen::Index k = 0; k < i; ++k) s -= L(i, k) * X(k, c);
      X(i, c) = s / L(i, i);
    }
}

/// x <- L^{-T} x for the leading n x n lower factor L.
template <class ML, class V>
inline void solve_lower_transpose(const ML& L, V& x, Eigen::Index n = -1) noexcept {
  if (n < 0) n = L.rows();
  // n never exceeds a fixed x's size; saying so keeps GCC's -Warray-bounds quiet on 1-element vectors.
  if constexpr (V::SizeAtCompileTime != Eigen::Dynamic) n = std::min<Eigen::Index>(n, V::SizeAtCompileTime);
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (Eigen::Index k = i + 1; k < n; ++k) s -= L(k, i) * x[k];
    x[i] = s / L(i, i);
  }
}

/// x <- L^{-1} x with the reciprocals of L's diagonal given (`dinv`): the solves of an interior-point iteration
/// share one factor, so its divisions, a dependent chain down the triangle, are done once per factorisation.
template <class ML, class D, class V>
inline void solve_lower_dinv(const ML& L, const D& dinv, V& x, Eigen::Index n) noexcept {
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = x[i];
    for (Eigen::Index k = 0; k < i; ++k) s -= L(i, k) * x[k];
    x[i] = s * dinv[i];
  }
}

/// x <- L^{-T} x with the reciprocals of L's diagonal given (see `solve_lower_dinv`).
template <class ML, class D, class V>
inline void solve_lower_transpose_dinv(const ML& L, const D& dinv, V& x, Eigen::Index n) noexcept {
  if constexpr (V::SizeAtCompileTime != Eigen::Dynamic) n = std::min<Eigen::Index>(n, V::SizeAtCompileTime);
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (Eigen::Index k = i + 1; k < n; ++k) s -= L(k, i) * x[k];
    x[i] = s * dinv[i];
  }
}

/// x <- L^{-1} x, column-oriented (for large factors).
template <class ML, class V>
inline void solve_lower_cols(const ML& L, Eigen::Index n, V&& x) noexcept {
  for (Eigen::Index k = 0; k < n; ++k) {
    x[k] /= L(k, k);
    const double f = x[k];
    if (f != 0.0 && k + 1 < n) x.segment(k + 1, n - k - 1) -= f * L.col(k).segment(k + 1, n - k - 1);
  }
}

/// x <- L^{-T} x, using dot products down the columns of L (for large factors).
template <class ML, class V>
inline void solve_lower_transpose_cols(const ML& L, Eigen::Index n, V&& x) noexcept {
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double s = x[i];
    if (i + 1 < n) s -= L.col(i).segment(i + 1, n - i - 1).dot(x.segment(i + 1, n - i - 1));
    x[i] = s / L(i, i);
  }
}

}  // namespace legqp::detail
