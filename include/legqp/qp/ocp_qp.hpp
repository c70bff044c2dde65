#pragma once
/// \file ocp_qp.hpp
/// \brief The stage-wise optimal-control QP (HPIPM's OCP QP) and its solution.
///
/// \f[
///   \min \sum_{k=0}^{N} \tfrac12 u_k^\top R_k u_k + u_k^\top S_k x_k + \tfrac12 x_k^\top Q_k x_k + r_k^\top u_k + q_k^\top x_k
/// \f]
/// subject to \f$x_{k+1} = A_k x_k + B_k u_k + b_k\f$, \f$\underline u_k \le u_k[\mathrm{idxbu}_k] \le \overline u_k\f$,
/// \f$\underline x_k \le x_k[\mathrm{idxbx}_k] \le \overline x_k\f$, \f$\underline g_k \le C_k x_k + D_k u_k \le \overline g_k\f$,
/// with the initial state \f$x_0\f$ given (data, not a variable; it may have size 0 when eliminated into b_0).
/// An absent bound side is +-infinity (any magnitude >= `kInfBound`).

#include <Eigen/Core>
#include <array>

#include "legqp/core/numeric.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/qp/ocp_layout.hpp"

namespace legqp {

/// \brief Data of one stage of shape `Shape`.
template <class Shape>
struct OcpStage {
  static constexpr int nx = Shape::nx, nu = Shape::nu, nbx = Shape::nbx, nbu = Shape::nbu, ng = Shape::ng,
                       nx_next = Shape::nx_next;
  using shape = Shape;
  BigMat<nx_next, nx> A;                          ///< dynamics, nx_next x nx
  BigMat<nx_next, nu> B;                          ///< dynamics, nx_next x nu
  Vec<nx_next> b = Vec<nx_next>::Zero();          ///< dynamics offset
  BigMat<nx, nx> Q;                               ///< state Hessian
  BigMat<nu, nx> S;                               ///< cross term u'S x
  BigMat<nu, nu> R;                               ///< input Hessian
  Vec<nx> q = Vec<nx>::Zero();                    ///< state gradient
  Vec<nu> r = Vec<nu>::Zero();                    ///< input gradient
  std::array<int, nbu> idxbu{};                   ///< boxed input components
  Vec<nbu> lbu = Vec<nbu>::Constant(-kInf);
  Vec<nbu> ubu = Vec<nbu>::Constant(kInf);
  std::array<int, nbx> idxbx{};                   ///< boxed state components
  Vec<nbx> lbx = Vec<nbx>::Constant(-kInf);
  Vec<nbx> ubx = Vec<nbx>::Constant(kInf);
  BigMat<ng, nx> C;                               ///< general constraints on x
  BigMat<ng, nu> D;                               ///< general constraints on u
  Vec<ng> lg = Vec<ng>::Constant(-kInf);
  Vec<ng> ug = Vec<ng>::Constant(kInf);

  // Condensed stages can exceed Eigen's fixed-size limit: such blocks are BigMat, sized here once.
  OcpStage() {
    allocate(A, nx_next, nx);
    allocate(B, nx_next, nu);
    allocate(Q, nx, nx);
    allocate(S, nu, nx);
    allocate(R, nu, nu);
    allocate(C, ng, nx);
    allocate(D, ng, nu);
    for (int i = 0; i < nbu; ++i) idxbu[i] = i;
    for (int i = 0; i < nbx; ++i) idxbx[i] = i;
  }
};

/// \brief An OCP QP over a compile-time layout. Plain data: fill it, then hand it to a solver.
///
/// \par Allocation
/// at construction only: blocks within Eigen's fixed-size limit live in the object, larger ones (a condensed
/// stage, e.g. N = 20 at Np = 1: 240 inputs) are heap blocks sized once (`BigMat`). Nothing after that. Large
/// horizons make the object large: keep it as a member or on the heap.
template <class Layout>
struct OcpQp {
  using layout = Layout;
  static constexpr int N = Layout::N;
  static constexpr int nx0 = Layout::template shape<0>::nx;
  StageArray<Layout, OcpStage> stages;
  Vec<nx0> x0 = Vec<nx0>::Zero();  ///< the given initial state

  template <int K>
  auto& stage() noexcept { return stages.template stage<K>(); }
  template <int K>
  const auto& stage() const noexcept { return stages.template stage<K>(); }
};

/// \brief Primal-dual values of one stage.
///
/// Sign convention (HPIPM's): stationarity of stage k reads
/// `H_k z_k + g_k + [B_k A_k]' pi_k - [0; pi_{k-1}] + J_k'(lam_ub - lam_lb) + [D_k C_k]'(lam_ug - lam_lg) = 0`,
/// all lam >= 0.
template <class Shape>
struct OcpStageSolution {
  static constexpr int nx = Shape::nx, nu = Shape::nu, nbx = Shape::nbx, nbu = Shape::nbu, ng = Shape::ng,
                       nx_next = Shape::nx_next;
  Vec<nu> u = Vec<nu>::Zero();
  Vec<nx> x = Vec<nx>::Zero();
  Vec<nx_next> pi = Vec<nx_next>::Zero();  ///< multiplier of x_{k+1} = A x + B u + b
  Vec<nbu> lam_lbu = Vec<nbu>::Zero();
  Vec<nbu> lam_ubu = Vec<nbu>::Zero();
  Vec<nbx> lam_lbx = Vec<nbx>::Zero();
  Vec<nbx> lam_ubx = Vec<nbx>::Zero();
  Vec<ng> lam_lg = Vec<ng>::Zero();
  Vec<ng> lam_ug = Vec<ng>::Zero();
};

/// \brief Solution of an OcpQp: per-stage primal variables (x_0 is a copy of the given state) and multipliers.
template <class Layout>
struct OcpSolution {
  using layout = Layout;
  StageArray<Layout, OcpStageSolution> stages;

