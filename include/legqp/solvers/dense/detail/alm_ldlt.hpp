#pragma once
/// \file alm_ldlt.hpp
/// \brief In-place LDL^T of the leading d x d block of a preallocated buffer, without pivoting.
///
/// The proximal ALM's Newton matrices are quasi-definite ([K11, B'; B, -M] with K11 > 0, M > 0 diagonal), which
/// have an LDL^T for every symmetric ordering, so no pivoting is needed. Working on a leading block of storage
/// sized once lets the active rows change from one factorisation to the next without allocating.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace legqp::detail {

/// \brief Factorises and solves with the leading block of `L` (lower triangle read, overwritten by the unit factor).
/// `n_pos` leading pivots must be positive, the rest negative; a pivot of the wrong sign or too small in magnitude is
/// replaced by +-`min_pivot` and counted (the caller's iterative refinement then repairs the direction).
template <class MatT, class VecT>
int ldlt_quasidefinite(MatT& L, VecT& D, VecT& work, int d, int n_pos, double min_pivot) noexcept {
  int bumped = 0;
  for (int j = 0; j < d; ++j) {
    for (int k = 0; k < j; ++k) work[k] = L(j, k) * D[k];
    double djj = L(j, j);
    if (j > 0) djj -= L.row(j).head(j).dot(work.head(j));
    if (j < n_pos) {
      if (!(djj > min_pivot)) {
        djj = min_pivot;
        ++bumped;
      }
    } else if (!(djj < -min_pivot)) {
      djj = -min_pivot;
      ++bumped;
    }
    D[j] = djj;
    const int rest = d - j - 1;
    if (rest > 0) {
      if (j > 0) L.col(j).segment(j + 1, rest).noalias() -= L.block(j + 1, 0, rest, j) * work.head(j);
      L.col(j).segment(j + 1, rest) /= djj;
    }
  }
  return bumped;
}

/// Solves (L D L') v = b in place on the first d entries of `b`.
template <class MatT, class VecD, class VecB>
void ldlt_solve_in_place(const MatT& L, const VecD& D, VecB& b, int d) noexcept {
  for (int j = 0; j < d; ++j) {
    const int rest = d - j - 1;
    if (rest > 0) b.segment(j + 1, rest) -= b[j] * L.col(j).segment(j + 1, rest);
  }
  for (int j = 0; j < d; ++j) b[j] /= D[j];
  for (int j = d - 1; j >= 0; --j) {
    const int rest = d - j - 1;
    if (rest > 0) b[j] -= L.col(j).segment(j + 1, rest).dot(b.segment(j + 1, rest));
  }
}

}  // namespace legqp::detail
