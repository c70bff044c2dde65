#pragma once
/// \file storage.hpp
/// \brief Fixed-size Eigen aliases, and the fixed-or-heap choice for large blocks.

#include <Eigen/Core>
#include <type_traits>

#include "legqp/core/config.hpp"

namespace legqp {

using Eigen::Dynamic;

/// Fixed-size column vector (size may be 0).
template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

/// Fixed-size matrix (either dimension may be 0).
template <int R, int C>
using Mat = Eigen::Matrix<double, R, C>;

/// True when an R x C block is small enough to live inside its owner.
template <int R, int C>
inline constexpr bool kFitsFixed = (R != Dynamic && C != Dynamic && R * C <= kFixedStorageMaxElements);

/// Matrix storage that is fixed-size when small and heap-allocated (once, by `allocate`) otherwise.
template <int R, int C>
using BigMat = std::conditional_t<kFitsFixed<R, C>, Mat<R, C>, Eigen::MatrixXd>;

/// Vector storage: fixed-size when small, heap-allocated once otherwise.
template <int N>
using BigVec = std::conditional_t<kFitsFixed<N, 1>, Vec<N>, Eigen::VectorXd>;

/// Integer vector storage (index maps, working-set flags): fixed-size when small, heap-allocated once otherwise.
template <int N>
using BigIntVec = std::conditional_t<kFitsFixed<N, 1>, Eigen::Matrix<int, N, 1>, Eigen::VectorXi>;

/// Sizes (and zeroes) a storage object; for fixed storage it only zeroes. Call at construction only.
template <class M>
void allocate(M& m, Eigen::Index rows, Eigen::Index cols) {
  if constexpr (M::RowsAtCompileTime == Dynamic || M::ColsAtCompileTime == Dynamic) {
    m.setZero(rows, cols);
  } else {
    LEGQP_ASSERT(rows == M::RowsAtCompileTime && cols == M::ColsAtCompileTime, "allocate: size mismatch");
    m.setZero();
  }
}

/// Vector overload of allocate.
template <class V>
void allocate(V& v, Eigen::Index n) {
  allocate(v, n, 1);
}

/// Compile-time size if known, otherwise the runtime value given.
constexpr int size_or(int compile_time, int runtime) noexcept {
  return compile_time == Dynamic ? runtime : compile_time;
}

}  // namespace legqp
