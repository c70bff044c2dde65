#pragma once
/// \file ocp_admm_stage.hpp
/// \brief OcpAdmm's per-stage storage, split by what it holds (the matrices last seen, the Ruiz scaling, the
/// scaled problem, the ADMM iterate, the x-update's vectors, the polish's active set, the convexity test's
/// scratch), its cached Riccati factor (the kernel's stage), and the stage's row operator (boxes and general
/// rows, scaled) with its transpose.
///
/// Rows of a stage are ordered [input boxes, state boxes, general rows]. Blocks with an input or row dimension are
/// `BigMat`: fixed-size when small, heap-allocated once, in the constructors here, when a condensed stage is over
/// the fixed-size limit.

#include <algorithm>
#include <array>
#include <cmath>

#include "legqp/core/storage.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/kernels/riccati.hpp"
#include "legqp/solvers/admm/admm_common.hpp"

namespace legqp::detail {

/// Number of ADMM rows of a stage: its input boxes, state boxes and general rows.
template <class Shape>
inline constexpr int kOcpAdmmRows = Shape::nbu + Shape::nbx + Shape::ng;

/// Sizes the heap blocks among a stage's A, B, S, R, C, D (fixed-size ones need nothing): the matrices last
/// seen and the scaled ones have the same shapes.
template <class Shape, class MA, class MB, class MS, class MR, class MC, class MD>
void allocate_stage_blocks(MA& A, MB& B, MS& S, MR& R, MC& C, MD& D) {
  allocate(A, Shape::nx_next, Shape::nx);
  allocate(B, Shape::nx_next, Shape::nu);
  allocate(S, Shape::nu, Shape::nx);
  allocate(R, Shape::nu, Shape::nu);
  allocate(C, Shape::ng, Shape::nx);
  allocate(D, Shape::ng, Shape::nu);
}

/// The matrices and box indices of the last setup, as given (unscaled): a solve with equal ones reuses the
/// scaling and the factorisation, and the setup scales from these.
template <class Shape>
struct OcpAdmmMatrixCache {
  BigMat<Shape::nx_next, Shape::nx> A0;
  BigMat<Shape::nx_next, Shape::nu> B0;
  Mat<Shape::nx, Shape::nx> Q0 = Mat<Shape::nx, Shape::nx>::Zero();
  BigMat<Shape::nu, Shape::nx> S0;
  BigMat<Shape::nu, Shape::nu> R0;
  BigMat<Shape::ng, Shape::nx> C0;
  BigMat<Shape::ng, Shape::nu> D0;
  std::array<int, Shape::nbu> idxbu{};
  std::array<int, Shape::nbx> idxbx{};

  OcpAdmmMatrixCache() { allocate_stage_blocks<Shape>(A0, B0, S0, R0, C0, D0); }
};

/// Ruiz scaling of a stage: x = dx .* x_hat, u = du .* u_hat, scaled row = e .* row; edyn scales the dynamics rows.
/// The nc* / nrow / ndyn vectors are the column and row norms of one equilibration pass.
template <class Shape>
struct OcpAdmmScaling {
  Vec<Shape::nx> dx = Vec<Shape::nx>::Ones();
  Vec<Shape::nu> du = Vec<Shape::nu>::Ones();
  Vec<kOcpAdmmRows<Shape>> e = Vec<kOcpAdmmRows<Shape>>::Ones();
  Vec<Shape::nx_next> edyn = Vec<Shape::nx_next>::Ones();
  Vec<Shape::nx> ncx = Vec<Shape::nx>::Zero();
  Vec<Shape::nu> ncu = Vec<Shape::nu>::Zero();
  Vec<kOcpAdmmRows<Shape>> nrow = Vec<kOcpAdmmRows<Shape>>::Zero();
  Vec<Shape::nx_next> ndyn = Vec<Shape::nx_next>::Zero();
};

/// The scaled problem of a stage (dynamics, cost, rows with their scaled box coefficients and bounds) and what
/// the ADMM attaches to each row: its class and its rho.
template <class Shape>
struct OcpAdmmScaledProblem {
  static constexpr int m = kOcpAdmmRows<Shape>;
  BigMat<Shape::nx_next, Shape::nx> A;
  BigMat<Shape::nx_next, Shape::nu> B;
  Vec<Shape::nx_next> b = Vec<Shape::nx_next>::Zero();
  Mat<Shape::nx, Shape::nx> Q = Mat<Shape::nx, Shape::nx>::Zero();
  BigMat<Shape::nu, Shape::nx> S;
  BigMat<Shape::nu, Shape::nu> R;
  Vec<Shape::nx> q = Vec<Shape::nx>::Zero();
  Vec<Shape::nu> r = Vec<Shape::nu>::Zero();
  BigMat<Shape::ng, Shape::nx> C;
  BigMat<Shape::ng, Shape::nu> D;
  Vec<Shape::nbu> abu = Vec<Shape::nbu>::Ones();  // coefficient of a box row after scaling
  Vec<Shape::nbx> abx = Vec<Shape::nbx>::Ones();
  Vec<m> lo = Vec<m>::Zero(), hi = Vec<m>::Zero();
  Vec<m> rho = Vec<m>::Zero();
  std::array<detail::admm::RowKind, m> kind{};

