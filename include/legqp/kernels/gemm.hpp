#pragma once
/// \file gemm.hpp
/// \brief The kernel layer's products: matrix products that vanish at compile time when a dimension is zero,
/// and the column axpys that keep fixed vectors of any size (the SRBD's 13 states) in whole vector registers.
///
/// Two forms of d += a b: `gemm_add` (coefficient-based or column axpys: the small fixed blocks of the Riccati
/// recursion, where Eigen's blocked product costs more than it saves) and `gemm_add_blocked` (Eigen's own product
/// for fixed blocks and matrix-vector products, coefficient-based for a heap matrix-matrix product: the ADMM's
/// stage products, some of them on heap blocks).
///
/// The stage shapes of an OCP carry zero sizes (no state at stage 0 when x0 is eliminated, no input at the
/// terminal stage, no rows): Eigen's products of such fixed zero-size blocks compute nothing but form blocks of a
/// null data pointer with an offset, which is undefined behaviour (UBSan's "applying non-zero offset to null
/// pointer"). These helpers skip them instead, so every caller stays clean under the sanitizers.

#include <Eigen/Core>
#include <type_traits>

namespace legqp::detail {

/// True when X has no compile-time zero dimension.
template <class X>
inline constexpr bool kNonEmpty = (std::remove_cvref_t<X>::RowsAtCompileTime != 0 && std::remove_cvref_t<X>::ColsAtCompileTime != 0);

/// y[0..R) += s x[0..R) in chunks the vector unit takes whole (8, 4, 2, 1 doubles). Eigen vectorises a fixed
/// vector whose size is no multiple of its packet (the SRBD's 13 states) one coefficient at a time past the
/// last full packet; segments of 8 and 4 it takes as one AVX-512 and one AVX2 register.
template <int R>
inline void axpy_fixed(double s, const double* x, double* y) noexcept {
  constexpr int n8 = R / 8 * 8, n4 = (R - n8) / 4 * 4, n2 = (R - n8 - n4) / 2 * 2;
  if constexpr (n8 > 0) {
    Eigen::Map<Eigen::Matrix<double, n8, 1>>(y) += s * Eigen::Map<const Eigen::Matrix<double, n8, 1>>(x);
  }
  if constexpr (n4 > 0) {
    Eigen::Map<Eigen::Matrix<double, 4, 1>>(y + n8) += s * Eigen::Map<const Eigen::Matrix<double, 4, 1>>(x + n8);
  }
  if constexpr (n2 > 0) {
    Eigen::Map<Eigen::Matrix<double, 2, 1>>(y + n8 + n4) +=
        s * Eigen::Map<const Eigen::Matrix<double, 2, 1>>(x + n8 + n4);
  }
  if constexpr (R - n8 - n4 - n2 > 0) y[R - 1] += s * x[R - 1];
}

/// True for a fixed-size column of contiguous doubles (a column of a fixed column-major matrix, a fixed vector).
template <class X>
inline constexpr bool kFixedColumn = std::remove_cvref_t<X>::RowsAtCompileTime > 0 && std::remove_cvref_t<X>::ColsAtCompileTime == 1 &&
                                     std::remove_cvref_t<X>::InnerStrideAtCompileTime == 1 &&
                                     (std::remove_cvref_t<X>::Flags & Eigen::DirectAccessBit) != 0;

/// y += s x for columns: `axpy_fixed` where both are fixed contiguous columns, Eigen's expression otherwise.
template <class X, class Y>
inline void axpy(double s, const X& x, Y&& y) noexcept {
  if constexpr (kFixedColumn<X> && kFixedColumn<Y>) {
    constexpr int rows = std::remove_cvref_t<X>::RowsAtCompileTime;
    static_assert(rows == static_cast<int>(std::remove_cvref_t<Y>::RowsAtCompileTime), "axpy: sizes differ");
    axpy_fixed<rows>(s, x.data(), y.data());
  } else {
    y += s * x;
  }
}

/// Matrix times vector as axpys over the matrix's columns: a fixed column-major matrix with contiguous columns and
/// a fixed contiguous result. Eigen's lazy product computes the rows past the last full packet as strided dot
/// products, which on 13 rows cost as much as the rest.
template <class A, class B, class D>
inline constexpr bool kAxpyForm = std::remove_cvref_t<A>::RowsAtCompileTime > 0 && std::remove_cvref_t<A>::ColsAtCompileTime > 0 &&
                                  !std::remove_cvref_t<A>::IsRowMajor && (std::remove_cvref_t<A>::Flags & Eigen::DirectAccessBit) != 0 &&
                                  std::remove_cvref_t<A>::InnerStrideAtCompileTime == 1 && std::remove_cvref_t<B>::ColsAtCompileTime == 1 &&
                                  kFixedColumn<D>;

/// d += sign a b in axpy form (kAxpyForm); sign is +1 or -1, so the products are those of d +/-= a b.
template <class D, class A, class B>
inline void axpy_columns(double sign, D& d, const A& a, const B& b) noexcept {
  for (int k = 0; k < std::remove_cvref_t<A>::ColsAtCompileTime; ++k) axpy(sign * b[k], a.col(k), d);
}

/// d += a * b, skipped when a dimension is zero at compile time.
template <class D, class A, class B>
inline void gemm_add(D&& d, const A& a, const B& b) noexcept {
  if constexpr (kNonEmpty<D> && kNonEmpty<A> && kNonEmpty<B>) {
    if constexpr (kAxpyForm<A, B, D>) {
      axpy_columns(1.0, d, a, b);
    } else {
      d.noalias() += a.lazyProduct(b);
    }
  }
}
/// d -= a * b, skipped when a dimension is zero at compile time.
template <class D, class A, class B>
inline void gemm_sub(D&& d, const A& a, const B& b) noexcept {
  if constexpr (kNonEmpty<D> && kNonEmpty<A> && kNonEmpty<B>) {
    if constexpr (kAxpyForm<A, B, D>) {
      axpy_columns(-1.0, d, a, b);
    } else {
      d.noalias() -= a.lazyProduct(b);
    }
  }
}
/// d = a * b (zero when the inner dimension is zero).
template <class D, class A, class B>
inline void gemm_set(D&& d, const A& a, const B& b) noexcept {
  if constexpr (kNonEmpty<D> && kNonEmpty<A> && kNonEmpty<B>) {
    if constexpr (kAxpyForm<A, B, D>) {
      d.setZero();
      axpy_columns(1.0, d, a, b);
    } else {
      d.noalias() = a.lazyProduct(b);
    }
  } else if constexpr (kNonEmpty<D>) {
    d.setZero();
  }
}

/// True when X has no dynamic dimension.
template <class X>
inline constexpr bool kFixedExpr = X::RowsAtCompileTime != Eigen::Dynamic && X::ColsAtCompileTime != Eigen::Dynamic;
/// dst += lhs * rhs, any of whose sizes may be 0 (then there is nothing to add). Fixed blocks keep Eigen's fixed
/// product; a matrix-matrix product with a heap operand is coefficient-based (lazyProduct), because Eigen's GEMM
/// takes its blocking workspace from the heap for dynamic sizes. Matrix-vector products use GEMV, whose scratch
/// is on the stack.
template <class Dst, class L, class R>
inline void gemm_add_blocked(Dst&& dst, const L& lhs, const R& rhs) noexcept {
  using D = std::remove_cvref_t<Dst>;
  if constexpr (L::RowsAtCompileTime != 0 && L::ColsAtCompileTime != 0 && R::ColsAtCompileTime != 0) {
    if constexpr (R::ColsAtCompileTime == 1 || (kFixedExpr<D> && kFixedExpr<L> && kFixedExpr<R>))
      dst.noalias() += lhs * rhs;
    else
      dst.noalias() += lhs.lazyProduct(rhs);
  }
}

}  // namespace legqp::detail
