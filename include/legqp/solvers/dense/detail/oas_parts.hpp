#pragma once
/// \file oas_parts.hpp
/// \brief OnlineActiveSet's state as named parts: the problem cache (matrices and row scales), the homotopy path
/// (the data now and at the target), the working set, the iterate, the step along the current piece of the path
/// and the scratch of the KKT solves. The factorisations are in oas_factor.hpp.
///
/// Constraint "items" are numbered: [0, neq) equality rows, [neq, neq + nin) inequality rows, then the nv bounds.
/// Vectors are sized once, by `allocate_for`, in the solver's constructor.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/kernels/cholesky.hpp"

namespace legqp::detail::oas {

/// Status of an item: not in the working set, active at its upper or lower side, or an equality-type item held
/// at its value.
inline constexpr int kInactive = 0, kUpper = 1, kLower = -1, kFixed = 2;

/// Compile-time number of items (rows and bounds), Dynamic when any size is.
constexpr int items_size(int nv, int neq, int nin) noexcept {
  return (nv == Dynamic || neq == Dynamic || nin == Dynamic) ? Dynamic : nv + neq + nin;
}

/// \brief The problem cache: the matrices of the QP being solved (compared with the next QP's for a hot start), the
/// 1-norm of each item's row, and the row accessors that treat a bound as a unit row.
template <int NV, int NEQ, int NIN>
struct ProblemCache {
  static constexpr int NM = items_size(NV, NEQ, NIN);
  // With NEQ or NIN fixed at 0, A or C is a zero-size fixed Eigen matrix whose row() is an ill-formed static assert
  // even on a branch that never runs: the row accessors below test these with `if constexpr` first.
  static constexpr bool kHasEq = NEQ != 0, kHasIneq = NIN != 0;

  int n = 0, neq = 0, nin = 0;  ///< variables, equality rows, inequality rows
  int m = 0;                    ///< items: neq + nin + n
  BigMat<NV, NV> H;             ///< Hessian
  BigMat<NEQ, NV> A;            ///< equality rows
  BigMat<NIN, NV> C;            ///< inequality rows
  BigVec<NM> row_norm;          ///< |r_i|_1 of each item (1 for a bound): the scale of its LI and ratio tests
  BigMat<NV, NV> convexity_work;  ///< H + delta I, overwritten by the whole-H convexity test

  /// Sizes every member (the only allocation).
  void allocate_for(int nv, int ne, int ni) {
    n = nv;
    neq = ne;
    nin = ni;
    m = neq + nin + n;
    allocate(H, n, n);
    allocate(A, neq, n);
    allocate(C, nin, n);
    allocate(convexity_work, n, n);
    allocate(row_norm, m);
  }

  /// True when `qp` has the cached matrices.
  template <class Problem>
  [[nodiscard]] bool same_matrices(const Problem& qp) const noexcept {
    return H == qp.H && A == qp.A && C == qp.C;
  }
  /// Caches the matrices of `qp` and their row norms.
  template <class Problem>
  void load(const Problem& qp) noexcept {
    H = qp.H;
    A = qp.A;
    C = qp.C;
    for (int i = 0; i < m; ++i) row_norm[i] = row_l1_norm(i);
  }

