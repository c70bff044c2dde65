#pragma once
/// \file dense_qp.hpp
/// \brief The dense QP and its solution.
///
/// \f[ \min_x \tfrac12 x^\top H x + g^\top x \quad \text{s.t.}\quad A x = b,\;
///     \underline g \le C x \le \overline g,\; \underline x \le x \le \overline x \f]
/// Sizes are template parameters; any of them may be `Eigen::Dynamic`, in which case the runtime size is
/// given to the constructor. Blocks over `kFixedStorageMaxElements` live on the heap, allocated once there.
/// An absent bound side is +-infinity (any magnitude >= `kInfBound`).

#include <Eigen/Core>

#include "legqp/core/numeric.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/qp/kkt.hpp"

namespace legqp {

/// \brief Dense QP data with n variables, neq equality rows and nin two-sided inequality rows.
/// \tparam NV variables, \tparam NEQ equality rows, \tparam NIN inequality rows (each may be Dynamic).
template <int NV, int NEQ, int NIN>
struct DenseQp {
  static constexpr int kNv = NV, kNeq = NEQ, kNin = NIN;
  BigMat<NV, NV> H;     ///< Hessian (symmetric)
  BigVec<NV> g;         ///< gradient
  BigMat<NEQ, NV> A;    ///< equality rows
  BigVec<NEQ> b;
  BigMat<NIN, NV> C;    ///< inequality rows
  BigVec<NIN> lg, ug;
  BigVec<NV> lb, ub;    ///< variable bounds

  /// Sizes default to the compile-time ones; Dynamic sizes must be given.
  explicit DenseQp(int nv = (NV == Dynamic ? 0 : NV), int neq = (NEQ == Dynamic ? 0 : NEQ),
                   int nin = (NIN == Dynamic ? 0 : NIN)) {
    allocate(H, nv, nv);
    allocate(g, nv);
    allocate(A, neq, nv);
    allocate(b, neq);
    allocate(C, nin, nv);
    allocate(lg, nin);
    allocate(ug, nin);
    allocate(lb, nv);
    allocate(ub, nv);
    lg.setConstant(-kInf);
    ug.setConstant(kInf);
    lb.setConstant(-kInf);
    ub.setConstant(kInf);
  }
  [[nodiscard]] int nv() const noexcept { return static_cast<int>(g.size()); }
  [[nodiscard]] int neq() const noexcept { return static_cast<int>(b.size()); }
  [[nodiscard]] int nin() const noexcept { return static_cast<int>(lg.size()); }
};

/// \brief Solution of a DenseQp. Stationarity: H x + g + A'y + C'(lam_ug - lam_lg) + (lam_ub - lam_lb) = 0.
template <int NV, int NEQ, int NIN>
struct DenseSolution {
  BigVec<NV> x;
  BigVec<NEQ> y;                 ///< equality multipliers (free sign)
  BigVec<NIN> lam_lg, lam_ug;    ///< >= 0
  BigVec<NV> lam_lb, lam_ub;     ///< >= 0

