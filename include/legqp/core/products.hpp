#pragma once
/// \file products.hpp
/// \brief Matrix products that vanish at compile time when a dimension is zero.
///
/// The stage shapes of an OCP carry zero sizes (no state at stage 0 when x0 is eliminated, no input at the
/// terminal stage, no rows): Eigen's products of such fixed zero-size blocks compute nothing but form blocks of a
/// null data pointer with an offset, which is undefined behaviour (UBSan's "applying non-zero offset to null
/// pointer"). These helpers skip them instead, so every caller stays clean under the sanitizers.

#include <Eigen/Core>
#include <type_traits>

namespace legqp::detail {

template <class T>
using Bare = std::remove_cv_t<std::remove_reference_t<T>>;

/// True when X has no compile-time zero dimension.
template <class X>
inline constexpr bool kNonEmpty = (Bare<X>::RowsAtCompileTime != 0 && Bare<X>::ColsAtCompileTime != 0);

/// d += a * b, skipped when a dimension is zero at compile time.
template <class D, class A, class B>
inline void gemm_add(D&& d, const A& a, const B& b) noexcept {
  if constexpr (kNonEmpty<D> && kNonEmpty<A> && kNonEmpty<B>) d.noalias() += a.lazyProduct(b);
}
/// d -= a * b, skipped when a dimension is zero at compile time.
template <class D, class A, class B>
inline void gemm_sub(D&& d, const A& a, const B& b) noexcept {
  if constexpr (kNonEmpty<D> && kNonEmpty<A> && kNonEmpty<B>) d.noalias() -= a.lazyProduct(b);
}
/// d = a * b (zero when the inner dimension is zero).
template <class D, class A, class B>
inline void gemm_set(D&& d, const A& a, const B& b) noexcept {
  if constexpr (kNonEmpty<D> && kNonEmpty<A> && kNonEmpty<B>) {
    d.noalias() = a.lazyProduct(b);
  } else if constexpr (kNonEmpty<D>) {
    d.setZero();
  }
}

}  // namespace legqp::detail