  /// True when item i is a variable bound.
  [[nodiscard]] bool is_bound(int i) const noexcept { return i >= neq + nin; }
  /// Lower and upper side of item i in the problem as given (l == u for equality rows).
  template <class Problem>
  void item_bounds(const Problem& qp, int i, double& l, double& u) const noexcept {
    if (i < neq) {
      l = u = qp.b[i];
    } else if (i < neq + nin) {
      l = qp.lg[i - neq];
      u = qp.ug[i - neq];
    } else {
      l = qp.lb[i - neq - nin];
      u = qp.ub[i - neq - nin];
    }
  }
  /// r_i' v.
  template <class V>
  [[nodiscard]] double row_dot(int i, const V& v) const noexcept {
    if constexpr (kHasEq) {
      if (i < neq) return A.row(i).dot(v);
    }
    if constexpr (kHasIneq) {
      if (i < neq + nin) return C.row(i - neq).dot(v);
    }
    return v[i - neq - nin];
  }
  /// out += a r_i.
  template <class V>
  void row_axpy(int i, double a, V& out) const noexcept {
    if constexpr (kHasEq) {
      if (i < neq) {
        out += a * A.row(i).transpose();
        return;
      }
    }
    if constexpr (kHasIneq) {
      if (i < neq + nin) {
        out += a * C.row(i - neq).transpose();
        return;
      }
    }
    out[i - neq - nin] += a;
  }
  /// |r_i|_1.
  [[nodiscard]] double row_l1_norm(int i) const noexcept {
    if constexpr (kHasEq) {
      if (i < neq) return A.row(i).template lpNorm<1>();
    }
    if constexpr (kHasIneq) {
      if (i < neq + nin) return C.row(i - neq).template lpNorm<1>();
    }
    return 1.0;
  }
  /// All rows r_i' v into `out`.
  void all_rows(const BigVec<NV>& v, BigVec<NM>& out) const noexcept {
    if constexpr (kHasEq) {
      if (neq > 0) out.head(neq).noalias() = A * v;
    }
    if constexpr (kHasIneq) {
      if (nin > 0) out.segment(neq, nin).noalias() = C * v;
    }
    out.tail(n) = v;
  }
  /// True when item i's lower side is infinite in `qp` (a far bound stands for it).
  template <class Problem>
  [[nodiscard]] bool lower_is_far(const Problem& qp, int i) const noexcept {
    if (i < neq) return false;
    return i < neq + nin ? !finite_lower(qp.lg[i - neq]) : !finite_lower(qp.lb[i - neq - nin]);
  }
  /// True when item i's upper side is infinite in `qp`.
  template <class Problem>
  [[nodiscard]] bool upper_is_far(const Problem& qp, int i) const noexcept {
    if (i < neq) return false;
    return i < neq + nin ? !finite_upper(qp.ug[i - neq]) : !finite_upper(qp.ub[i - neq - nin]);
  }

  /// Whole-H convexity test, once per new H: Cholesky of H + delta I (delta = 1e-10 max(1, max |H_ii|)); a pivot
  /// below -eps_nzc * scale is negative curvature. The homotopy tests curvature only on the null space of its
  /// working set, so without this an indefinite H whose solution sits at a vertex came back solved.
  bool hessian_convex(double eps_nzc) noexcept {
    if (n == 0) return true;
    convexity_work = H;
    return cholesky_semidefinite_test(convexity_work, n, 1e-10, eps_nzc, 1e-14) != CholResult::kIndefinite;
  }
};

/// \brief The homotopy path's data: gradient and item bounds now (the point on the line reached so far) and at the
/// target (the QP asked for, infinite sides replaced by far bounds), with the far bound in use.
template <int NV, int NM>
struct Path {
  BigVec<NV> g;                   ///< gradient now
  BigVec<NV> g_target;            ///< gradient at the target
  BigVec<NM> lower, upper;        ///< item bounds now (lower == upper for an item held at its value)
  BigVec<NM> lower_target, upper_target;  ///< item bounds at the target
  BigIntVec<NM> equality_type;    ///< 1 where the target's sides are equal (equality rows, lg = ug, fixed variables)
  double far_bound = kInf;        ///< stands for an infinite side (kInf without far bounds)
  double far_bound_used = 0.0;    ///< largest finite far bound of this path: a hot start starts from it

  /// Sizes every member (the only allocation).
  void allocate_for(int n, int m) {
    allocate(g, n);
    allocate(g_target, n);
    for (auto* v : {&lower, &upper, &lower_target, &upper_target}) allocate(*v, m);
    allocate(equality_type, m);
  }

