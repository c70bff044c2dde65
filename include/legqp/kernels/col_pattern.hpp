#pragma once
/// \file col_pattern.hpp
/// \brief The kernel layer's sparse products: the nonzero pattern of a small fixed matrix, column by column, and
/// the products that go through it when it is sparse (the SRBD's A and B) and through kernels/gemm.hpp otherwise.

#include <array>

#include "legqp/kernels/gemm.hpp"

namespace legqp::detail {

/// \brief Nonzero pattern of an R x C stage matrix, column by column.
///
/// Found on every solve by `find()` (one pass over the matrix, cheap next to one factorisation), so that the
/// products with a sparse A or B skip their zeros: the SRBD's A is the identity plus 9 entries (22 of 169) and
/// each column of its B has 3 or 4 nonzeros. `sparse` says whether that pays (at most a third of the entries
/// nonzero); a dense or condensed stage keeps Eigen's dense kernels.
template <int R, int C>
struct ColPattern {
  std::array<int, (R * C > 0 ? R * C : 1)> rows{};  // row indices of the nonzeros, column after column
  std::array<int, C + 1> start{};                    // column c: rows[start[c]] .. rows[start[c + 1] - 1]
  bool sparse = false;

  template <class M>
  void find(const M& m) noexcept {
    int n = 0;
    for (int c = 0; c < C; ++c) {
      start[c] = n;
      for (int r = 0; r < R; ++r)
        if (m(r, c) != 0.0) rows[n++] = r;
    }
    start[C] = n;
    sparse = R > 0 && C > 0 && 3 * n <= R * C;
  }
  /// m.col(c) . v over the nonzeros.
  template <class M, class V>
  double col_dot(const M& m, int c, const V& v) const noexcept {
    double s = 0.0;
    for (int i = start[c]; i < start[c + 1]; ++i) s += m(rows[i], c) * v[rows[i]];
    return s;
  }
  /// y += m x.
  template <class M, class X, class Y>
  void add_mul(const M& m, const X& x, Y& y) const noexcept {
    for (int c = 0; c < C; ++c) {
      const double xc = x[c];
      if (xc == 0.0) continue;
      for (int i = start[c]; i < start[c + 1]; ++i) y[rows[i]] += m(rows[i], c) * xc;
    }
  }
  /// y += m' x.
  template <class M, class X, class Y>
  void add_tmul(const M& m, const X& x, Y& y) const noexcept {
    for (int c = 0; c < C; ++c) y[c] += col_dot(m, c, x);
  }
  /// out = P m.col(c) for a dense R x R matrix P (axpys over P's columns).
  template <class M, class P, class Out>
  void mul_col(const P& pm, const M& m, int c, Out&& out) const noexcept {
    out.setZero();
    for (int i = start[c]; i < start[c + 1]; ++i) axpy(m(rows[i], c), pm.col(rows[i]), out);
  }
};

/// y += m x through the pattern when it is sparse, else Eigen's dense product.
template <class Pat, class M, class X, class Y>
inline void pat_add_mul(const Pat& pat, const M& m, const X& x, Y&& y) noexcept {
  if (pat.sparse) {
    pat.add_mul(m, x, y);
  } else {
    gemm_add(y, m, x);
  }
}
/// y += m' x through the pattern when it is sparse, else Eigen's dense product.
template <class Pat, class M, class X, class Y>
inline void pat_add_tmul(const Pat& pat, const M& m, const X& x, Y&& y) noexcept {
  if (pat.sparse) {
    pat.add_tmul(m, x, y);
  } else {
    gemm_add(y, m.transpose(), x);
  }
}

}  // namespace legqp::detail