  OcpAdmmScaledProblem() { allocate_stage_blocks<Shape>(A, B, S, R, C, D); }
};

/// The ADMM iterate of a stage (scaled): primal (x, u), rows' copy z, row multipliers y, and the previous
/// iteration's values (the over-relaxation, the dual-infeasibility certificate and the polish's rollback use them).
template <class Shape>
struct OcpAdmmIterate {
  static constexpr int m = kOcpAdmmRows<Shape>;
  Vec<Shape::nx> x = Vec<Shape::nx>::Zero(), x_prev = Vec<Shape::nx>::Zero();
  Vec<Shape::nu> u = Vec<Shape::nu>::Zero(), u_prev = Vec<Shape::nu>::Zero();
  Vec<m> z = Vec<m>::Zero(), z_prev = Vec<m>::Zero(), y = Vec<m>::Zero(), y_prev = Vec<m>::Zero();

  /// Copies the iterate into the *_prev vectors.
  void keep_previous() noexcept {
    x_prev = x;
    u_prev = u;
    z_prev = z;
    y_prev = y;
  }
  /// Puts the iterate kept by keep_previous() back.
  void restore_previous() noexcept {
    x = x_prev;
    u = u_prev;
    z = z_prev;
    y = y_prev;
  }
};

/// The vectors of one x-update and of the residuals: the Riccati solve's right-hand side (gradient gu, gx and
/// dynamics offset bt) and result (ut, xt, pi), the rows at a point (cx), the dual increment dy, a row-sized
/// scratch, and the polished point's dynamics multipliers pip.
template <class Shape>
struct OcpAdmmStep {
  static constexpr int m = kOcpAdmmRows<Shape>;
  Vec<Shape::nx> xt = Vec<Shape::nx>::Zero(), gx = Vec<Shape::nx>::Zero();
  Vec<Shape::nu> ut = Vec<Shape::nu>::Zero(), gu = Vec<Shape::nu>::Zero();
  Vec<m> cx = Vec<m>::Zero(), dy = Vec<m>::Zero(), tmp = Vec<m>::Zero();
  Vec<Shape::nx_next> bt = Vec<Shape::nx_next>::Zero(), pi = Vec<Shape::nx_next>::Zero(),
                      pip = Vec<Shape::nx_next>::Zero();
};

/// The polish's guess of the active set: the side of each row (-1 lower, +1 upper, 0 inactive), the row's target
/// value and its weight 1/delta (0 when inactive).
template <class Shape>
struct OcpAdmmPolishSet {
  static constexpr int m = kOcpAdmmRows<Shape>;
  Vec<m> target = Vec<m>::Zero(), rho_p = Vec<m>::Zero();
  std::array<int, m> act{};
};

/// The convexity test's [R S; S' Q] when it is over the fixed-size limit (else the test keeps it on the stack):
/// kept here so that no large block lives on the stack.
template <class Shape>
struct OcpAdmmConvexityScratch {
  static constexpr int nh_big = kFitsFixed<Shape::nx + Shape::nu, Shape::nx + Shape::nu> ? 0 : Shape::nx + Shape::nu;
  BigMat<nh_big, nh_big> H;