  template <int K>
  auto& stage() noexcept { return stages.template stage<K>(); }
  template <int K>
  const auto& stage() const noexcept { return stages.template stage<K>(); }

  /// True when no entry is NaN or Inf.
  [[nodiscard]] bool all_finite() const noexcept {
    bool ok = true;
    for_each_stage(
        [&](int, const auto& s) {
          ok = ok && legqp::all_finite(s.u) && legqp::all_finite(s.x) && legqp::all_finite(s.pi) &&
               legqp::all_finite(s.lam_lbu) && legqp::all_finite(s.lam_ubu) && legqp::all_finite(s.lam_lbx) &&
               legqp::all_finite(s.lam_ubx) && legqp::all_finite(s.lam_lg) && legqp::all_finite(s.lam_ug);
        },
        stages);
    return ok;
  }
};

/// Objective of the OCP QP at the primal point of `sol` (all stages, x_0 terms included).
template <class Layout>
double objective(const OcpQp<Layout>& qp, const OcpSolution<Layout>& sol) noexcept {
  double f = 0.0;
  for_each_stage(
      [&](int, const auto& st, const auto& s) {
        // Lazy products: blocks over the fixed-size limit are heap matrices, and a plain product with one would
        // take a heap temporary (objective() is called inside solvers' solve()). Zero-size terms are skipped at
        // compile time (Eigen's blocks of a zero-size fixed matrix offset a null pointer).
        using St = std::remove_cv_t<std::remove_reference_t<decltype(st)>>;
        if constexpr (St::nu > 0) f += 0.5 * s.u.dot(st.R.lazyProduct(s.u)) + st.r.dot(s.u);
        if constexpr (St::nu > 0 && St::nx > 0) f += s.u.dot(st.S.lazyProduct(s.x));
        if constexpr (St::nx > 0) f += 0.5 * s.x.dot(st.Q.lazyProduct(s.x)) + st.q.dot(s.x);
      },
      qp.stages, sol.stages);
  return f;
}

/// \brief Checks the data of an OCP QP: finite matrices and gradients, ordered bounds without NaN, indices in range.
///
/// Returns the first kind of defect found, `DataCheck::kValid` when there is none. Convexity is the solver's to
/// check (it has the factorisation at hand). With a `ProblemChange`, only the vectors and the parts declared
/// changed are checked (the rest passed the check of an earlier solve).
template <class Layout>
DataCheck validate(const OcpQp<Layout>& qp, ProblemChange change = ProblemChange::everything()) noexcept {
  DataCheck found = legqp::all_finite(qp.x0) ? DataCheck::kValid : DataCheck::kNotFinite;
  const auto fail = [&](DataCheck c) {
    if (found == DataCheck::kValid) found = c;
  };
  for_each_stage(
      [&](int, const auto& st) {
        using St = std::remove_cv_t<std::remove_reference_t<decltype(st)>>;
        if (found != DataCheck::kValid) return;
        if (!legqp::all_finite(st.b) || !legqp::all_finite(st.q) || !legqp::all_finite(st.r))
          fail(DataCheck::kNotFinite);
        if (change.hessian && (!legqp::all_finite(st.Q) || !legqp::all_finite(st.S) || !legqp::all_finite(st.R)))
          fail(DataCheck::kNotFinite);
        if (change.matrices && (!legqp::all_finite(st.A) || !legqp::all_finite(st.B) || !legqp::all_finite(st.C) ||
                                !legqp::all_finite(st.D)))
          fail(DataCheck::kNotFinite);
        if (!change.bounds) return;
        if (!bounds_ordered(st.lbu, st.ubu) || !bounds_ordered(st.lbx, st.ubx) || !bounds_ordered(st.lg, st.ug))
          fail(DataCheck::kBadBounds);
        // A bound of +inf below or -inf above is contradictory data, not an absent side.
        for (int i = 0; i < St::nbu; ++i) {
          if (st.idxbu[i] < 0 || st.idxbu[i] >= St::nu) fail(DataCheck::kBadIndex);
          if (!(st.lbu[i] < kInfBound && st.ubu[i] > -kInfBound)) fail(DataCheck::kBadBounds);
        }
        for (int i = 0; i < St::nbx; ++i) {
          if (st.idxbx[i] < 0 || st.idxbx[i] >= St::nx) fail(DataCheck::kBadIndex);
          if (!(st.lbx[i] < kInfBound && st.ubx[i] > -kInfBound)) fail(DataCheck::kBadBounds);
        }
        for (int i = 0; i < St::ng; ++i)
          if (!(st.lg[i] < kInfBound && st.ug[i] > -kInfBound)) fail(DataCheck::kBadBounds);
      },
      qp.stages);
  return found;
}

}  // namespace legqp