  /// Target data of the QP (with far bounds for infinite sides) and the equality-type flags.
  template <class Cache, class Problem>
  void set_targets(const Cache& problem, const Problem& qp, const BigVec<NV>& gradient) noexcept {
    g_target = gradient;
    for (int i = 0; i < problem.m; ++i) {
      double l, u;
      problem.item_bounds(qp, i, l, u);
      equality_type[i] = (l == u) ? 1 : 0;
      lower_target[i] = finite_lower(l) ? l : -far_bound;
      upper_target[i] = finite_upper(u) ? u : far_bound;
    }
    if (std::isfinite(far_bound)) far_bound_used = far_bound;
  }
  /// Moves the data a fraction t of the way to the target (infinite sides stay).
  void advance(double t, const BigVec<NV>& dg) noexcept {
    g += t * dg;
    for (int i = 0; i < lower.size(); ++i) {
      if (std::isfinite(lower_target[i])) lower[i] += t * (lower_target[i] - lower[i]);
      if (std::isfinite(upper_target[i])) upper[i] += t * (upper_target[i] - upper[i]);
    }
  }
  /// The data reach the target.
  void arrive() noexcept {
    g = g_target;
    lower = lower_target;
    upper = upper_target;
  }
  /// Relative distance of the current data to the target (qpOASES's homotopy length).
  [[nodiscard]] double homotopy_length() const noexcept {
    double len = 0.0;
    for (int i = 0; i < g.size(); ++i)
      len = std::max(len, std::abs(g_target[i] - g[i]) / std::max(1.0, std::abs(g_target[i])));
    for (int i = 0; i < lower.size(); ++i) {
      if (std::isfinite(lower_target[i]))
        len = std::max(len, std::abs(lower_target[i] - lower[i]) / std::max(1.0, std::abs(lower_target[i])));
      if (std::isfinite(upper_target[i]))
        len = std::max(len, std::abs(upper_target[i] - upper[i]) / std::max(1.0, std::abs(upper_target[i])));
    }
    return len;
  }
};

/// \brief The working set W: each item's status and the active items in the order of their rows in the factors.
template <int NV, int NM>
struct WorkingSet {
  BigIntVec<NM> status;  ///< kInactive, kUpper, kLower or kFixed per item
  BigIntVec<NV> active;  ///< item of each working-set position [0, size)
  int size = 0;          ///< active items (rows of T)

  /// Sizes every member (the only allocation).
  void allocate_for(int n, int m) {
    allocate(status, m);
    allocate(active, n);
  }
  /// Active bound value of working-set position j in the data (l, u): the side its status names.
  [[nodiscard]] double active_value(int j, const BigVec<NM>& l, const BigVec<NM>& u) const noexcept {
    const int i = active[j];
    return status[i] == kUpper ? u[i] : l[i];
  }
  /// Multipliers of the active sides with the right sign (>= 0 upper, <= 0 lower).
  void clip_multipliers(BigVec<NV>& lam) const noexcept {
    for (int j = 0; j < size; ++j) {
      const int i = active[j];
      if (status[i] == kUpper) lam[j] = std::max(lam[j], 0.0);
      if (status[i] == kLower) lam[j] = std::min(lam[j], 0.0);
    }
  }
};

/// \brief The primal-dual iterate on the path.
template <int NV>
struct Iterate {
  BigVec<NV> x;       ///< primal point
  BigVec<NV> lam;     ///< multiplier of each working-set position (> 0 at an upper side, < 0 at a lower one)
  BigVec<NV> x_prev;  ///< centre of a proximal re-solve (the point before it)

  /// Sizes every member (the only allocation).
  void allocate_for(int n) {
    for (auto* v : {&x, &lam, &x_prev}) allocate(*v, n);
  }
};

/// \brief The step along the current piece of the path (working set fixed) and the rows it is tested against.
template <int NV, int NM>
struct Step {
  BigVec<NV> dx;       ///< primal direction for the whole remaining data change
  BigVec<NV> dlam;     ///< multiplier direction per working-set position
  BigVec<NV> dg;       ///< remaining gradient change (target - now)
  BigVec<NV> db;       ///< right-hand side of the active rows: remaining change of their bounds, or their values
  BigVec<NM> rows_x;   ///< r_i' x for every item
  BigVec<NM> rows_dx;  ///< r_i' dx for every item

  /// Sizes every member (the only allocation).
  void allocate_for(int n, int m) {
    for (auto* v : {&dx, &dlam, &dg, &db}) allocate(*v, n);
    allocate(rows_x, m);
    allocate(rows_dx, m);
  }
};

/// Counters of one solve.
struct Progress {
  int iterations = 0;      ///< working-set changes so far
  int max_iterations = 0;  ///< limit on them (settings' max_iter, or its default)
  int zero_steps = 0;      ///< consecutive steps of (almost) zero length: a degenerate point
};

}  // namespace legqp::detail::oas