  OcpAdmmConvexityScratch() { allocate(H, nh_big, nh_big); }
};

/// Per-stage workspace of OcpAdmm: its parts as bases, so that the algorithm reads the fields by name (w.A, w.x)
/// whichever part holds them.
template <class Shape>
struct OcpAdmmStage : OcpAdmmMatrixCache<Shape>,
                      OcpAdmmScaling<Shape>,
                      OcpAdmmScaledProblem<Shape>,
                      OcpAdmmIterate<Shape>,
                      OcpAdmmStep<Shape>,
                      OcpAdmmPolishSet<Shape>,
                      OcpAdmmConvexityScratch<Shape> {
  static constexpr int nx = Shape::nx, nu = Shape::nu, nbx = Shape::nbx, nbu = Shape::nbu, ng = Shape::ng,
                       nx_next = Shape::nx_next;
  static constexpr int m = kOcpAdmmRows<Shape>;
};

/// \brief Cached factorisation of one stage's x-update: the kernel's Riccati stage (kernels/riccati.hpp: factor
/// L, Wt, P and the solve's vectors) with every input free, and the row-weighted rows the stage blocks are built
/// from. One factorisation serves every solve until the matrices, sigma or the row weights change.
template <class Shape>
struct OcpAdmmFactor : RiccatiStage<Shape> {
  BigMat<Shape::ng, Shape::nu> WD;  // diag(weights) D
  BigMat<Shape::ng, Shape::nx> WC;  // diag(weights) C
  bool x0_stage = false;            // stage 0 with x_0 given: its solve folds x_0 into the gradient and rb

  OcpAdmmFactor() {
    // ADMM fixes no input: the kernel's elimination of fixed inputs is the identity here.
    for (int j = 0; j < Shape::nu; ++j) this->free_idx[j] = j;
    this->nfree = Shape::nu;
    allocate(WD, Shape::ng, Shape::nu);
    allocate(WC, Shape::ng, Shape::nx);
  }
};

}  // namespace legqp::detail

namespace legqp::detail::ocp_admm {

/// Largest absolute coefficient of v (0 for an empty vector).
template <class V>
inline double inf_norm(const V& v) noexcept {
  double n = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) n = std::max(n, std::abs(v[i]));
  return n;
}

/// out = scaled rows of the stage at (u, x).
template <class W>
void rows_apply(const W& w, const Vec<W::nu>& u, const Vec<W::nx>& x, Vec<W::m>& out) noexcept {
  constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
  for (int i = 0; i < nbu; ++i) out[i] = w.abu[i] * u[w.idxbu[i]];
  for (int i = 0; i < nbx; ++i) out[nbu + i] = w.abx[i] * x[w.idxbx[i]];
  if constexpr (ng > 0) {
    auto g = out.template tail<ng>();
    g.setZero();
    detail::gemm_add_blocked(g, w.C, x);
    detail::gemm_add_blocked(g, w.D, u);
  }
}

/// (gu, gx) += scale * rows' v on the stage.
template <class W>
void rows_apply_t(const W& w, const Vec<W::m>& v, double scale, Vec<W::nu>& gu, Vec<W::nx>& gx) noexcept {
  constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
  for (int i = 0; i < nbu; ++i) gu[w.idxbu[i]] += scale * w.abu[i] * v[i];
  for (int i = 0; i < nbx; ++i) gx[w.idxbx[i]] += scale * w.abx[i] * v[nbu + i];
  if constexpr (ng > 0) {
    const Vec<ng> vg = scale * v.template tail<ng>();
    detail::gemm_add_blocked(gu, w.D.transpose(), vg);
    detail::gemm_add_blocked(gx, w.C.transpose(), vg);
  }
}

}  // namespace legqp::detail::ocp_admm
