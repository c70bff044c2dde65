#pragma once
/// \file numeric.hpp
/// \brief Small numeric helpers shared by problems and solvers: infinity handling, finiteness checks.

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace legqp {

/// The value legqp uses for an absent bound side.
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// The one limit for infinity: a bound at or beyond this magnitude is an absent side, in the solvers, the dense
/// file formats and their readers (qpOASES' INFTY and the Maros-Meszaros format use the same 1e20). The reference
/// OCP JSON format marks absent sides with +-1e9 instead; its reader (`io::kOcpFileInfinity`) turns those into
/// +-infinity when it reads them.
inline constexpr double kInfBound = 1e20;

/// True when a lower bound value is a real constraint.
constexpr bool finite_lower(double l) noexcept { return l > -kInfBound; }
/// True when an upper bound value is a real constraint.
constexpr bool finite_upper(double u) noexcept { return u < kInfBound; }

namespace detail {
/// The coefficients of m as one array without gaps (column after column), or nullptr where they are not stored so.
template <class Derived>
const double* contiguous_data(const Eigen::DenseBase<Derived>& m) noexcept {
  if constexpr ((Derived::Flags & Eigen::DirectAccessBit) != 0) {
    const Derived& d = m.derived();
    if (d.size() > 0 && d.innerStride() == 1 && (d.outerStride() == d.innerSize() || d.outerSize() <= 1))
      return d.data();
  }
  return nullptr;
}
}  // namespace detail

/// True when every coefficient is finite (no NaN, no Inf). Empty objects are finite.
/// Contiguous storage is read in one branch-free pass (|x| <= DBL_MAX fails exactly for NaN and Inf; OR-ing the
/// failures is work the compiler vectorises): every solve validates all its data, and a branch per coefficient
/// made that 7 % of a warm MPC solve. Other expressions take the plain loop.
template <class Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) noexcept {
  constexpr double kMax = std::numeric_limits<double>::max();
  if (const double* p = detail::contiguous_data(m)) {
    bool bad = false;
    for (Eigen::Index i = 0; i < m.size(); ++i) bad |= !(std::abs(p[i]) <= kMax);
    return !bad;
  }
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!(std::abs(m.coeff(i, j)) <= kMax)) return false;
  return true;
}

/// True when a and b have the same shape and equal coefficients (NaN equals nothing), in one branch-free pass
/// over contiguous storage: a warm start compares every Hessian block with the one it last probed.
template <class DA, class DB>
bool same_values(const Eigen::DenseBase<DA>& a, const Eigen::DenseBase<DB>& b) noexcept {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  const double* p = detail::contiguous_data(a);
  const double* q = detail::contiguous_data(b);
  if (p != nullptr && q != nullptr) {
    bool differ = false;
    for (Eigen::Index i = 0; i < a.size(); ++i) differ |= p[i] != q[i];
    return !differ;
  }
  return (a.derived().array() == b.derived().array()).all();
}

/// True when no coefficient is NaN (infinite bounds are allowed).
template <class Derived>
bool no_nan(const Eigen::DenseBase<Derived>& m) noexcept {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (std::isnan(m(i, j))) return false;
  return true;
}

/// True when bounds are ordered (l <= u componentwise, NaN-free).
template <class DL, class DU>
bool bounds_ordered(const Eigen::DenseBase<DL>& l, const Eigen::DenseBase<DU>& u) noexcept {
  for (Eigen::Index i = 0; i < l.size(); ++i)
    if (!(l(i) <= u(i))) return false;
  return true;
}

}  // namespace legqp