  explicit DenseSolution(int nv = (NV == Dynamic ? 0 : NV), int neq = (NEQ == Dynamic ? 0 : NEQ),
                         int nin = (NIN == Dynamic ? 0 : NIN)) {
    allocate(x, nv);
    allocate(y, neq);
    allocate(lam_lg, nin);
    allocate(lam_ug, nin);
    allocate(lam_lb, nv);
    allocate(lam_ub, nv);
  }
  /// Solution sized for a problem.
  template <class Qp>
  static DenseSolution for_problem(const Qp& qp) {
    return DenseSolution(qp.nv(), qp.neq(), qp.nin());
  }
  [[nodiscard]] bool all_finite() const noexcept {
    return legqp::all_finite(x) && legqp::all_finite(y) && legqp::all_finite(lam_lg) && legqp::all_finite(lam_ug) &&
           legqp::all_finite(lam_lb) && legqp::all_finite(lam_ub);
  }
};

/// Objective 1/2 x'Hx + g'x.
template <int NV, int NEQ, int NIN, class Derived>
double objective(const DenseQp<NV, NEQ, NIN>& qp, const Eigen::MatrixBase<Derived>& x) noexcept {
  double quad = 0.0;
  for (Eigen::Index j = 0; j < x.size(); ++j) quad += x[j] * qp.H.col(j).dot(x);
  return 0.5 * quad + qp.g.dot(x);
}

/// True when every block of `qp` and `sol` has the sizes of a problem with n variables, neq equality rows and nin
/// inequality rows (a caller's mismatch must not reach a solver's loops).
template <int NV, int NEQ, int NIN>
bool sizes_match(const DenseQp<NV, NEQ, NIN>& qp, const DenseSolution<NV, NEQ, NIN>& sol, Eigen::Index n,
                 Eigen::Index neq, Eigen::Index nin) noexcept {
  return qp.H.rows() == n && qp.H.cols() == n && qp.g.size() == n && qp.A.rows() == neq && qp.A.cols() == n &&
         qp.b.size() == neq && qp.C.rows() == nin && qp.C.cols() == n && qp.lg.size() == nin &&
         qp.ug.size() == nin && qp.lb.size() == n && qp.ub.size() == n && sol.x.size() == n && sol.y.size() == neq &&
         sol.lam_lg.size() == nin && sol.lam_ug.size() == nin && sol.lam_lb.size() == n && sol.lam_ub.size() == n;
}

/// \brief Checks a dense QP's data: finite H, g, A, b, C; ordered, NaN-free bounds; H square and symmetric to 1e-9
/// relative. Returns the first kind of defect found, `DataCheck::kValid` when there is none. With a `ProblemChange`,
/// the matrices declared unchanged are not read again (they passed an earlier solve's check).
template <int NV, int NEQ, int NIN>
DataCheck validate(const DenseQp<NV, NEQ, NIN>& qp, ProblemChange change = ProblemChange::everything()) noexcept {
  if (!all_finite(qp.g) || !all_finite(qp.b)) return DataCheck::kNotFinite;
  if (change.hessian && !all_finite(qp.H)) return DataCheck::kNotFinite;
  if (change.matrices && (!all_finite(qp.A) || !all_finite(qp.C))) return DataCheck::kNotFinite;
  if (!bounds_ordered(qp.lg, qp.ug) || !bounds_ordered(qp.lb, qp.ub)) return DataCheck::kBadBounds;
  for (int i = 0; i < qp.nin(); ++i)
    if (qp.lg[i] >= kInfBound || qp.ug[i] <= -kInfBound) return DataCheck::kBadBounds;
  for (int i = 0; i < qp.nv(); ++i)
    if (qp.lb[i] >= kInfBound || qp.ub[i] <= -kInfBound) return DataCheck::kBadBounds;
  if (!change.hessian) return DataCheck::kValid;
  if (qp.H.rows() != qp.nv() || qp.H.cols() != qp.nv()) return DataCheck::kBadShape;
  const double scale = 1.0 + (qp.nv() > 0 ? qp.H.cwiseAbs().maxCoeff() : 0.0);  // maxCoeff of an empty H asserts
  for (int j = 0; j < qp.nv(); ++j)
    for (int i = 0; i < j; ++i)
      if (std::abs(qp.H(i, j) - qp.H(j, i)) > 1e-9 * scale) return DataCheck::kNotSymmetric;
  return DataCheck::kValid;
}

/// \brief Scratch vectors of `kkt_residual` for a dense QP, sized once, so that solvers can judge their own result
/// inside `solve()` without touching the heap at any size.
template <int NV, int NEQ, int NIN>
struct DenseKktWorkspace {
  BigVec<NV> grad;
  BigVec<NEQ> eq;
  BigVec<NIN> cx, dlam;
  explicit DenseKktWorkspace(int nv = (NV == Dynamic ? 0 : NV), int neq = (NEQ == Dynamic ? 0 : NEQ),
                             int nin = (NIN == Dynamic ? 0 : NIN)) {
    allocate(grad, nv);
    allocate(eq, neq);
    allocate(cx, nin);
    allocate(dlam, nin);
  }
};

/// KKT residual of a dense solution (same measures as the OCP version), in the caller's workspace: no allocation.
///
/// One pass over each matrix, column by column (they are column-major): column j gives grad_j its dot products
/// with x (H symmetric, so H'x = Hx), y and the row multipliers, and adds x_j times itself to Ax and Cx. Solvers
/// run this at the end of every solve, where reading C three times cost as much as a warm DAQP-class solve.
template <int NV, int NEQ, int NIN>
KktResidual kkt_residual(const DenseQp<NV, NEQ, NIN>& qp, const DenseSolution<NV, NEQ, NIN>& sol,
                         DenseKktWorkspace<NV, NEQ, NIN>& w) noexcept {
  KktResidual res;
  // Zero-size fixed blocks are kept out at compile time (their columns would offset a null pointer).
  constexpr bool kEq = NEQ != 0, kIn = NIN != 0;
  const Eigen::Index n = qp.nv();
  const bool eq = kEq && qp.neq() > 0, in = kIn && qp.nin() > 0;
  if constexpr (kEq) {
    if (eq) w.eq.setZero();
  }
  if constexpr (kIn) {
    if (in) {
      w.cx.setZero();
      w.dlam = sol.lam_ug - sol.lam_lg;
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    double gj = qp.g[j] + sol.lam_ub[j] - sol.lam_lb[j] + qp.H.col(j).dot(sol.x);
    if constexpr (kEq) {
      if (eq) {
        gj += qp.A.col(j).dot(sol.y);
        w.eq += sol.x[j] * qp.A.col(j);
      }
    }
    if constexpr (kIn) {
      if (in) {
        gj += qp.C.col(j).dot(w.dlam);
        w.cx += sol.x[j] * qp.C.col(j);
      }
    }
    w.grad[j] = gj;
  }
  res.stat = n > 0 ? detail::nan_to_inf(w.grad.template lpNorm<Eigen::Infinity>()) : 0.0;
  if constexpr (kEq) {
    if (eq) {
      w.eq -= qp.b;
      res.eq = detail::nan_to_inf(w.eq.template lpNorm<Eigen::Infinity>());
    }
  }
  if constexpr (kIn) {
    if (in) detail::accumulate_bounds(w.cx, qp.lg, qp.ug, sol.lam_lg, sol.lam_ug, res);
  }
  detail::accumulate_bounds(sol.x, qp.lb, qp.ub, sol.lam_lb, sol.lam_ub, res);
  return res;
}

/// KKT residual of a dense solution. Allocates its scratch for heap-sized problems; solvers use the workspace form.
template <int NV, int NEQ, int NIN>
KktResidual kkt_residual(const DenseQp<NV, NEQ, NIN>& qp, const DenseSolution<NV, NEQ, NIN>& sol) {
  DenseKktWorkspace<NV, NEQ, NIN> w(qp.nv(), qp.neq(), qp.nin());
  return kkt_residual(qp, sol, w);
}

}  // namespace legqp
